#include "dem/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace granrheo::dem::io {

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target)) {
  if (target_.empty()) throw std::invalid_argument("output path is empty");
  if (target_.filename().empty())
    throw std::invalid_argument("output path '" + target_.string() + "' names a directory");
  // Same directory as the target, so that rename() cannot cross file systems.
  static std::atomic<int> counter{0};
  std::string name = ".";
  name.append(target_.filename().string());
  name.append(".tmp-");
  name.append(std::to_string(::getpid()));
  name.push_back('-');
  name.append(std::to_string(counter++));
  temp_ = target_.parent_path() / name;
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove(temp_, ec);
  }
}

void AtomicFile::Commit() {
  // On disk before the rename, so that a crash leaves the old file or the
  // new one, whole (best effort: a file system without fsync still renames).
  if (const int fd = ::open(temp_.c_str(), O_RDONLY | O_CLOEXEC); fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
  std::error_code ec;
  std::filesystem::rename(temp_, target_, ec);
  if (ec) {
    throw std::runtime_error("cannot move '" + temp_.string() + "' to '" + target_.string() +
                             "': " + ec.message());
  }
  committed_ = true;
  const std::filesystem::path dir = target_.parent_path().empty() ? "." : target_.parent_path();
  if (const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

void WriteTextAtomically(const std::filesystem::path& path, const std::string& text) {
  AtomicFile out(path);
  {
    std::ofstream f(out.temp_path(), std::ios::binary | std::ios::trunc);
    f << text;
    if (!f.flush()) throw std::runtime_error("cannot write '" + out.temp_path().string() + "'");
  }
  out.Commit();
}

}  // namespace granrheo::dem::io
