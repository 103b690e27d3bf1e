// common/data_dir.hpp: where granrheo's data (the paper's constants, the
// plans, the committed references) is found, so that an installed or copied
// binary does not depend on the checkout it was built in. In order:
//   1. $GRANRHEO_DATA, when set (taken as given: a wrong one is named by
//      the reader that fails, never replaced by another directory);
//   2. <binary>/../share/granrheo/data, the layout `cmake --install` makes;
//   3. the source tree's data/, where the build tree's binary finds it.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace granrheo {

inline std::filesystem::path DataDirectory() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("GRANRHEO_DATA"); env && *env) return fs::path(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "granrheo" / "data";
    if (fs::is_directory(installed, ec)) return installed;
  }
  return fs::path(GRANRHEO_SOURCE_DIR) / "data";
}

// A path inside DataDirectory() as the repository names it ("data/paper/
// constants.csv"), so that reports and tables written on one machine (and
// committed) do not carry its absolute paths; any other path unchanged.
inline std::string DataPathText(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path dir = fs::weakly_canonical(DataDirectory(), ec);
  const fs::path p = fs::weakly_canonical(path, ec);
  if (ec || dir.empty()) return path;
  const fs::path rel = p.lexically_relative(dir);
  if (rel.empty() || *rel.begin() == "..") return path;
  return (fs::path("data") / rel).string();
}

}  // namespace granrheo
