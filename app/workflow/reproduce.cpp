#include "app/workflow/reproduce.hpp"

#include <chrono>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "app/workflow/sweep_files.hpp"
#include "common/data_dir.hpp"
#include "dem/io/run_file.hpp"
#include "fitting/compare.hpp"
#include "fitting/paper.hpp"
#include "fitting/pipeline.hpp"
#include "granrheo/version.hpp"

namespace fs = std::filesystem;
namespace gf = granrheo::fitting;

namespace granrheo::workflow {

namespace {

// The first line of DIR/plan.plan: "# profile: NAME (copied from ...)".
constexpr const char* kProfileTag = "# profile: ";

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + p.string() + "'");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The settings block of comparison.json: what made the table.
std::vector<std::pair<std::string, std::string>> Settings(const std::string& command, const std::string& plan_path,
                                                          const gf::PipelineOptions& p) {
  return {{"granrheo_version", granrheo::kVersion},
          {"git_describe", granrheo::kGitDescribe},
          {"command_line", command},
          {"plan", plan_path},
          {"mode", "staged"},
          {"drop_banded", p.drop_banded ? "true" : "false"}};
}

}  // namespace

std::vector<fs::path> PlanRunFiles(const ReproducePlan& plan, const fs::path& runs) {
  std::vector<fs::path> files;
  std::set<std::string> seen;
  for (const auto& s : plan.series)
    for (double K : ReproducePlan::Values(s.K))
      for (double C : ReproducePlan::Values(s.C))
        for (double I : ReproducePlan::Values(s.I))
          for (const std::uint64_t seed : plan.SeedValues()) {
            const std::string name = CaseFileName(I, C, K, seed);
            if (seen.insert(name).second) files.push_back(runs / name);
          }
  return files;
}

gf::Dataset ReadPlanRuns(const std::vector<fs::path>& files, ReportInput& report) {
  std::vector<std::string> present;
  std::set<std::string> methods;
  for (const auto& f : files) {
    if (!fs::exists(f)) {
      report.run_notes.push_back("no run file " + f.filename().string() + ": that case is missing from the fit");
      continue;
    }
    present.push_back(f.string());
    try {
      methods.insert(dem::io::ReadStringAttribute(f, "/run", "blocking.se_method"));
    } catch (const std::exception&) {
      methods.insert("blocking (run files before --se-method)");
    }
  }
  for (const auto& m : methods) report.se_methods += (report.se_methods.empty() ? "" : ", ") + m;
  if (present.empty()) return {};
  return gf::ReadDatasets(present);
}

bool FitRuns(const gf::Dataset& data, bool keep_banded, const std::string& command, const fs::path& dir,
             ReportInput& report) {
  const auto t0 = std::chrono::steady_clock::now();
  bool ok = true;
  try {
    if (!report.fit_error.empty()) throw std::runtime_error(report.fit_error);
    gf::PipelineOptions popt;
    popt.drop_banded = !keep_banded;
    if (data.rows() == 0) throw std::runtime_error("no run file of the plan was written");
    const gf::PipelineResult result = gf::RunPipeline(data, popt);
    gf::ComparisonTable table = gf::Compare(result.fits, gf::ReadPaperConstants(gf::DefaultPaperConstantsPath()),
                                            {}, result.provenance);
    table.notes = result.notes;
    table.settings = Settings(command, report.plan_path, popt);
    gf::WriteComparisonFiles(table, dir.string());
    report.table = std::move(table);
  } catch (const std::exception& e) {
    report.fit_error = e.what();
    ok = false;
  }
  report.fit_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return ok;
}

gf::ReferenceCheck CheckAgainstReferenceDir(const fs::path& ref_dir, const gf::Dataset& data, const fs::path& dir,
                                             ReportInput& report) {
  try {
    const fs::path ref = fs::is_directory(ref_dir) ? ref_dir / "measurements.csv" : ref_dir;
    gf::ReferenceCheck check = gf::CheckAgainstReference(data, gf::ReadDataset(ref.string()));
    report.reference_check = check.Markdown() + "\nReference: `" + ref.string() + "`.\n";
    // The file is the report's section as a page of its own: "## Check ..." -> "# Check ...".
    gf::WriteFileAtomically((dir / "reference_check.md").string(), report.reference_check.substr(1));
    return check;
  } catch (const std::exception& e) {
    report.reference_check = "The check against the reference `" + ref_dir.string() + "` failed: " + e.what();
    throw std::runtime_error(e.what());
  }
}

void DescribePlan(const ReproducePlan& plan, ReportInput& report) {
  report.plan_path = plan.path;
  report.plan_text = plan.Text();
  report.identifies = plan.identifies;
  report.grains = plan.grains;
  report.strain = plan.strain;
  report.seeds = plan.seeds;
}

void WritePlanCopy(const fs::path& dir, const std::string& profile, const ReproducePlan& plan) {
  gf::WriteFileAtomically((dir / kPlanCopy).string(),
                          kProfileTag + profile + " (copied from " + DataPathText(plan.path) +
                              " by granrheo reproduce)\n" +
                              Slurp(plan.path));
}

void ReadPlanCopy(const fs::path& dir, ReportInput& report) {
  if (!fs::exists(dir / kPlanCopy)) return;
  try {
    const ReproducePlan plan = ReadReproducePlan(dir / kPlanCopy);
    const std::string text = Slurp(dir / kPlanCopy);
    const std::string tag = kProfileTag;
    report.profile = text.starts_with(tag) ? text.substr(tag.size(), text.find(' ', tag.size()) - tag.size())
                                           : "custom";
    DescribePlan(plan, report);
  } catch (const std::exception& e) {
    report.run_notes.push_back(std::string("the plan beside the data was not read: ") + e.what());
  }
}

}  // namespace granrheo::workflow
