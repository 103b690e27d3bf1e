#pragma once
// Write-then-rename: output files appear complete or not at all.
//
//   AtomicFile out(path);               // picks a temp name beside `path`
//   write to out.temp_path() ...
//   out.Commit();                       // rename over `path`
// A destructor without Commit() removes the temp file.

#include <filesystem>
#include <string>

namespace granrheo::dem::io {

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::filesystem::path& target() const { return target_; }
  const std::filesystem::path& temp_path() const { return temp_; }
  // Renames the temp file onto the target; throws std::runtime_error naming both.
  void Commit();

 private:
  std::filesystem::path target_, temp_;
  bool committed_ = false;
};

// `text` to `path` through an AtomicFile; throws std::runtime_error naming the file.
void WriteTextAtomically(const std::filesystem::path& path, const std::string& text);

}  // namespace granrheo::dem::io
