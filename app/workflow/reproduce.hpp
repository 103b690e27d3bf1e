#pragma once
// The stages of `granrheo reproduce` after its sweep, and of `granrheo
// report`: the plan's run files, their dataset, the fit against the paper,
// the check against a committed reference, and the plan copied beside the
// report. Each stage fills the ReportInput the report is written from; none
// prints (the commands say what happened) and none throws for a failure the
// report can describe.

#include <filesystem>
#include <string>
#include <vector>

#include "app/workflow/reproduce_plan.hpp"
#include "app/workflow/reproduce_report.hpp"
#include "fitting/dataset.hpp"
#include "fitting/reference_check.hpp"

namespace granrheo::workflow {

// DIR/plan.plan: the plan a reproduce ran, so that `granrheo report DIR`
// can say what was run.
inline constexpr const char* kPlanCopy = "plan.plan";

// Every case of the plan, in series order, each run file once.
std::vector<std::filesystem::path> PlanRunFiles(const ReproducePlan& plan, const std::filesystem::path& runs);

// The dataset of the run files present; each missing one is a note in
// report.run_notes, the SE methods they record go to report.se_methods.
// Throws std::runtime_error when a present file cannot be read.
fitting::Dataset ReadPlanRuns(const std::vector<std::filesystem::path>& files, ReportInput& report);

// RunPipeline -> Compare -> DIR/comparison.* (as `fit --out`): report.table,
// or report.fit_error saying why there is none; report.fit_seconds. Returns
// false when the fit failed (or report.fit_error was already set).
bool FitRuns(const fitting::Dataset& data, bool keep_banded, const std::string& command,
             const std::filesystem::path& dir, ReportInput& report);

// The runs against REF/measurements.csv (or REF itself, a file): the
// check's Markdown into report.reference_check and DIR/reference_check.md.
// Throws std::runtime_error when the reference cannot be read or the page
// not written (report.reference_check then says so).
fitting::ReferenceCheck CheckAgainstReferenceDir(const std::filesystem::path& ref, const fitting::Dataset& data,
                                                  const std::filesystem::path& dir, ReportInput& report);

// The plan's fields the report shows (its text, what it identifies, size).
void DescribePlan(const ReproducePlan& plan, ReportInput& report);

// DIR/plan.plan, with a first line naming the profile and the source.
// Throws std::runtime_error when it cannot be written.
void WritePlanCopy(const std::filesystem::path& dir, const std::string& profile, const ReproducePlan& plan);

// DIR/plan.plan read back into `report` (profile, plan path and fields);
// a plan that cannot be read is a note. No file: `report` is left as it is.
void ReadPlanCopy(const std::filesystem::path& dir, ReportInput& report);

}  // namespace granrheo::workflow
