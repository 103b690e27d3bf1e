#include "app/workflow/case_request.hpp"

#include <filesystem>
#include <tuple>

#include "common/format.hpp"

namespace fs = std::filesystem;

namespace granrheo::workflow {
namespace {

std::string WithExtension(const std::string& path, const std::string& ext) {
  return fs::path(path).replace_extension(ext).string();
}

}  // namespace

std::string DefaultCheckpointPath(const CaseRequest& r) {
  if (!r.out_path.empty()) return WithExtension(r.out_path, ".ckpt.h5");
  if (!r.csv_path.empty()) {
    const dem::Scene& s = r.params.scene;
    // Six significant digits, as the file names of a sweep's cases.
    std::string ext = ".I";
    ext += format::Sig(s.I) + "_C" + format::Sig(s.C) + "_K" + format::Sig(s.K) + "_s" + std::to_string(s.seed) +
           ".ckpt.h5";
    return WithExtension(r.csv_path, ext);
  }
  return {};
}

std::string DefaultLogPath(const CaseRequest& r) {
  const std::string& beside = !r.out_path.empty() ? r.out_path : r.csv_path;
  if (beside.empty()) return {};
  const std::string log = WithExtension(beside, ".log");
  return log == r.out_path || log == r.csv_path ? beside + ".log" : log;
}

CaseRequest DefaultCaseRequest() {
  CaseRequest r;
  r.params.scene.grains = 2000;
  return r;
}

std::vector<char*> ArgvOf(std::vector<std::string>& words) {
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  return argv;
}

std::vector<std::string> CaseWords(const CaseRequest& r) {
  const CaseRequest d = DefaultCaseRequest();
  std::vector<std::string> w;
  for (const dem::ParameterRow& row : dem::RunParameterTable()) {
    if (!row.flag) continue;
    if (const auto v = row.get(r.params); v != row.get(d.params))
      w.insert(w.end(), {std::string("--") + row.flag, dem::ValueText(v)});
  }
  for (const auto& [flag, path] : {std::pair{"--out", &r.out_path}, std::pair{"--csv", &r.csv_path},
                                   std::pair{"--snapshot", &r.snapshot_prefix},
                                   std::pair{"--warm-start", &r.warm_start_path}})
    if (!path->empty()) w.insert(w.end(), {flag, *path});
  if (!r.checkpoint_path.empty() && r.checkpoint_path != DefaultCheckpointPath(r))
    w.insert(w.end(), {"--checkpoint", r.checkpoint_path});
  if (!r.log_path.empty() && r.log_path != DefaultLogPath(r)) w.insert(w.end(), {"--log", r.log_path});
  for (const auto& [flag, v, dv] :
       {std::tuple{"--checkpoint-every", r.checkpoint_every_seconds, d.checkpoint_every_seconds},
        std::tuple{"--checkpoint-strain", r.checkpoint_every_strain, d.checkpoint_every_strain},
        std::tuple{"--progress-every", r.progress_every_seconds, d.progress_every_seconds},
        std::tuple{"--thermo", r.thermo_every_strain, d.thermo_every_strain}})
    if (v != dv) w.insert(w.end(), {flag, format::RoundTripG(v)});
  if (r.quiet) w.push_back("--quiet");
  if (r.dry_run) w.push_back("--dry-run");
  if (r.resume) w.push_back("--resume");
  return w;
}

}  // namespace granrheo::workflow
