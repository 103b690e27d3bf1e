#pragma once
// Small helpers shared by the subcommands (app/cmd_*.cpp).

#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <boost/program_options.hpp>

#include "app/workflow/check_case.hpp"

namespace granrheo::app {

// "granrheo <command>: <message>" and a pointer to --help on stderr; returns
// the bad-input exit code 2. Defined in app/cli.cpp.
int ReportBadInput(const char* command, const std::string& message);

// workflow::CheckOutputPath (app/workflow/check_case.hpp), for the commands.
using workflow::CheckOutputPath;

// "0.01,0.03,0.1" -> numbers; throws std::invalid_argument naming the flag.
std::vector<double> ParseList(const std::string& flag, const std::string& text);


// Command-line style of every subcommand: boost's default without guessing,
// so an abbreviation (--gra) never quietly means --grains.
inline constexpr int kNoGuessing = boost::program_options::command_line_style::default_style &
                                   ~boost::program_options::command_line_style::allow_guessing;

// boost::program_options (1.74) fills its error messages by replacing
// %value%, %canonical_option%, ... until none is left, so a word that itself
// holds such a placeholder makes the error's what() loop forever
// (`granrheo simulate --I %value%` hung; found by the fuzz targets). Returns
// the first placeholder-like "%name%" in `word`, "" when there is none:
// callers refuse such a word before boost sees it.
inline std::string BoostPlaceholderIn(const std::string& word) {
  for (std::size_t a = word.find('%'); a != std::string::npos; a = word.find('%', a + 1)) {
    std::size_t b = a + 1;
    while (b < word.size() && ((word[b] >= 'a' && word[b] <= 'z') || word[b] == '_')) ++b;
    if (b > a + 1 && b < word.size() && word[b] == '%') return word.substr(a, b - a + 1);
  }
  return "";
}

// Parses argv into vm with kNoGuessing; returns the first word no option took
// ("" when none), which the caller refuses. Throws boost's po::error.
inline std::string ParseStrictly(int argc, char** argv,
                                 const boost::program_options::options_description& opts,
                                 boost::program_options::variables_map& vm) {
  namespace po = boost::program_options;
  for (int i = 1; i < argc; ++i)
    if (const std::string ph = BoostPlaceholderIn(argv[i]); !ph.empty())
      throw po::error("argument '" + std::string(argv[i]) + "' contains '" + ph + "', which no option takes");
  const auto parsed = po::command_line_parser(argc, argv).options(opts).style(kNoGuessing).run();
  const auto unused = po::collect_unrecognized(parsed.options, po::include_positional);
  if (!unused.empty()) return unused.front();
  po::store(parsed, vm);
  po::notify(vm);
  return "";
}

// ParseStrictly with every command's answers: -1 to go on; 0 after --help
// (`usage`, then `opts`, printed); 2 after a word no option takes or a boost
// error, reported as `command` (ReportBadInput).
inline int ParseOrHelp(int argc, char** argv, const boost::program_options::options_description& opts,
                       boost::program_options::variables_map& vm, const char* command, const char* usage = "") {
  try {
    // No abbreviated flags (--da is not --data); no word may be left unused.
    if (const std::string unused = ParseStrictly(argc, argv, opts, vm); !unused.empty())
      return ReportBadInput(command, "unexpected argument '" + unused + "'");
  } catch (const boost::program_options::error& e) {
    return ReportBadInput(command, e.what());
  }
  if (vm.count("help")) {
    std::cout << usage << opts << "\n";
    return 0;
  }
  return -1;
}

}  // namespace granrheo::app
