#pragma once
// Fixture for tests that drive the real granrheo binary: a fresh directory
// per test (named by pid and test, removed after), a command runner whose
// stdout and stderr land in files there, and small text helpers.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/file_text.hpp"

namespace granrheo::testing {

class BinaryTest : public ::testing::Test {
 protected:
  explicit BinaryTest(std::string prefix) : prefix_(std::move(prefix)) {}
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           (prefix_ + "_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // `granrheo <args>` in dir_, after `env` (e.g. "GRANRHEO_GNUPLOT=/x");
  // returns the exit code (-1 on a signal).
  int RunCommand(const std::string& args, const std::string& env = "") {
    const std::string cmd = "cd '" + dir_.string() + "' && " + env + " '" GRANRHEO_BINARY "' " + args +
                            " >stdout.txt 2>stderr.txt";
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::string Err() const { return Slurp(dir_ / "stderr.txt"); }
  std::string Out() const { return Slurp(dir_ / "stdout.txt"); }
  static std::string Slurp(const std::filesystem::path& p) { return granrheo::testing::Slurp(p); }
  static std::vector<std::string> Lines(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
  }

  std::filesystem::path dir_;

 private:
  std::string prefix_;
};

// Splits a CSV line whose only quoted field is the first (granrheo's case
// keys, e.g. replicas.csv); and a header line into column indices.
inline std::vector<std::string> CsvFields(const std::string& line) {
  std::vector<std::string> f;
  std::size_t i = 0;
  if (!line.empty() && line[0] == '"') {
    const std::size_t q = line.find('"', 1);
    f.push_back(line.substr(1, q - 1));
    i = q + 2;
  }
  for (std::size_t j; (j = line.find(',', i)) != std::string::npos; i = j + 1) f.push_back(line.substr(i, j - i));
  f.push_back(line.substr(i));
  return f;
}

inline std::map<std::string, std::size_t> CsvHeader(const std::string& line) {
  std::map<std::string, std::size_t> h;
  const auto f = CsvFields(line);
  for (std::size_t k = 0; k < f.size(); ++k) h[f[k]] = k;
  return h;
}

}  // namespace granrheo::testing
