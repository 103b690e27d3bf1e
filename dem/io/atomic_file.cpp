#include "dem/io/atomic_file.hpp"

#include <unistd.h>

#include <atomic>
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
  std::error_code ec;
  std::filesystem::rename(temp_, target_, ec);
  if (ec) {
    throw std::runtime_error("cannot move '" + temp_.string() + "' to '" + target_.string() +
                             "': " + ec.message());
  }
  committed_ = true;
}

}  // namespace granrheo::dem::io
