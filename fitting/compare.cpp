#include "fitting/compare.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

namespace granrheo::fitting {
namespace {

std::optional<double> Finite(double v) {
  if (std::isfinite(v)) return v;
  return std::nullopt;
}

std::string Num(const std::optional<double>& v, const char* fmt = "%.4g") {
  if (!v) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, *v);
  return buf;
}

std::string JsonNum(const std::optional<double>& v) {
  if (!v || !std::isfinite(*v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", *v);
  return buf;
}

std::string CsvNum(const std::optional<double>& v) {
  if (!v || !std::isfinite(*v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", *v);
  return buf;
}

std::string JsonStr(const std::string& s) {
  std::string o = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\t': o += "\\t"; break;
      case '\r': o += "\\r"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          o += buf;
        } else {
          o += static_cast<char>(c);
        }
    }
  }
  return o + "\"";
}

std::string CsvStr(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

// Markdown cell: no pipes or newlines.
std::string Cell(std::string s) {
  for (auto& c : s)
    if (c == '|' || c == '\n') c = ' ';
  return s;
}

}  // namespace

std::string VerdictForZ(double z, const ComparisonOptions& o) {
  if (!std::isfinite(z)) return "not identifiable";
  const double a = std::fabs(z);
  if (a <= o.agree_z) return "agrees";
  if (a <= o.tension_z) return "tension";
  return "disagrees";
}

ComparisonTable Compare(const std::vector<LawFit>& fits, const PaperConstants& paper,
                        const ComparisonOptions& options, const std::string& provenance) {
  ComparisonTable t;
  t.provenance = provenance;
  t.paper_path = paper.path;
  for (const auto& f : fits) {
    const FitSummary& s = f.summary;
    FitRecord rec;
    rec.law = f.law;
    rec.n = s.n;
    rec.p = s.p;
    if (s.n > s.p) rec.chi2_dof = Finite(s.chi2_dof);
    rec.converged = s.converged;
    rec.identifiable = s.identifiable;
    rec.provenance = s.provenance;
    rec.warnings = s.warnings;
    rec.notes = f.notes;
    t.fits.push_back(rec);

    for (const auto& e : s.parameters) {
      bool fixed = false;
      for (const auto& x : f.fixed) fixed = fixed || x == e.name;
      if (fixed) continue;
      ParameterComparison r;
      r.name = e.name + f.param_suffix;
      r.law = f.law;
      r.n = s.n;
      r.chi2_dof = rec.chi2_dof;
      r.value = Finite(e.value);
      const bool se_ok = std::isfinite(e.se) && e.se > 0;
      if (se_ok) r.se = e.se;
      if (std::isfinite(e.ci_low) && std::isfinite(e.ci_high) && se_ok) {
        r.ci_low = e.ci_low;
        r.ci_high = e.ci_high;
      }
      r.ci_method = e.ci_method == IntervalMethod::kProfileLikelihood ? "profile" : "student-t";
      if (const auto* pc = paper.Find(r.name)) {
        r.paper = pc->value;
        r.paper_se = pc->se;
        r.paper_source = pc->source;
        if (r.value) r.diff = *r.value - pc->value;
      }
      // The first failing condition names the verdict; z only when it means something.
      if (!s.converged) {
        r.verdict = "not converged";
      } else if (!s.identifiable || !se_ok || !r.value) {
        r.verdict = "not identifiable";
      } else if (e.at_bound) {
        r.verdict = "at bound";
      } else if (!r.paper) {
        r.verdict = "no paper value";
      } else if (!r.paper_se && options.missing_paper_se == MissingPaperSe::kNoVerdict) {
        r.verdict = "no paper SE";
      } else {
        const double pse = r.paper_se.value_or(0.0);
        r.z = *r.diff / std::sqrt(e.se * e.se + pse * pse);
        r.verdict = VerdictForZ(*r.z, options);
      }
      // An estimate from a fit that did not converge or cannot identify it is
      // no number to stand behind: the table shows n/a (FullReport has the rest).
      if (r.verdict == "not converged" || r.verdict == "not identifiable") {
        r.value.reset();
        r.se.reset();
        r.ci_low.reset();
        r.ci_high.reset();
        r.diff.reset();
      }
      t.parameters.push_back(r);
    }
  }
  return t;
}

std::string ComparisonTable::Markdown() const {
  std::ostringstream o;
  o << "## Fitted constants vs Macaulay & Rognon\n\n";
  o << "| law | parameter | fitted ± SE | 95% CI | paper ± SE | difference | z | verdict |\n";
  o << "|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : parameters) {
    std::string ci = "n/a";
    if (r.ci_low && r.ci_high)
      ci = "[" + Num(r.ci_low) + ", " + Num(r.ci_high) + "] " + r.ci_method;
    std::string pap = "n/a";
    if (r.paper) pap = Num(r.paper) + " ± " + (r.paper_se ? Num(r.paper_se) : std::string("?"));
    o << "| " << Cell(r.law) << " | " << Cell(r.name) << " | " << Num(r.value) << " ± "
      << Num(r.se) << " | " << ci << " | " << pap << " | " << Num(r.diff, "%+.3g") << " | "
      << Num(r.z, "%+.2f") << " | " << r.verdict << " |\n";
  }
  auto join = [](const std::vector<std::string>& v) {
    std::string w;
    for (std::size_t k = 0; k < v.size(); ++k) {
      if (k) w += "; ";
      w += v[k];
    }
    return w.empty() ? std::string("-") : w;
  };
  o << "\n| fit | n | p | chi2/dof | converged | identifiable | data | warnings | notes |\n";
  o << "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& f : fits) {
    o << "| " << Cell(f.law) << " | " << f.n << " | " << f.p << " | " << Num(f.chi2_dof) << " | "
      << (f.converged ? "yes" : "no") << " | " << (f.identifiable ? "yes" : "no") << " | "
      << Cell(f.provenance.empty() ? "-" : f.provenance) << " | " << Cell(join(f.warnings))
      << " | " << Cell(join(f.notes)) << " |\n";
  }
  if (!notes.empty()) {
    o << "\nNotes:\n";
    for (const auto& n : notes) o << "- " << n << "\n";
  }
  o << "\nz = (fitted - paper) / sqrt(SE^2 + paper SE^2); agrees |z| <= 2, tension |z| <= 3, "
       "disagrees beyond.\n";
  o << "Data: " << (provenance.empty() ? "(not recorded)" : provenance) << "\n";
  o << "Paper constants: " << paper_path << "\n";
  return o.str();
}

