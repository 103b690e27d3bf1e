// libFuzzer: any bytes as the command line of `granrheo simulate`: words
// separated by newline or NUL (a final separator ends the last word), with
// "simulate" before and "--dry-run" after, through
// granrheo::app::ParseSimulate. Contract: it returns -1 (a valid request) or
// an exit code (0 after --help, 2 after a named complaint); a crash, an
// escaping exception, an abort or a sanitizer report is a bug.
//
// No files: as in fuzz_simulate_config.cpp, the harness works in a private
// temp directory, skips inputs containing '/', and traps if anything is left
// there (ParseSimulate only probes outputs; --config names a file there, and
// none exists).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "app/simulate_request.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (text.find('/') != std::string::npos) return -1;  // -1: not added to the corpus
  const std::filesystem::path& dir = granrheo::fuzz::WorkDir("simulate_cli");
  std::vector<std::string> words = {"simulate"};
  std::string word;
  bool open = false;
  for (const char c : text) {
    if (c == '\n' || c == '\0') {
      words.push_back(word);
      word.clear();
      open = false;
    } else {
      word += c;
      open = true;
    }
  }
  if (open) words.push_back(word);
  if (words.size() > 200) return -1;  // length is not what is fuzzed
  words.emplace_back("--dry-run");
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  granrheo::app::SimulateRequest request;
  int code;
  {
    granrheo::fuzz::Mute mute;
    code = granrheo::app::ParseSimulate(static_cast<int>(words.size()), argv.data(), request);
  }
  if (code != -1 && code != 0 && code != 2) __builtin_trap();
  if (code == -1 && !request.dry_run) __builtin_trap();
  if (granrheo::fuzz::OtherEntries(dir, "") != 0) __builtin_trap();  // left a file
  return 0;
}
