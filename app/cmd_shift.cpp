// granrheo shift --ref DIR... --new DIR...: do two sets of replicas measure
// the same thing? Reads every run file in the directories, groups the runs
// that differ only in their seed and their time step into cases, and gives,
// per case and pooled over the cases, the shift of each steady quantity (mu,
// phi, Z, n_c, F, A) from the reference set to the new one in units of one
// run's SE, with its SE, and the pooled test's power
// (app/workflow/shift_check.hpp). Made for the time step (the reference at
// t_c/100, the new set at the default), it compares any two sets that differ
// in one parameter the case key leaves out (seed, steps_per_collision).
// Writes OUT/shift.csv and OUT/shift.md. Exit: 0, 1 I/O, 2 bad input, 3 with
// --fail-on-shift when a quantity fails the check.
#include <boost/program_options.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/workflow/plan_cost.hpp"
#include "app/workflow/shift_check.hpp"
#include "app/workflow/sweep_files.hpp"
#include "common/format.hpp"
#include "dem/io/atomic_file.hpp"
#include "dem/io/measurements_csv.hpp"
#include "dem/io/run_file.hpp"
#include "dem/run_parameters.hpp"
#include "granrheo/version.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;
namespace gd = granrheo::dem;
namespace gw = granrheo::workflow;
namespace format = granrheo::format;

