// granrheo_pareto: run time against error (issue 9). Reads a study's run
// files (every *.h5 under --study, not checkpoints), takes the largest cells
// of each case (I, C, K) as its reference, and scores every cheaper setting:
//   grains and dt            need their own runs (one sweep per setting);
//   averaging window W       the first W strain of each run's steady window;
//   transient rule           the run's own start (MSER x 2, >= 1 strain), or
//                            a fixed start at 0.5 strain;
//   --target-se rule         the run loop's two-stage rule: a pilot of 3 strain,
//                            then the window TargetWindowFactor commits to
//                            on >= 10 effective samples.
// A setting's cost is the particle-steps of one run cut at its window's end
// (preparation included), which machine load does not change; it is shown in
// CPU seconds at the median ns per particle-step of the study's runs. Its error is the rms over seeds of (value - reference), for mu and phi.
// Writes pareto.csv (every setting), pareto.md (the fronts: settings no
// cheaper setting beats) and pareto_{mu,phi}.{dat,gp,png}.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "app/workflow/report_figures.hpp"
#include "dem/io/atomic_file.hpp"
#include "dem/io/measurements_csv.hpp"
#include "dem/io/run_file.hpp"
#include "dem/run.hpp"
#include "dem/steady_state.hpp"

namespace fs = std::filesystem;
namespace gd = granrheo::dem;

