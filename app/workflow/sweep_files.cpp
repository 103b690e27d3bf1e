#include "app/workflow/sweep_files.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <fstream>
#include <map>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "common/format.hpp"
#include "dem/io/atomic_file.hpp"
#include "dem/io/measurements_csv.hpp"
#include "dem/io/run_file.hpp"
#include "granrheo/version.hpp"

namespace fs = std::filesystem;
namespace io = granrheo::dem::io;

namespace granrheo::workflow {

namespace {

std::string Quote(const std::string& s) {
  std::string q = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    if (c == '\n') {
      q += "\\n";
      continue;
    }
    q += c;
  }
  return q + "\"";
}

template <typename T, typename F>
std::string Array(const std::vector<T>& v, F&& text) {
  std::string a = "[";
  for (std::size_t i = 0; i < v.size(); ++i) a += (i ? ", " : "") + text(v[i]);
  return a + "]";
}

std::string StringArray(const std::vector<std::string>& v) { return Array(v, Quote); }

// The quoted strings of a JSON array text, unescaped.
std::vector<std::string> ParseStringArray(const std::string& text) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '"') continue;
    std::string s;
    for (++i; i < text.size() && text[i] != '"'; ++i) {
      if (text[i] == '\\' && i + 1 < text.size()) {
        ++i;
        s += text[i] == 'n' ? '\n' : text[i];
      } else {
        s += text[i];
      }
    }
    out.push_back(s);
  }
  return out;
}

std::vector<std::string> ParseNumberArray(const std::string& text) {
  std::string inner = text;
  inner.erase(std::remove_if(inner.begin(), inner.end(), [](char c) { return c == '[' || c == ']' || c == ' '; }),
              inner.end());
  std::vector<std::string> out;
  std::stringstream in(inner);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(item);
  return out;
}

bool IsRunFile(const fs::path& p) {
  try {
    return io::ReadStringAttribute(p, "/", "format") == "granrheo-run";
  } catch (const std::exception&) {
    return false;
  }
}

// The options as "--flag value" groups in sorted order, so that the same
// options given in another order compare equal.
std::vector<std::string> CanonicalOptions(const std::vector<std::string>& words) {
  std::vector<std::string> groups;
  for (const auto& w : words) {
    if (groups.empty() || w.starts_with("--")) groups.push_back(w);
    else groups.back() += " " + w;
  }
  std::sort(groups.begin(), groups.end());
  return groups;
}

}  // namespace

std::string CaseFileName(double I, double C, double K, std::uint64_t seed) {
  std::ostringstream file;
  file << "I" << I << "_C" << C << "_K" << K << "_s" << seed << ".h5";
  return file.str();
}

std::string SweepPlan::Difference(const SweepPlan& o) const {
  auto numbers = [](const std::vector<double>& v) { return Array(v, format::RoundTrip); };
  auto seeds_text = [](const std::vector<std::uint64_t>& v) {
    return Array(v, [](std::uint64_t s) { return std::to_string(s); });
  };
  const std::pair<const char*, std::pair<std::string, std::string>> fields[] = {
      {"I", {numbers(I), numbers(o.I)}},
      {"C", {numbers(C), numbers(o.C)}},
      {"K", {numbers(K), numbers(o.K)}},
      {"seeds", {seeds_text(seeds), seeds_text(o.seeds)}},
      {"simulate_options",
       {StringArray(CanonicalOptions(simulate_options)), StringArray(CanonicalOptions(o.simulate_options))}},
      {"shard count", {std::to_string(shard_count), std::to_string(o.shard_count)}},
      {"grid", {StringArray(grid), StringArray(o.grid)}},
  };
  for (const auto& [name, values] : fields)
    if (values.first != values.second) return std::string(name) + ": " + values.first + " vs " + values.second;
  return {};
}

void WritePlan(const fs::path& dir, const SweepPlan& p) {
  std::ostringstream j;
  j << "{\n"
    << "  \"format\": \"granrheo-sweep-plan\",\n"
    << "  \"I\": " << Array(p.I, format::RoundTrip) << ",\n"
    << "  \"C\": " << Array(p.C, format::RoundTrip) << ",\n"
    << "  \"K\": " << Array(p.K, format::RoundTrip) << ",\n"
    << "  \"seeds\": " << Array(p.seeds, [](std::uint64_t s) { return std::to_string(s); }) << ",\n"
    << "  \"simulate_options\": " << StringArray(p.simulate_options) << ",\n"
    << "  \"shard\": \"" << p.shard_index << "/" << p.shard_count << "\",\n"
    << "  \"grid\": " << StringArray(p.grid) << ",\n"
    << "  \"cases\": " << StringArray(p.cases) << "\n"
    << "}\n";
  io::WriteTextAtomically(dir / "sweep.json", j.str());
}