namespace {

constexpr const char* kName = "granrheo shift";

int BadInput(const std::string& message) { return granrheo::app::ReportBadInput(kName, message); }

// The quantities judged: their /steady group names.
constexpr const char* kQuantities[] = {"mu", "phi", "Z", "nc", "F", "A"};

std::string G(double v) { return gd::io::FormatCsvNumber(v, false); }
std::string Fixed(double v, int digits) { return std::isfinite(v) ? format::Fixed(v, digits) : "-"; }

// The rows a case key leaves out: what the two sets may differ in (and
// those --may-differ names, e.g. a warm start's lower transient floor).
bool LeftOut(const gd::RecordedParameter& p, const std::set<std::string>& may_differ) {
  return p.name == "seed" || p.name == "steps_per_collision" || p.name == "dt" || p.name == "frame_every_strain" ||
         may_differ.count(p.group + "." + p.name) > 0;
}

// One run file: its case, its time step, its other parameters, its estimates.
struct Run {
  fs::path file;
  std::string key;        // I, C, K, grains, strain: the case as printed
  std::string signature;  // every parameter but those LeftOut, name=value
  int steps_per_collision = 0;
  std::map<std::string, std::pair<double, double>> estimates;  // name -> (mean, se)
};

Run ReadRun(const fs::path& f, const std::set<std::string>& may_differ) {
  Run r;
  r.file = f;
  const gd::RunParameters p = gd::io::ReadRunParameters(f);
  r.steps_per_collision = p.scene.steps_per_collision;
  r.key = "I=" + G(p.scene.I) + " C=" + G(p.scene.C) + " K=" + G(p.scene.K) + " grains=" +
          std::to_string(p.scene.grains) + " strain=" + G(p.run.window_strain);
  for (const auto& q : gd::RecordedParametersOf(p))
    if (!LeftOut(q, may_differ)) r.signature += q.group + "." + q.name + "=" + q.Text() + "\n";
  for (const char* q : kQuantities) {
    const std::string g = std::string("/steady/") + q;
    r.estimates[q] = {gd::io::ReadAttribute(f, g, "mean"), gd::io::ReadAttribute(f, g, "se")};
  }
  return r;
}

// The first line where two signatures differ.
std::string FirstDifference(const std::string& a, const std::string& b) {
  std::istringstream x(a), y(b);
  for (std::string l, m; std::getline(x, l) && std::getline(y, m);)
    if (l != m) return l + " against " + m;
  return "(one records more parameters)";
}

struct ShiftArgs {
  std::vector<std::string> ref, fresh;
  std::string out_dir;
  std::vector<std::string> may_differ;  // group.name of further parameters the sets may differ in
  bool fail_on_shift = false;
  gw::ShiftCheckOptions o;
  int draws = 20000;
  std::string command;  // as typed, for the report
};

int ParseShiftArgs(int argc, char** argv, ShiftArgs& a) {
  po::options_description opts("Shift");
  opts.add_options()
      ("ref", po::value(&a.ref)->multitoken(), "directories of the reference set's run files (e.g. dt = t_c/100)")
      ("new", po::value(&a.fresh)->multitoken(), "directories of the new set's run files (e.g. the default dt)")
      ("out", po::value(&a.out_dir), "where shift.csv and shift.md go (default: the first --new)")
      ("may-differ", po::value(&a.may_differ)->multitoken(),
       "further run parameters (group.name, as the run file's /scene and /run attributes, e.g. "
       "run.steady.min_transient_strain) in which the two sets' runs of one case may differ: a warm against a "
       "cold start, a rule against another; said in shift.md")
      ("limit", po::value(&a.o.limit)->default_value(a.o.limit, format::Sig(a.o.limit)),
       "largest accepted pooled |shift| of a quantity, in units of one run's SE")
      ("family-alpha", po::value(&a.o.family_alpha)->default_value(a.o.family_alpha, format::Sig(a.o.family_alpha)),
       "family-wise false-alarm rate of the per-case band (Bonferroni over every case and quantity)")
      ("draws", po::value(&a.draws)->default_value(a.draws), "Monte Carlo campaigns for the power (0: none)")
      ("fail-on-shift", po::bool_switch(&a.fail_on_shift), "exit 3 when any quantity fails the check")
      ("help,h", "show this help");
  po::variables_map vm;
  static const char* const kUsage =
      "usage: granrheo shift --ref DIR... --new DIR... [--out DIR] [--limit 0.3] [--may-differ P...] [--fail-on-shift]\n\n"
      "Do two sets of replicas measure the same thing? Runs that differ only in their seed\n"
      "and time step (steps_per_collision) are replicas of one case. Per case and quantity\n"
      "(mu, phi, Z, nc, F, A), the shift from the --ref set's mean to the --new set's, in\n"
      "units of one run's SE (the replicas' pooled spread), with its SE; then pooled over\n"
      "the cases, and the pooled test's power. A quantity passes when its pooled |shift| <\n"
      "--limit and no case's t lies beyond a Bonferroni band. Writes shift.csv and shift.md.\n\n";
  if (const int code = granrheo::app::ParseOrHelp(argc, argv, opts, vm, kName, kUsage); code != -1) return code;
  if (a.ref.empty() || a.fresh.empty()) return BadInput("--ref and --new are both required");
  if (std::string why; !a.o.IsValid(&why)) return BadInput("--" + why);
  if (a.draws < 0) return BadInput("--draws must be >= 0");
  for (const auto* set : {&a.ref, &a.fresh})
    for (const auto& d : *set)
      if (!fs::is_directory(d)) return BadInput("'" + d + "' is not a directory");
  if (a.out_dir.empty()) a.out_dir = a.fresh.front();
  a.command = "granrheo";
  for (int i = 0; i < argc; ++i) a.command += std::string(" ") + argv[i];
  return -1;
}

// Both sets' runs, checked: one time step per set, and the runs of one case
// alike in everything but seed and time step.
struct Sets {
  std::vector<Run> ref, fresh;
  std::set<int> n_ref, n_new;
  std::string notes;
};

Sets ReadSets(const ShiftArgs& a) {
  Sets s;
  const std::set<std::string> may_differ(a.may_differ.begin(), a.may_differ.end());
  std::set<std::string> known;
  for (const auto& q : gd::RecordedParametersOf(gd::RunParameters{})) known.insert(q.group + "." + q.name);
  for (const auto& m : may_differ)
    if (!known.count(m))
      throw std::invalid_argument("--may-differ " + m + ": not a run parameter (group.name, e.g. "
                                  "run.steady.min_transient_strain or scene.restitution)");
  std::ostringstream notes;
  for (const auto& d : a.ref)
    for (const auto& f : gw::RunFilesIn(d, {}, notes)) s.ref.push_back(ReadRun(f, may_differ));
  for (const auto& d : a.fresh)
    for (const auto& f : gw::RunFilesIn(d, {}, notes)) s.fresh.push_back(ReadRun(f, may_differ));
  if (s.ref.empty() || s.fresh.empty()) throw std::invalid_argument("a set holds no granrheo run file");
  std::map<std::string, const Run*> first;
  for (const auto* set : {&s.ref, &s.fresh})
    for (const auto& r : *set) {
      (set == &s.ref ? s.n_ref : s.n_new).insert(r.steps_per_collision);
      const auto [it, fresh] = first.emplace(r.key, &r);
      if (!fresh && it->second->signature != r.signature)
        throw std::invalid_argument("runs of case " + r.key + " differ in more than seed and time step" +
                                    std::string(may_differ.empty() ? "" : " and the --may-differ parameters") + ": " +
                                    it->second->file.string() + " and " + r.file.string() + ": " +
                                    FirstDifference(it->second->signature, r.signature));
    }
  s.notes = notes.str();
  return s;
}

std::string Joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

std::string List(const std::set<int>& n) {
  std::string s;
  for (int v : n) s += (s.empty() ? "" : ", ") + std::to_string(v);
  return s;
}

void WriteIntro(const ShiftArgs& a, const Sets& s, std::ostream& md) {
  md << "# Shift check: the new set against the reference\n\n"
     << "granrheo " << granrheo::kVersion << " (" << granrheo::kGitDescribe << ") on " << gw::ProcessorModel()
     << ", " << gd::io::UtcNow() << ":\n\n    " << a.command << "\n\n"
     << "Reference set: " << s.ref.size() << " run files, steps_per_collision " << List(s.n_ref)
     << "; new set: " << s.fresh.size() << " run files, steps_per_collision " << List(s.n_new) << ".\n\n"
     << (a.may_differ.empty() ? std::string()
                              : "The runs of one case may also differ in: " + Joined(a.may_differ) + ".\n\n")
     << "Per case (runs alike but for seed and time step), the shift is d = J (mean_new - mean_ref) / s, s the\n"
     << "replicas' pooled spread of one run's mean (both sets: one run's true SE), J = 1 - 3/(4 nu - 1) + ... Hedges'\n"
     << "correction for dividing by an estimated s (nu = n_ref + n_new - 2), with SE^2 = J^2 nu/(nu - 2) (v + d^2) - d^2,\n"
     << "v = 1/n_ref + 1/n_new, its variance under normal replicas; t = (mean_new - mean_ref) / (s sqrt(v)) is Student t\n"
     << "on nu dof when nothing shifts. Pooled: weights 1 / v. A quantity passes when its pooled |d| < "
     << format::Sig(a.o.limit)
     << " and no case's |t| lies beyond the Bonferroni band at a family-wise rate of " << format::Sig(a.o.family_alpha)
     << " over every case and quantity. rms SE: the runs' reported SEs, in units of s (1 when they are right).\n";
}

void WritePower(const ShiftArgs& a, const gw::ShiftResult& r, std::ostream& md, std::ostream& csv) {
  std::vector<std::pair<int, int>> counts;
  for (const auto& c : r.cases) counts.emplace_back(c.n_ref, c.n_new);
  for (const auto& [nr, nn] : counts)
    if (nr + nn < 5) {  // two runs per set: the shift's variance is infinite
      md << "\n## Power of the pooled test\n\nNot computed: a case has " << nr << " + " << nn
         << " runs, and the shift's SE needs at least 5 runs per case (2 per set).\n";
      return;
    }
  const gw::ShiftPower p = gw::PowerOfShiftCheck(counts, a.o.limit, a.draws);
  md << "\n## Power of the pooled test\n\n"
     << "With these " << counts.size() << " case(s) and their seed counts, the pooled shift has an SE of "
     << Fixed(p.se_at_zero, 3) << " run SE when nothing shifts. Probability that the test fails (pooled |shift| >= "
     << format::Sig(a.o.limit) << "), normal approximation"
     << (p.draws > 0 ? " [Monte Carlo, " + std::to_string(p.draws) + " synthetic campaigns]" : std::string()) << ":\n\n"
     << "| true shift (run SE) | P(fail) |\n|---|---|\n";
  const double at[3] = {0, a.o.limit, 2 * a.o.limit};
  const double approx[3] = {p.false_alarm, p.at_limit, p.at_twice}, mc[3] = {p.false_alarm_mc, p.at_limit_mc, p.at_twice_mc};
  for (int k = 0; k < 3; ++k) {
    md << "| " << format::Sig(at[k]) << " | " << Fixed(approx[k], 3);
    if (p.draws > 0) md << " [" << Fixed(mc[k], 3) << "]";
    md << " |\n";
    csv << "power" << std::string(13, ',') << G(at[k]) << "," << G(approx[k]) << "," << (p.draws > 0 ? G(mc[k]) : "") << "\n";
  }
  md << "\nA shift of " << Fixed(p.detect80, 2) << " run SE is caught with probability 0.8, " << Fixed(p.detect95, 2)
     << " with 0.95 (per quantity).\n";
}

void WriteQuantity(const char* q, const gw::ShiftResult& r, std::ostream& md, std::ostream& csv) {
  md << "\n## " << q << "\n\n| case | n ref | n new | mean ref | mean new | s (one run) | rms SE / s | shift (run SE) "
     << "| t | band | verdict |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : r.cases) {
    md << "| " << c.case_key << " | " << c.n_ref << " | " << c.n_new << " | " << format::Sig(c.mean_ref, 5) << " | "
       << format::Sig(c.mean_new, 5) << " | " << format::Sig(c.run_sd, 3) << " | " << Fixed(c.rms_se / c.run_sd, 2)
       << " | " << Fixed(c.shift, 2) << " ± " << Fixed(c.shift_se, 2) << " | " << Fixed(c.t, 2) << " | "
       << Fixed(c.bound, 2) << " | " << (c.pass ? "ok" : "**shifted**") << " |\n";
    csv << "\"" << c.case_key << "\"," << q << "," << c.n_ref << "," << c.n_new << "," << G(c.mean_ref) << ","
        << G(c.mean_new) << "," << G(c.run_sd) << "," << G(c.rms_se) << "," << G(c.shift) << "," << G(c.shift_se)
        << "," << G(c.t) << "," << G(c.bound) << "," << (c.pass ? "ok" : "shifted") << ",,,\n";
  }
  const auto& p = r.pooled;
  md << "| **pooled** | " << p.n_ref << " | " << p.n_new << " | | | | | **" << Fixed(p.shift, 3) << " ± "
     << Fixed(p.shift_se, 3) << "** | " << Fixed(p.t, 2) << " | limit " << format::Sig(p.bound) << " | "
     << (p.pass ? "ok" : "**shifted**") << " |\n";
  csv << "pooled," << q << "," << p.n_ref << "," << p.n_new << ",,,,," << G(p.shift) << "," << G(p.shift_se) << ","
      << G(p.t) << "," << G(p.bound) << "," << (p.pass ? "ok" : "shifted") << ",,,\n";
}

