#include "app/workflow/reproduce_plan.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "common/data_dir.hpp"
#include "common/format.hpp"

namespace fs = std::filesystem;

namespace granrheo::workflow {
namespace {

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

// "0.01, 0.03 ,0.1" -> "0.01,0.03,0.1" (the sweep's list form); throws naming
// the bad item.
std::string NumberList(const std::string& text) {
  std::stringstream in(text);
  std::string item, out;
  int n = 0;
  while (std::getline(in, item, ',')) {
    item = Trim(item);
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(v))
      throw std::invalid_argument("'" + item + "' is not a number (expected a comma list)");
    out += (n++ ? "," : "") + item;
  }
  if (n == 0) throw std::invalid_argument("empty list");
  return out;
}

class Parser {
 public:
  explicit Parser(const fs::path& path) : path_(path) {}

  ReproducePlan Parse() {
    std::ifstream in(path_);
    if (!in) throw std::invalid_argument(path_.string() + ": cannot read the plan file");
    plan_.path = path_.string();
    std::string line;
    while (std::getline(in, line)) {
      ++line_no_;
      line = Trim(line.substr(0, line.find('#')));
      if (line.empty()) continue;
      if (line.front() == '[') {
        Section(line);
        continue;
      }
      const auto eq = line.find('=');
      if (eq == std::string::npos) Fail("expected 'key = value' or '[series NAME]', got '" + line + "'");
      Key(Trim(line.substr(0, eq)), Trim(line.substr(eq + 1)));
    }
    Check();
    return plan_;
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const {
    throw std::invalid_argument(path_.string() + ":" + std::to_string(line_no_) + ": " + what);
  }

  void Section(const std::string& line) {
    std::istringstream w(line.substr(1, line.find(']') == std::string::npos ? 0 : line.find(']') - 1));
    std::string kind, name;
    w >> kind >> name;
    if (line.back() != ']' || kind != "series" || name.empty())
      Fail("expected '[series NAME]', got '" + line + "'");
    for (const auto& s : plan_.series)
      if (s.name == name) Fail("series '" + name + "' given twice");
    plan_.series.push_back({name, "", "", ""});
  }

  void Key(const std::string& key, const std::string& value) {
    if (seen_[Scope() + key]++) Fail(key + ": given twice" + (plan_.series.empty() ? "" : " in this series"));
    try {
      if (!plan_.series.empty()) {
        PlanSeries& s = plan_.series.back();
        if (key == "I") s.I = NumberList(value);
        else if (key == "C") s.C = NumberList(value);
        else if (key == "K") s.K = NumberList(value);
        else Fail("unknown key '" + key + "' in a series (known: I, C, K)");
        return;
      }
      if (key == "description") plan_.description = value;
      else if (key == "identifies") plan_.identifies = value;
      else if (key == "sweep_flags") plan_.sweep_flags = value;
      else if (key == "grains") plan_.grains = Grains(value);
      else if (key == "strain") plan_.strain = Strain(value);
      else if (key == "seeds") plan_.seeds = Seeds(value);
      else Fail("unknown key '" + key + "' (known: description, identifies, grains, strain, seeds, sweep_flags, "
                "and I, C, K in a [series NAME])");
    } catch (const std::invalid_argument& e) {
      if (std::string(e.what()).starts_with(path_.string())) throw;
      Fail(key + ": " + e.what());
    }
  }

  std::string Scope() const { return plan_.series.empty() ? "" : plan_.series.back().name + "."; }

  static int Grains(const std::string& v) {
    char* end = nullptr;
    const long n = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || *end != '\0' || n < 100 || n > 100000000)
      throw std::invalid_argument("'" + v + "' is not an integer >= 100");
    return static_cast<int>(n);
  }
  static double Strain(const std::string& v) {
    char* end = nullptr;
    const double s = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0' || !(s > 0) || !std::isfinite(s))
      throw std::invalid_argument("'" + v + "' is not a number > 0");
    return s;
  }
  static std::string Seeds(const std::string& v) {
    const std::string list = NumberList(v);
    std::stringstream in(list);
    for (std::string item; std::getline(in, item, ',');)
      if (item.find_first_not_of("0123456789") != std::string::npos)
        throw std::invalid_argument("'" + item + "' is not a non-negative integer");
    return list;
  }

  void Check() {
    if (plan_.grains == 0) Fail("grains: missing (e.g. grains = 2000)");
    if (plan_.strain == 0) Fail("strain: missing (e.g. strain = 15)");
    if (plan_.series.empty()) Fail("no [series NAME] section: nothing to run");
    for (const auto& s : plan_.series) {
      if (s.I.empty()) Fail("series '" + s.name + "': I missing");
      if (s.C.empty()) Fail("series '" + s.name + "': C missing");
      if (s.K.empty()) Fail("series '" + s.name + "': K missing");
    }
  }

  fs::path path_;
  int line_no_ = 0;
  ReproducePlan plan_;
  std::map<std::string, int> seen_;
};

}  // namespace

std::vector<std::string> ReproducePlan::SimulateWords() const {
  std::vector<std::string> w = {"--grains", std::to_string(grains), "--strain", format::RoundTripG(strain)};
  std::istringstream extra(sweep_flags);
  bool threads = false;
  for (std::string word; extra >> word;) {
    threads = threads || word.starts_with("--threads");
    w.push_back(word);
  }
  // Run files record the thread count and a rerun must match it: one fixed
  // default, so that changing --jobs never invalidates finished cases.
  if (!threads) w.insert(w.end(), {"--threads", "1"});
  return w;
}

std::vector<std::string> ReproducePlan::SweepWords(const PlanSeries& s) const {
  std::vector<std::string> w = {"--I", s.I, "--C", s.C, "--K", s.K, "--seeds", seeds};
  for (auto& word : SimulateWords()) w.push_back(std::move(word));
  return w;
}

std::vector<double> ReproducePlan::Values(const std::string& list) {
  std::vector<double> v;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ',');) v.push_back(std::stod(item));
  return v;
}

std::vector<std::uint64_t> ReproducePlan::SeedValues() const {
  std::vector<std::uint64_t> out;
  for (const double s : Values(seeds)) out.push_back(static_cast<std::uint64_t>(s));
  return out;
}

std::string ReproducePlan::Text() const {
  std::ostringstream o;
  o << "grains = " << grains << "\nstrain = " << format::RoundTripG(strain) << "\nseeds = " << seeds << "\n";
  if (!sweep_flags.empty()) o << "sweep_flags = " << sweep_flags << "\n";
  for (const auto& s : series) o << "[series " << s.name << "] I = " << s.I << "; C = " << s.C << "; K = " << s.K << "\n";
  return o.str();
}

ReproducePlan ReadReproducePlan(const fs::path& path) { return Parser(path).Parse(); }

fs::path ProfilePlanPath(const std::string& profile) {
  const fs::path dir = DataDirectory() / "plans";
  const fs::path p = dir / (profile + ".plan");
  if (profile.find('/') == std::string::npos && fs::exists(p)) return p;
  std::string known;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".plan") known += (known.empty() ? "" : ", ") + e.path().stem().string();
  const char* env = std::getenv("GRANRHEO_DATA");
  throw std::invalid_argument("--profile: no plan '" + profile + "' in " + dir.string() +
                              " (known: " + (known.empty() ? "none" : known) + ")" +
                              (env && *env ? std::string("; GRANRHEO_DATA chose that directory") : std::string()));
}

}  // namespace granrheo::workflow
