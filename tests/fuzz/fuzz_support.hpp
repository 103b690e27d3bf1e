#pragma once
// Shared by the app fuzz targets (fuzz_simulate_*.cpp): a private working
// directory and a muted std::cout / std::cerr.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <streambuf>
#include <string>

namespace granrheo::fuzz {

// Creates /tmp/granrheo-fuzz-<name>-<pid>-XXXXXX once, makes it the working
// directory (so every relative path an input names lands there) and removes
// it at exit. libFuzzer is given absolute corpus and artifact paths by
// scripts/run-fuzz.sh, so the chdir does not move them.
inline const std::filesystem::path& WorkDir(const char* name) {
  static const std::filesystem::path dir = [name] {
    std::string templ = "/tmp/granrheo-fuzz-" + std::string(name) + "-" + std::to_string(::getpid()) + "-XXXXXX";
    if (!::mkdtemp(templ.data())) {
      std::perror("mkdtemp");
      std::abort();
    }
    std::filesystem::current_path(templ);
    std::atexit([] { std::error_code ec; std::filesystem::remove_all(std::filesystem::current_path(ec), ec); });
    return std::filesystem::path(templ);
  }();
  return dir;
}

// The number of entries in `dir` other than `keep` (the harness's own file).
inline int OtherEntries(const std::filesystem::path& dir, const std::string& keep) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().filename() != keep) ++n;
  return n;
}

// Discards everything written to std::cout and std::cerr while alive (bad
// input is reported there; sanitizers and libFuzzer write to fd 2 directly).
class Mute {
 public:
  Mute() : out_(std::cout.rdbuf(&null_)), err_(std::cerr.rdbuf(&null_)) {}
  ~Mute() {
    std::cout.rdbuf(out_);
    std::cerr.rdbuf(err_);
    std::cout.clear();
    std::cerr.clear();
  }
  Mute(const Mute&) = delete;
  Mute& operator=(const Mute&) = delete;

 private:
  struct Null : std::streambuf {
    int overflow(int c) override { return c == EOF ? 0 : c; }
  } null_;
  std::streambuf* out_;
  std::streambuf* err_;
};

}  // namespace granrheo::fuzz
