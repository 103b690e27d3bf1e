// granrheo merge --dir OUT SHARD_DIR...: join the directories of the shards of
// one sweep (`granrheo sweep --shard i/n`, e.g. the tasks of a job array) into
// OUT: their run files, and OUT/measurements.csv with the rows in the order
// the single-process sweep writes them. Refuses, naming them, shards of
// different plans (grid, simulate options), the same shard twice, and a case
// present in two shard directories. Exit: 0 merged, 1 I/O failure, 2 refused.
#include <boost/program_options.hpp>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "app/workflow/sweep_files.hpp"
#include "dem/io/atomic_file.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace {

constexpr const char* kName = "granrheo merge";

int BadInput(const std::string& message) { return granrheo::app::ReportBadInput(kName, message); }

// Copies `from` to `to` complete or not at all (a hard link when possible).
void CopyRunFile(const fs::path& from, const fs::path& to) {
  granrheo::dem::io::AtomicFile out(to);
  std::error_code ec;
  fs::create_hard_link(from, out.temp_path(), ec);
  if (ec) fs::copy_file(from, out.temp_path(), fs::copy_options::overwrite_existing);
  out.Commit();
}

}  // namespace

int granrheo::app::RunMerge(int argc, char** argv) {
  std::string out;
  std::vector<std::string> shards;
  po::options_description opts("Merge");
  opts.add_options()
      ("dir", po::value(&out)->required(), "output directory: the shards' run files + measurements.csv")
      ("help,h", "show this help");
  po::options_description hidden;
  hidden.add_options()("shard-dir", po::value(&shards));
  po::options_description all;
  all.add(opts).add(hidden);
  po::positional_options_description positional;
  positional.add("shard-dir", -1);
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(argc, argv).options(all).positional(positional).run(), vm);
    if (vm.count("help")) {
      std::cout << "usage: granrheo merge --dir OUT SHARD_DIR...\n\n"
                   "Joins the output directories of 'granrheo sweep --shard i/n' runs of one sweep:\n"
                   "links (or copies) every run file of the grid into OUT and writes\n"
                   "OUT/measurements.csv in grid order, the rows the single-process sweep writes.\n"
                   "Refuses shards of different plans, the same shard twice and a case present in\n"
                   "two shard directories, naming them. Shards that share one directory need no\n"
                   "merge: that directory's measurements.csv already lists every run file in it.\n\n"
                << opts << "\n";
      return 0;
    }
    po::notify(vm);
  } catch (const po::error& e) {
    return BadInput(e.what());
  }
  if (shards.empty()) return BadInput("no shard directory given (granrheo merge --dir OUT SHARD_DIR...)");

  std::vector<granrheo::workflow::SweepPlan> plans;
  try {
    for (const auto& s : shards) plans.push_back(granrheo::workflow::ReadPlan(s));
  } catch (const std::exception& e) {
    return BadInput(e.what());
  }
  std::error_code ec;
  for (std::size_t k = 0; k < shards.size(); ++k) {
    if (fs::exists(out, ec) && fs::equivalent(out, shards[k], ec))
      return BadInput("--dir '" + out + "' is the shard directory '" + shards[k] + "' (merge into a new one)");
    if (const std::string diff = plans[0].Difference(plans[k]); !diff.empty())
      return BadInput("'" + shards[k] + "' is not a shard of the sweep in '" + shards[0] + "': plans differ in " + diff);
    for (std::size_t j = 0; j < k; ++j)
      if (plans[j].shard_index == plans[k].shard_index)
        return BadInput("'" + shards[j] + "' and '" + shards[k] + "' are both shard " +
                        std::to_string(plans[k].shard_index) + "/" + std::to_string(plans[k].shard_count));
  }

  // Every grid case's run file, from exactly one shard directory.
  const std::vector<std::string>& grid = plans[0].grid;
  const std::set<std::string> in_grid(grid.begin(), grid.end());
  std::map<std::string, fs::path> source;  // run file name -> its path
  std::ostringstream notes;
  for (const auto& s : shards) {
    for (const fs::path& f : granrheo::workflow::RunFilesIn(s, grid, notes)) {
      const std::string name = f.filename().string();
      if (!in_grid.count(name)) {
        notes << "not a case of this sweep's grid, not merged: " << f.string() << "\n";
        continue;
      }
      if (const auto it = source.find(name); it != source.end())
        return BadInput("case " + name + " is in two shard directories: '" + it->second.parent_path().string() +
                        "' and '" + s + "' (overlapping shards)");
      source.emplace(name, f);
    }
  }

  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out)) return BadInput("--dir: cannot create directory '" + out + "'");
  try {
    for (const auto& [name, from] : source) CopyRunFile(from, fs::path(out) / name);
    granrheo::workflow::SweepPlan merged = plans[0];
    merged.shard_index = merged.shard_count = 1;
    merged.cases.clear();
    for (const auto& name : grid)
      if (source.count(name)) merged.cases.push_back(name);
    granrheo::workflow::WritePlan(out, merged);
    const std::size_t rows = granrheo::workflow::WriteDataset(out, grid, notes);
    std::cout << notes.str() << "merged " << source.size() << " run file(s) from " << shards.size()
              << " shard(s); wrote " << (fs::path(out) / "measurements.csv").string() << " (" << rows << " rows)\n";
  } catch (const std::exception& e) {
    std::cerr << kName << ": " << e.what() << "\n";
    return 1;
  }
  std::set<std::size_t> given;
  for (const auto& p : plans) given.insert(p.shard_index);
  if (given.size() < plans[0].shard_count || source.size() < grid.size()) {
    std::cerr << kName << ": warning: " << source.size() << " of " << grid.size() << " cases present; shards given: "
              << given.size() << " of " << plans[0].shard_count << "\n";
  }
  return 0;
}
