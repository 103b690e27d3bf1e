// libFuzzer: any bytes as the INI file of `granrheo simulate --config FILE
// --dry-run`, through granrheo::app::ParseSimulate (app/cmd_simulate.cpp,
// ParseConfig). Contract: it returns -1 (a valid request) or an exit code (0
// after help, 2 after a named complaint); a crash, an escaping exception, an
// abort or a sanitizer report is a bug.
//
// No files: ParseSimulate never runs the simulation (RunSimulate does, and
// stops after parsing on --dry-run). It does test-create every output it is
// given (--out, --csv, --checkpoint, the log): a probe file beside each,
// removed at once. So the harness works in a private temp directory
// (fuzz_support.hpp), skips inputs containing '/' (every path an input names
// is then relative to that directory; "." and ".." are refused as
// directories), and traps if anything but its own INI file is left there.
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "app/simulate_request.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (text.find('/') != std::string::npos) return -1;  // -1: not added to the corpus
  const std::filesystem::path& dir = granrheo::fuzz::WorkDir("simulate_config");
  const std::string ini = (dir / "input.ini").string();
  {
    std::ofstream out(ini, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out) __builtin_trap();
  }
  std::string words[] = {"simulate", "--config", ini, "--dry-run"};
  char* argv[] = {words[0].data(), words[1].data(), words[2].data(), words[3].data(), nullptr};
  granrheo::app::SimulateRequest request;
  int code;
  {
    granrheo::fuzz::Mute mute;
    code = granrheo::app::ParseSimulate(4, argv, request);
  }
  if (code != -1 && code != 0 && code != 2) __builtin_trap();
  if (code == -1 && !request.dry_run) __builtin_trap();  // --dry-run must survive any INI
  if (granrheo::fuzz::OtherEntries(dir, "input.ini") != 0) __builtin_trap();  // left a file
  return 0;
}
