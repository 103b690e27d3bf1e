// libFuzzer: any bytes as a measurements CSV. The reader either returns a
// dataset or throws DatasetError naming file, line and column; a dataset the
// validator accepts goes through the whole fit pipeline (Student-t intervals
// to keep each input fast) and the comparison table. Anything else, an
// uncaught exception, an abort (GSL's handler) or a sanitizer report, is a bug.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "fitting/compare.hpp"
#include "fitting/dataset.hpp"
#include "fitting/gsl_errors.hpp"
#include "fitting/law_table.hpp"
#include "fitting/paper.hpp"
#include "fitting/pipeline.hpp"

namespace gf = granrheo::fitting;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const gf::PaperConstants paper = gf::ReadPaperConstants(gf::DefaultPaperConstantsPath());
  gf::DisableGslAbort();
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  gf::Dataset ds;
  std::vector<std::string> laws;
  try {
    ds = gf::ReadCsvStream(in, "fuzz.csv");
    for (const auto& spec : gf::LawTable())
      if (spec.default_use != gf::DefaultUse::kOnRequest && gf::DatasetSupportsLaw(ds, spec.name))
        laws.emplace_back(spec.name);
    if (laws.empty()) return 0;
    gf::ValidateForLaws(ds, laws);
  } catch (const gf::DatasetError&) {
    return 0;  // a named rejection is the right answer to bad input
  }
  if (ds.rows() > 64) return 0;  // keep each input fast; size is not what is fuzzed
  gf::PipelineOptions po;
  po.laws = laws;
  po.fit.profile_intervals = false;
  po.fit.max_iterations = 50;
  const gf::PipelineResult result = gf::RunPipeline(ds, po);
  const gf::ComparisonTable table = gf::Compare(result.fits, paper, {}, result.provenance);
  (void)table.Markdown();
  (void)table.Json();
  (void)table.Csv();
  (void)table.ResidualsCsv();
  return 0;
}