namespace {

struct Run {
  fs::path file;
  double I = 0, C = 0, K = 0;
  int grains = 0, spc = 0;
  long long seed = 0;
  std::size_t steady_index = 0;
  double wall = 0, prepare = 0;
  double shear_rate = 0, dt = 0;
  long long steps = 0;  // all of the run's steps, preparation included
  std::vector<gd::Sample> samples;
};

Run ReadRun(const fs::path& f) {
  auto a = [&](const char* obj, const char* name) { return gd::io::ReadAttribute(f, obj, name); };
  Run r;
  r.file = f;
  r.I = a("/scene", "I");
  r.C = a("/scene", "C");
  r.K = a("/scene", "K");
  r.grains = static_cast<int>(a("/scene", "grains"));
  r.spc = static_cast<int>(a("/scene", "steps_per_collision"));
  r.seed = static_cast<long long>(a("/scene", "seed"));
  r.steady_index = static_cast<std::size_t>(a("/run", "steady_index"));
  r.wall = a("/run", "wall_seconds");
  r.prepare = a("/run", "prepare_seconds");
  r.shear_rate = a("/scene", "shear_rate");
  r.dt = a("/scene", "dt");
  r.steps = static_cast<long long>(a("/run", "steps"));
  r.samples = gd::io::ReadSamples(f);
  return r;
}

std::string CaseKey(const Run& r) {
  char b[96];
  std::snprintf(b, sizeof b, "I=%g C=%g K=%g", r.I, r.C, r.K);
  return b;
}

// One way to cut a run: [start, end) of its samples.
struct Cut {
  std::string rule;      // "as run", "0.5 fixed", "target 0.01", ...
  double window = 0;     // nominal W (0 for target rules)
  std::size_t start = 0, end = 0;
  bool met = true;       // target rules: the target was met
};

std::size_t FirstAtStrain(const std::vector<gd::Sample>& s, double strain) {
  std::size_t i = 0;
  while (i < s.size() && s[i].strain < strain - 1e-9) ++i;
  return i;
}

constexpr double kWindows[] = {0.5, 1, 2, 3, 5, 8};
constexpr double kTargets[] = {0.03, 0.02, 0.01, 0.005};
constexpr double kMinSamples = 16;  // MuEstimate needs 2 x 8 blocks

std::vector<Cut> Cuts(const Run& r) {
  std::vector<Cut> cuts;
  const auto& s = r.samples;
  const double end_strain = s.back().strain;
  struct Start {
    const char* name;
    std::size_t index;
  };
  for (const Start st : {Start{"as run", r.steady_index}, Start{"0.5 fixed", FirstAtStrain(s, 0.5)}}) {
    const double s0 = s[st.index].strain;
    // A window of W strain ends within a sample or so of s0 + W.
    const double slack = 1.5 * (s.back().strain - s.front().strain) / static_cast<double>(s.size() - 1);
    for (double w : kWindows) {
      if (s0 + w > end_strain + slack) continue;
      const std::size_t e = std::max(FirstAtStrain(s, s0 + w), st.index + 1);
      if (e - st.index < kMinSamples) continue;
      cuts.push_back({st.name, w, st.index, std::min(e, s.size()), true});
    }
  }
  // SE targets as the run loop applies them (dem/run.hpp): a pilot of
  // RunOptions::min_window_strain, then the committed window; a window the
  // stored series does not reach is cut at its end and counts as not met.
  const double pilot = gd::RunOptions{}.min_window_strain;
  for (double t : kTargets) {
    const std::size_t st = r.steady_index;
    const double s0 = s[st].strain;
    Cut c{"target " + gd::io::FormatCsvNumber(t, false), 0, st, s.size(), false};
    if (s0 + pilot <= end_strain + 1e-6) {
      const std::size_t pe = std::min(FirstAtStrain(s, s0 + pilot), s.size());
      const gd::Estimate mu = gd::MuEstimate(s, st, pe);
      const double w = gd::CommittedTargetWindow(pilot, gd::TargetWindowFactor(mu, t * std::abs(mu.mean)),
                                                 gd::RunOptions{}.check_strain);
      if (s0 + w <= end_strain + 1e-6) c.end = std::min(FirstAtStrain(s, s0 + w), s.size());
      const gd::Estimate fin = gd::MuEstimate(s, st, c.end);
      c.met = s0 + w <= end_strain + 1e-6 && fin.effective_samples >= 10 && std::abs(fin.se / fin.mean) <= t;
    }
    cuts.push_back(c);
  }
  return cuts;
}

// Cost in particle-steps, which machine load does not change: the
// preparation's steps (all steps less those of the shear) plus the shear
// steps up to the window's end, times the grains.
double ShearSteps(const Run& r, double strain) { return strain / (r.shear_rate * r.dt); }
double ParticleSteps(const Run& r, std::size_t end) {
  const double prepare_steps = std::max(0.0, r.steps - ShearSteps(r, r.samples.back().strain));
  return r.grains * (prepare_steps + ShearSteps(r, r.samples[end - 1].strain));
}

struct Value {
  double mu, mu_se, phi, phi_se, cost, window;
  bool met;
};

Value Evaluate(const Run& r, const Cut& c) {
  const gd::Estimate mu = gd::MuEstimate(r.samples, c.start, c.end);
  const gd::Estimate phi = gd::FieldEstimate(r.samples, c.start, c.end, &gd::Sample::phi);
  return {mu.mean, mu.se, phi.mean, phi.se, ParticleSteps(r, c.end),
          r.samples[c.end - 1].strain - r.samples[c.start].strain, c.met};
}

struct Reference {
  double mu = 0, mu_se = 0, phi = 0, phi_se = 0;
  int runs = 0, grains = 0, spc = 0;
  double window = 0;
};

// A setting, scored over its seeds.
struct Row {
  std::string case_key, rule;
  int grains = 0, spc = 0;
  double window = 0;        // nominal, or mean realised window for targets
  int seeds = 0, met = 0;
  double cost = 0;          // mean particle-steps per run
  double mu_rms = 0, mu_bias = 0, mu_se = 0;     // rms error, mean error, rms reported SE
  double phi_rms = 0, phi_bias = 0, phi_se = 0;
  bool mu_front = false, phi_front = false;
  // bias / sqrt(rms SE^2 / seeds + reference SE^2): is the mean error noise?
  double mu_bias_z = 0, phi_bias_z = 0;
  // Front by the reported SE among settings whose |bias z| <= kBiasZ: with 3
  // seeds the measured rms error ranks settings by luck; the SE does not.
  bool mu_se_front = false, phi_se_front = false;
};

std::string F(double v, int digits = 4) {
  char b[48];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

// Settings on the front: no setting of the same case is both cheaper (or as
// cheap) and more accurate.
constexpr double kBiasZ = 3.0;
constexpr double kErrorOverSe = 2.0;

void MarkFront(std::vector<Row*> rows, double Row::*err, bool Row::*flag) {
  std::sort(rows.begin(), rows.end(), [&](const Row* a, const Row* b) {
    return a->cost != b->cost ? a->cost < b->cost : a->*err < b->*err;
  });
  double best = INFINITY;
  for (Row* r : rows)
    if (r->*err < best) {
      best = r->*err;
      r->*flag = true;
    }
}

void Usage() {
  std::cout << "usage: granrheo_pareto --study DIR --out DIR [--reference-grains N] [--ns-per-particle-step X]\n"
               "       granrheo_pareto --study DIR --totals   (particle-steps and wall time of the runs)\n\n"
               "Scores every (grains, dt, transient rule, window or SE target) setting in the\n"
               "study's run files against the reference (the largest cells of each case, or\n"
               "--reference-grains) and writes pareto.csv, pareto.md and pareto_{mu,phi}.png.\n"
               "Costs are particle-steps, shown as CPU seconds at the runs' median wall time per\n"
               "particle-step, or at --ns-per-particle-step (measured on an idle machine).\n";
}

}  // namespace

int main(int argc, char** argv) {
  fs::path study, out;
  int reference_grains = 0;
  double ns_override = 0;  // > 0: convert particle-steps to CPU seconds at this rate
  bool totals = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    try {
      if (a == "--study") study = value();
      else if (a == "--out") out = value();
      else if (a == "--reference-grains") reference_grains = std::stoi(value());
      else if (a == "--ns-per-particle-step") ns_override = std::stod(value());
      else if (a == "--totals") totals = true;
      else if (a == "-h" || a == "--help") {
        Usage();
        return 0;
      } else throw std::invalid_argument("unknown option '" + a + "'");
    } catch (const std::exception& e) {
      std::cerr << "granrheo_pareto: " << e.what() << "\n";
      return 2;
    }
  }
  if (study.empty() || (out.empty() && !totals) || !fs::is_directory(study)) {
    std::cerr << "granrheo_pareto: --study DIR (an existing directory) and --out DIR are required\n";
    return 2;
  }
  std::vector<Run> runs;
  try {
    std::vector<fs::path> files;
    for (const auto& e : fs::recursive_directory_iterator(study))
      if (e.is_regular_file() && e.path().extension() == ".h5" &&
          e.path().filename().string().find(".ckpt") == std::string::npos)
        files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) runs.push_back(ReadRun(f));
  } catch (const std::exception& e) {
    std::cerr << "granrheo_pareto: " << e.what() << "\n";
    return 1;
  }
  if (runs.empty()) {
    std::cerr << "granrheo_pareto: no run file under " << study << "\n";
    return 2;
  }
  if (totals) {
    // What a plan cost: the headline's input (tests/bench/README.md).
    double ps = 0, wall = 0;
    std::map<int, std::pair<int, double>> by_grains;  // grains -> runs, particle-steps
    for (const auto& r : runs) {
      const double p = double(r.grains) * double(r.steps);
      ps += p;
      wall += r.wall;
      by_grains[r.grains].first++;
      by_grains[r.grains].second += p;
    }
    std::printf("%zu run files under %s: %.6g particle-steps (preparation included), %.6g s of run wall time "
                "(%.4g ns per particle-step)\n",
                runs.size(), study.string().c_str(), ps, wall, 1e9 * wall / ps);
    for (const auto& [g, v] : by_grains)
      std::printf("  %d grains: %d runs, %.6g particle-steps\n", g, v.first, v.second);
    return 0;
  }

  // ns per particle-step: median over the runs of wall / (grains x steps).
  std::vector<double> ns;
  for (const auto& r : runs)
    if (r.steps > 0) ns.push_back(1e9 * r.wall / (double(r.grains) * double(r.steps)));
  std::sort(ns.begin(), ns.end());
  const double ns_per_ps = ns_override > 0 ? ns_override : ns.empty() ? NAN : ns[ns.size() / 2];
  const double to_cpu = 1e-9 * ns_per_ps;

  // Reference per case: its largest cells at the finest dt among them.
  std::map<std::string, Reference> refs;
  for (const auto& r : runs) {
    Reference& ref = refs[CaseKey(r)];
    const int g = reference_grains > 0 ? reference_grains : std::max(ref.grains, r.grains);
    ref.grains = g;
  }
  for (auto& [key, ref] : refs) {
    double mu = 0, mu_v = 0, phi = 0, phi_v = 0, w = 0;
    for (const auto& r : runs) {
      if (CaseKey(r) != key || r.grains != ref.grains) continue;
      const Value v = Evaluate(r, {"as run", 0, r.steady_index, r.samples.size(), true});
      mu += v.mu;
      mu_v += v.mu_se * v.mu_se;
      phi += v.phi;
      phi_v += v.phi_se * v.phi_se;
      w += v.window;
      ref.spc = r.spc;
      ++ref.runs;
    }
    if (ref.runs == 0) continue;
    const double n = ref.runs;
    ref = {mu / n, std::sqrt(mu_v) / n, phi / n, std::sqrt(phi_v) / n, ref.runs, ref.grains, ref.spc, w / n};
  }

  // Every other run, every cut, grouped into settings.
  struct Acc {
    Row row;
    std::vector<Value> values;
  };
  std::map<std::string, Acc> settings;
  for (const auto& r : runs) {
    const std::string key = CaseKey(r);
    const Reference& ref = refs.at(key);
    if (ref.runs == 0 || r.grains == ref.grains) continue;
    for (const Cut& c : Cuts(r)) {
      const std::string id = key + "|" + std::to_string(r.grains) + "|" + std::to_string(r.spc) + "|" + c.rule + "|" +
                             F(c.window);
      Acc& acc = settings[id];
      acc.row.case_key = key;
      acc.row.rule = c.rule;
      acc.row.grains = r.grains;
      acc.row.spc = r.spc;
      acc.row.window = c.window;
      acc.values.push_back(Evaluate(r, c));
    }
  }
  std::vector<Row> rows;
  for (auto& [id, acc] : settings) {
    Row row = acc.row;
    const Reference& ref = refs.at(row.case_key);
    const double n = static_cast<double>(acc.values.size());
    double w = 0;
    for (const Value& v : acc.values) {
      row.cost += v.cost / n;
      row.mu_bias += (v.mu - ref.mu) / n;
      row.mu_rms += (v.mu - ref.mu) * (v.mu - ref.mu) / n;
      row.mu_se += v.mu_se * v.mu_se / n;
      row.phi_bias += (v.phi - ref.phi) / n;
      row.phi_rms += (v.phi - ref.phi) * (v.phi - ref.phi) / n;
      row.phi_se += v.phi_se * v.phi_se / n;
      row.met += v.met;
      w += v.window / n;
    }
    if (row.window == 0) row.window = w;
    row.seeds = static_cast<int>(acc.values.size());
    row.mu_rms = std::sqrt(row.mu_rms);
    row.mu_se = std::sqrt(row.mu_se);
    row.phi_rms = std::sqrt(row.phi_rms);
    row.phi_se = std::sqrt(row.phi_se);
    row.mu_bias_z = row.mu_bias / std::sqrt(row.mu_se * row.mu_se / n + ref.mu_se * ref.mu_se);
    row.phi_bias_z = row.phi_bias / std::sqrt(row.phi_se * row.phi_se / n + ref.phi_se * ref.phi_se);
    rows.push_back(row);
  }
  std::map<std::string, std::vector<Row*>> by_case;
  for (auto& r : rows) by_case[r.case_key].push_back(&r);
  for (auto& [key, list] : by_case) {
    MarkFront(list, &Row::mu_rms, &Row::mu_front);
    MarkFront(list, &Row::phi_rms, &Row::phi_front);
    // Admitted to the SE front: no significant bias, and error bars that are
    // not far below the errors (short windows report SEs from few effective
    // samples; with 3 seeds a ratio above 2 has a chance below 1%).
    const Reference& ref = refs.at(key);
    auto honest = [](double rms, double se, double ref_se, double z) {
      return std::abs(z) <= kBiasZ && rms <= kErrorOverSe * std::sqrt(se * se + ref_se * ref_se);
    };
    std::vector<Row*> mu_ok, phi_ok;
    for (Row* r : list) {
      if (honest(r->mu_rms, r->mu_se, ref.mu_se, r->mu_bias_z)) mu_ok.push_back(r);
      if (honest(r->phi_rms, r->phi_se, ref.phi_se, r->phi_bias_z)) phi_ok.push_back(r);
    }
    MarkFront(mu_ok, &Row::mu_se, &Row::mu_se_front);
    MarkFront(phi_ok, &Row::phi_se, &Row::phi_se_front);
  }
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
    return a.case_key != b.case_key ? a.case_key < b.case_key : a.cost < b.cost;
  });

  std::ostringstream csv, md;
  csv << "case,grains,steps_per_collision,rule,window_strain,seeds,targets_met,particle_steps,cpu_seconds,mu_rms_error,mu_bias,"
         "mu_rms_se,mu_bias_z,mu_front,mu_se_front,phi_rms_error,phi_bias,phi_rms_se,phi_bias_z,phi_front,phi_se_front\n";
  for (const auto& r : rows)
    csv << "\"" << r.case_key << "\"," << r.grains << "," << r.spc << ",\"" << r.rule << "\"," << F(r.window, 6) << ","
        << r.seeds << "," << r.met << "," << F(r.cost, 6) << "," << F(r.cost * to_cpu, 6) << "," << F(r.mu_rms, 6) << "," << F(r.mu_bias, 6) << ","
        << F(r.mu_se, 6) << "," << F(r.mu_bias_z, 3) << "," << r.mu_front << "," << r.mu_se_front << ","
        << F(r.phi_rms, 6) << "," << F(r.phi_bias, 6) << "," << F(r.phi_se, 6) << "," << F(r.phi_bias_z, 3) << ","
        << r.phi_front << "," << r.phi_se_front << "\n";

  md << "# Run time against error\n\n"
     << runs.size() << " run files under `" << study.string()
     << "`. Reference per case: the mean of its largest cells over their whole steady window (SE: the runs' SEs "
        "combined). Error: rms over seeds of (value - reference); it includes the reference's own SE, listed "
        "beside it. Cost: particle-steps of one run cut at the window's end, preparation included (grains x "
        "steps: machine load does not change it), and the CPU seconds they take at "
     << F(ns_per_ps, 3)
     << " ns per particle-step ("
     << (ns_override > 0 ? std::string("--ns-per-particle-step") : "the median over these runs of wall time / particle-steps")
     << ", single thread, sampling included). SE: rms of the runs' reported SEs, to set against the error.\n\n"
     << "| case | reference cells | runs | window | mu | SE | phi | SE |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& [key, ref] : refs)
    md << "| " << key << " | " << ref.grains << " grains, t_c/" << ref.spc << " | " << ref.runs << " | " << F(ref.window, 3)
       << " | " << F(ref.mu, 5) << " | " << F(ref.mu_se, 2) << " | " << F(ref.phi, 5) << " | " << F(ref.phi_se, 2)
       << " |\n";
  // Do the error bars predict the error? Over a case's settings with the
  // run's own transient rule: rms error against the rms of (SE, reference SE).
  md << "\nError bars against errors, per case, over its settings with the run's own transient rule: "
        "sqrt(mean error^2 / mean(SE^2 + reference SE^2)); 1 when the SEs predict the errors (no bias), above 1 "
        "when a bias (cell size, dt, transient) or low SEs add to them.\n\n| case | mu | phi |\n|---|---|---|\n";
  for (const auto& [key, ref] : refs) {
    double e_mu = 0, s_mu = 0, e_phi = 0, s_phi = 0;
    for (const auto& r : rows) {
      if (r.case_key != key || r.rule != "as run") continue;
      e_mu += r.mu_rms * r.mu_rms;
      s_mu += r.mu_se * r.mu_se + ref.mu_se * ref.mu_se;
      e_phi += r.phi_rms * r.phi_rms;
      s_phi += r.phi_se * r.phi_se + ref.phi_se * ref.phi_se;
    }
    if (s_mu > 0) md << "| " << key << " | " << F(std::sqrt(e_mu / s_mu), 3) << " | " << F(std::sqrt(e_phi / s_phi), 3) << " |\n";
  }
  for (const char* q : {"mu", "phi"})
    for (int by_se = 0; by_se < 2; ++by_se) {
    const bool is_mu = std::string(q) == "mu";
    md << "\n## Front for " << q << (by_se ? ", by the reported SE" : ", by the measured error") << "\n\n"
       << (by_se ? "Settings whose mean error is within 3 of its SE (bias z) and whose rms error is at most twice "
                   "their error bar (rms SE with the reference's), ranked by their rms reported SE: no cheaper such "
                   "setting has a smaller SE. With 3 seeds this ranking is the robust one."
                 : "Settings no cheaper setting of the same case beats in rms error against the reference. With 3 "
                   "seeds an rms error is uncertain by about 40%: lucky settings appear here.")
       << " Rule: where the steady window starts and how long it is.\n\n"
       << "| case | grains | dt | rule | window | seeds | 10^6 particle-steps | CPU s | rms error | bias | bias z | rms SE |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& r : rows) {
      const bool on = by_se ? (is_mu ? r.mu_se_front : r.phi_se_front) : (is_mu ? r.mu_front : r.phi_front);
      if (!on) continue;
      md << "| " << r.case_key << " | " << r.grains << " | t_c/" << r.spc << " | " << r.rule
         << (r.rule.rfind("target", 0) == 0 ? " (" + std::to_string(r.met) + "/" + std::to_string(r.seeds) + " met)" : "")
         << " | " << F(r.window, 3) << " | " << r.seeds << " | " << F(1e-6 * r.cost, 3) << " | " << F(r.cost * to_cpu, 3) << " | "
         << F(is_mu ? r.mu_rms : r.phi_rms, 2) << " | " << F(is_mu ? r.mu_bias : r.phi_bias, 2) << " | "
         << F(is_mu ? r.mu_bias_z : r.phi_bias_z, 2) << " | " << F(is_mu ? r.mu_se : r.phi_se, 2) << " |\n";
    }
    }

  // Figures: error against cost per case, every setting and the front.
  std::string looked;
  const std::string gnuplot = granrheo::workflow::FindGnuplot(&looked);
  std::vector<std::string> cases;
  for (const auto& [key, ref] : refs) cases.push_back(key);
  try {
    fs::create_directories(out);
    gd::io::WriteTextAtomically(out / "pareto.csv", csv.str());
    for (const char* q : {"mu", "phi"}) {
      const bool is_mu = std::string(q) == "mu";
      std::ostringstream dat, gp;
      for (const auto& key : cases) {
        for (int block = 0; block < 3; ++block) {  // every setting, measured front, SE front
          dat << "# " << key << (block == 0 ? " all" : block == 1 ? " front by error" : " front by SE") << "\n";
          for (const auto& r : rows) {
            const bool on = block == 0   ? true
                            : block == 1 ? (is_mu ? r.mu_front : r.phi_front)
                                         : (is_mu ? r.mu_se_front : r.phi_se_front);
            if (r.case_key == key && on)
              dat << F(r.cost * to_cpu, 6) << " " << F(block == 2 ? (is_mu ? r.mu_se : r.phi_se) : (is_mu ? r.mu_rms : r.phi_rms), 6)
                  << " " << r.grains << "\n";
          }
          dat << "\n\n";
        }
      }
      const std::string name = std::string("pareto_") + q;
      gp << "set terminal pngcairo size 1100,850 font ',10'\nset output '" << name << ".png'\n"
         << "set multiplot layout 2,2 title 'rms error of " << q
         << " against CPU seconds per run (grey: every setting; red: front by measured error; blue: front by "
            "reported SE)'\n"
         << "set logscale xy\nset xlabel 'CPU seconds per run'\nset ylabel 'rms error of " << q << "'\nset key off\n";
      for (std::size_t k = 0; k < cases.size(); ++k)
        gp << "set title '" << cases[k] << "'\nplot '" << name << ".dat' index " << 3 * k
           << " using 1:2 with points pt 7 ps 0.5 lc rgb '#aaaaaa', '' index " << 3 * k + 1
           << " using 1:2 with linespoints pt 7 ps 0.9 lc rgb '#c0392b', '' index " << 3 * k + 2
           << " using 1:2 with linespoints pt 5 ps 0.7 lc rgb '#2e6da4', '' index " << 3 * k + 2
           << " using 1:2:3 with labels offset 1.2,-0.6 font ',8' tc rgb '#2e6da4'\n";
      gp << "unset multiplot\n";
      gd::io::WriteTextAtomically(out / (name + ".dat"), dat.str());
      gd::io::WriteTextAtomically(out / (name + ".gp"), gp.str());
      if (!gnuplot.empty()) {
        const std::string cmd = "cd '" + out.string() + "' && '" + gnuplot + "' " + name + ".gp";
        if (std::system(cmd.c_str()) != 0) md << "\n(gnuplot failed on " << name << ".gp)\n";
        else md << "\n![" << q << "](" << name << ".png)\n";
      } else {
        md << "\n(no gnuplot: " << looked << ")\n";
      }
    }
    gd::io::WriteTextAtomically(out / "pareto.md", md.str());
  } catch (const std::exception& e) {
    std::cerr << "granrheo_pareto: " << e.what() << "\n";
    return 1;
  }
  std::cout << md.str();
  return 0;
}