std::string ComparisonTable::Csv() const {
  std::ostringstream o;
  o << "# data: " << provenance << "\n# paper: " << paper_path << "\n";
  o << "name,law,value,se,ci_low,ci_high,ci_method,paper,paper_se,diff,z,verdict,n,chi2_dof,"
       "paper_source\n";
  for (const auto& r : parameters) {
    o << CsvStr(r.name) << "," << CsvStr(r.law) << "," << CsvNum(r.value) << "," << CsvNum(r.se)
      << "," << CsvNum(r.ci_low) << "," << CsvNum(r.ci_high) << "," << r.ci_method << ","
      << CsvNum(r.paper) << "," << CsvNum(r.paper_se) << "," << CsvNum(r.diff) << ","
      << CsvNum(r.z) << "," << CsvStr(r.verdict) << "," << r.n << "," << CsvNum(r.chi2_dof)
      << "," << CsvStr(r.paper_source) << "\n";
  }
  return o.str();
}

std::string ComparisonTable::Json() const {
  std::ostringstream o;
  o << "{\n  \"parameters\": [";
  for (std::size_t k = 0; k < parameters.size(); ++k) {
    const auto& r = parameters[k];
    o << (k ? "," : "") << "\n    {\"name\": " << JsonStr(r.name) << ", \"law\": " << JsonStr(r.law)
      << ", \"value\": " << JsonNum(r.value) << ", \"se\": " << JsonNum(r.se) << ", \"ci95\": ";
    if (r.ci_low && r.ci_high)
      o << "[" << JsonNum(r.ci_low) << ", " << JsonNum(r.ci_high) << "]";
    else
      o << "null";
    o << ", \"ci_method\": " << JsonStr(r.ci_method) << ", \"paper\": " << JsonNum(r.paper)
      << ", \"paper_se\": " << JsonNum(r.paper_se) << ", \"diff\": " << JsonNum(r.diff)
      << ", \"z\": " << JsonNum(r.z) << ", \"verdict\": " << JsonStr(r.verdict) << "}";
  }
  o << "\n  ],\n  \"fits\": [";
  for (std::size_t k = 0; k < fits.size(); ++k) {
    const auto& f = fits[k];
    o << (k ? "," : "") << "\n    {\"law\": " << JsonStr(f.law) << ", \"n\": " << f.n
      << ", \"p\": " << f.p << ", \"chi2_dof\": " << JsonNum(f.chi2_dof)
      << ", \"converged\": " << (f.converged ? "true" : "false")
      << ", \"identifiable\": " << (f.identifiable ? "true" : "false") << ", \"warnings\": [";
    for (std::size_t w = 0; w < f.warnings.size(); ++w)
      o << (w ? ", " : "") << JsonStr(f.warnings[w]);
    o << "], \"notes\": [";
    for (std::size_t w = 0; w < f.notes.size(); ++w) o << (w ? ", " : "") << JsonStr(f.notes[w]);
    o << "], \"provenance\": " << JsonStr(f.provenance) << "}";
  }
  o << "\n  ],\n  \"notes\": [";
  for (std::size_t k = 0; k < notes.size(); ++k) o << (k ? ", " : "") << JsonStr(notes[k]);
  o << "],\n  \"provenance\": " << JsonStr(provenance) << ",\n  \"paper_file\": "
    << JsonStr(paper_path) << "\n}\n";
  return o.str();
}

void WriteFileAtomically(const std::string& path, const std::string& content) {
  const std::filesystem::path target(path);
  std::string tmp_name = ".";
  tmp_name += target.filename().string();
  tmp_name += ".tmp.";
  tmp_name += std::to_string(::getpid());
  const std::filesystem::path tmp = target.parent_path() / tmp_name;
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out << content;
    out.flush();
    if (!out) {
      out.close();
      std::filesystem::remove(tmp);
      throw std::runtime_error("write failed: " + tmp.string());
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, target, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    throw std::runtime_error("cannot rename " + tmp.string() + " to " + path + ": " + ec.message());
  }
}

void WriteComparisonFiles(const ComparisonTable& table, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create output directory " + dir + ": " + ec.message());
  const std::filesystem::path d(dir);
  // Render everything first, so a rendering failure leaves no files.
  const std::string md = table.Markdown(), csv = table.Csv(), json = table.Json();
  WriteFileAtomically((d / "comparison.md").string(), md);
  WriteFileAtomically((d / "comparison.csv").string(), csv);
  WriteFileAtomically((d / "comparison.json").string(), json);
}

}  // namespace granrheo::fitting
