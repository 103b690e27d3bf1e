#include "app/workflow/case_request.hpp"

#include <filesystem>
#include <sstream>

namespace fs = std::filesystem;

namespace granrheo::workflow {
namespace {

std::string WithExtension(const std::string& path, const std::string& ext) {
  return fs::path(path).replace_extension(ext).string();
}

// Six significant digits, as the file names of a sweep's cases.
std::string Short(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

std::string DefaultCheckpointPath(const CaseRequest& r) {
  if (!r.out_path.empty()) return WithExtension(r.out_path, ".ckpt.h5");
  if (!r.csv_path.empty()) {
    const dem::Scene& s = r.params.scene;
    return WithExtension(r.csv_path, ".I" + Short(s.I) + "_C" + Short(s.C) + "_K" + Short(s.K) + "_s" +
                                         std::to_string(s.seed) + ".ckpt.h5");
  }
  return {};
}

std::string DefaultLogPath(const CaseRequest& r) {
  const std::string& beside = !r.out_path.empty() ? r.out_path : r.csv_path;
  if (beside.empty()) return {};
  const std::string log = WithExtension(beside, ".log");
  return log == r.out_path || log == r.csv_path ? beside + ".log" : log;
}

}  // namespace granrheo::workflow