// One quantity's rows of both sets.
std::vector<gw::ShiftValue> ValuesOf(const Sets& s, const char* q) {
  std::vector<gw::ShiftValue> values;
  for (const auto* set : {&s.ref, &s.fresh})
    for (const auto& r : *set) values.push_back({r.key, set == &s.fresh, r.estimates.at(q).first, r.estimates.at(q).second});
  return values;
}

// Every quantity's check, the band over every case and quantity. Throws
// std::invalid_argument when no case has replicas in both sets.
std::map<std::string, gw::ShiftResult> CheckAll(const Sets& s, gw::ShiftCheckOptions o) {
  const std::size_t cases = gw::CheckShift(ValuesOf(s, kQuantities[0]), o).cases.size();  // alike for every quantity
  o.comparisons = static_cast<int>(cases * std::size(kQuantities));
  std::map<std::string, gw::ShiftResult> results;
  for (const char* q : kQuantities) results[q] = gw::CheckShift(ValuesOf(s, q), o);
  return results;
}

void WriteVerdict(const std::map<std::string, gw::ShiftResult>& results, const std::vector<std::string>& failed,
                  std::ostream& md) {
  md << "\n## Verdict\n\n"
     << (failed.empty() ? "Every quantity passes." : "Fails for " + std::to_string(failed.size()) + " quantities.")
     << "\n\n| quantity | pooled shift (run SE) | t | largest case |t| (band) | verdict |\n|---|---|---|---|---|\n";
  for (const char* q : kQuantities) {
    const auto& r = results.at(q);
    double worst = 0;
    for (const auto& c : r.cases) worst = std::max(worst, std::fabs(c.t));
    md << "| " << q << " | " << Fixed(r.pooled.shift, 3) << " ± " << Fixed(r.pooled.shift_se, 3) << " | "
       << Fixed(r.pooled.t, 2) << " | " << Fixed(worst, 2) << " (" << Fixed(r.cases.front().bound, 2) << ") | "
       << (r.pass ? "ok" : "**fails**") << " |\n";
  }
}

}  // namespace

