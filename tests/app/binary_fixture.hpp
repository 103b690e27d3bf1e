#pragma once
// Fixture for tests that drive the real granrheo binary: a fresh directory
// per test (named by pid and test, removed after), a command runner whose
// stdout and stderr land in files there, and small text helpers.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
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

}  // namespace granrheo::testing