SweepPlan ReadPlan(const fs::path& dir) {
  const fs::path path = dir / "sweep.json";
  std::ifstream in(path);
  if (!in) throw std::runtime_error("'" + path.string() + "': cannot read (not a sweep directory?)");
  std::map<std::string, std::string> raw;
  std::string line;
  while (std::getline(in, line)) {
    const auto colon = line.find("\": ");
    const auto open = line.find('"');
    if (colon == std::string::npos || open == std::string::npos || open > colon) continue;
    std::string value = line.substr(colon + 3);
    if (!value.empty() && value.back() == ',') value.pop_back();
    raw[line.substr(open + 1, colon - open - 1)] = value;
  }
  auto need = [&](const char* key) -> const std::string& {
    const auto it = raw.find(key);
    if (it == raw.end()) throw std::runtime_error("'" + path.string() + "': no \"" + key + "\" line");
    return it->second;
  };
  if (need("format") != "\"granrheo-sweep-plan\"")
    throw std::runtime_error("'" + path.string() + "': not a granrheo sweep plan");
  SweepPlan p;
  auto doubles = [&](const char* key) {
    std::vector<double> v;
    for (const auto& s : ParseNumberArray(need(key))) v.push_back(std::strtod(s.c_str(), nullptr));
    return v;
  };
  p.I = doubles("I");
  p.C = doubles("C");
  p.K = doubles("K");
  for (const auto& s : ParseNumberArray(need("seeds"))) p.seeds.push_back(std::stoull(s));
  p.simulate_options = ParseStringArray(need("simulate_options"));
  const auto shard = ParseStringArray(need("shard"));
  if (shard.size() != 1 || std::sscanf(shard[0].c_str(), "%zu/%zu", &p.shard_index, &p.shard_count) != 2)
    throw std::runtime_error("'" + path.string() + "': bad \"shard\" line");
  p.grid = ParseStringArray(need("grid"));
  p.cases = ParseStringArray(need("cases"));
  return p;
}

std::vector<fs::path> RunFilesIn(const fs::path& dir, const std::vector<std::string>& grid, std::ostream& notes) {
  std::vector<fs::path> others;
  std::map<std::string, fs::path> by_name;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file() || e.path().extension() != ".h5") continue;
    if (e.path().filename().string().starts_with(".")) continue;  // a writer's temp file
    if (e.path().filename().string().ends_with(".ckpt.h5")) continue;  // an interrupted case's checkpoint
    if (!IsRunFile(e.path())) {
      notes << "not a granrheo run file, not listed: " << e.path().string() << "\n";
      continue;
    }
    by_name.emplace(e.path().filename().string(), e.path());
  }
  std::vector<fs::path> out;
  for (const auto& name : grid) {
    if (const auto it = by_name.find(name); it != by_name.end()) {
      out.push_back(it->second);
      by_name.erase(it);
    }
  }
  for (const auto& [name, path] : by_name) out.push_back(path);  // std::map: by name
  return out;
}

std::size_t WriteDataset(const fs::path& dir, const std::vector<std::string>& grid, std::ostream& notes) {
  std::size_t rows = 0;
  io::WriteMeasurementsCsv(dir / "measurements.csv", [&] {
    const auto files = RunFilesIn(dir, grid, notes);
    std::vector<std::string> csv;
    std::vector<std::string> names;
    for (const auto& f : files) {
      csv.push_back(io::MeasurementsCsvRowOfRunFile(f));
      names.push_back(f.filename().string());
    }
    std::ostringstream j;
    j << "{\n"
      << "  \"format\": \"granrheo-measurements\",\n"
      << "  \"csv\": \"measurements.csv\",\n"
      << "  \"row_files\": " << StringArray(names) << ",\n"
      << "  \"granrheo_version\": " << Quote(granrheo::kVersion) << ",\n"
      << "  \"git_describe\": " << Quote(granrheo::kGitDescribe) << ",\n"
      << "  \"written_utc\": \"" << io::UtcNow() << "\"\n"
      << "}\n";
    io::WriteTextAtomically(dir / "measurements.json", j.str());
    rows = csv.size();
    return csv;
  });
  return rows;
}

}  // namespace granrheo::workflow