int granrheo::app::RunShift(int argc, char** argv) {
  ShiftArgs a;
  if (const int code = ParseShiftArgs(argc, argv, a); code != -1) return code;
  Sets s;
  std::map<std::string, gw::ShiftResult> results;
  try {
    s = ReadSets(a);
    results = CheckAll(s, a.o);
  } catch (const std::invalid_argument& e) {
    return BadInput(e.what());
  } catch (const std::exception& e) {
    std::cerr << kName << ": " << e.what() << "\n";
    return 1;
  }
  std::vector<std::string> failed;
  for (const char* q : kQuantities)
    if (!results[q].pass) failed.emplace_back(q);
  std::ostringstream md, csv;
  csv << "case,quantity,n_ref,n_new,mean_ref,mean_new,run_sd,rms_se,shift,shift_se,t,bound,verdict,true_shift,"
         "p_fail,p_fail_mc\n";
  WriteIntro(a, s, md);
  WriteVerdict(results, failed, md);
  WritePower(a, results["mu"], md, csv);
  for (const char* q : kQuantities) WriteQuantity(q, results[q], md, csv);
  if (!s.notes.empty()) md << "\n" << s.notes;
  try {
    fs::create_directories(a.out_dir);
    for (const auto& [name, text] : {std::pair{"shift.csv", csv.str()}, std::pair{"shift.md", md.str()}})
      gd::io::WriteTextAtomically(fs::path(a.out_dir) / name, text);
  } catch (const std::exception& e) {
    std::cerr << kName << ": " << e.what() << "\n";
    return 1;
  }
  std::cout << md.str() << "\nwrote " << (fs::path(a.out_dir) / "shift.csv").string() << " and "
            << (fs::path(a.out_dir) / "shift.md").string() << "\n";
  if (!failed.empty()) {
    std::string list;
    for (const auto& q : failed) list += (list.empty() ? "" : ", ") + q;
    std::cerr << kName << ": shifted beyond the check: " << list << "\n";
    if (a.fail_on_shift) return 3;
  }
  return 0;
}
