#include "fitting/compare.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

#include "fitting/statistics.hpp"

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

std::string VerdictForZ(double z, double q_agree, double q_tension) {
  if (!std::isfinite(z)) return "not identifiable";
  const double a = std::fabs(z);
  if (a <= q_agree) return "agrees";
  if (a <= q_tension) return "tension";
  return "disagrees";
}

bool ComparisonOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(tension_confidence > 0 && tension_confidence < 1))
    return fail("tension_confidence must be in (0, 1)");
  if (!(misfit_p > 0 && misfit_p < 1)) return fail("misfit_p must be in (0, 1)");
  if (!(outlier_sigma > 0)) return fail("outlier_sigma must be > 0");
  return true;
}

namespace {

// The fit's record: quality (chi^2 p-value, AIC/BIC as lmfit defines them),
// covariance, residuals with their sources, and residuals beyond the limit.
FitRecord RecordOf(const LawFit& f, const ComparisonOptions& options) {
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
  rec.weighted = s.weighted;
  rec.covariance_method = s.covariance_method;
  rec.chi2 = Finite(s.chi2);
  rec.s2 = Finite(s.s2);
  for (const auto& [k, v] : s.fixed) rec.fixed.emplace_back(k, v);
  for (const auto& e : s.parameters) rec.parameter_names.push_back(e.name + f.param_suffix);
  rec.covariance = s.covariance;
  rec.correlation = s.correlation;
  if (s.n > 0 && s.chi2 > 0 && std::isfinite(s.chi2)) {
    // lmfit: aic = n ln(chi2/n) + 2 p, bic = n ln(chi2/n) + ln(n) p.
    const double base = s.n * std::log(s.chi2 / s.n);
    rec.aic = base + 2.0 * s.p;
    rec.bic = base + std::log(double(s.n)) * s.p;
  }
  if (s.weighted && s.n > s.p && std::isfinite(s.chi2)) {
    rec.chi2_p = ChiSquareSurvival(s.chi2, s.n - s.p);
    rec.misfit = *rec.chi2_p < options.misfit_p;
    if (rec.misfit) {
      char b[160];
      std::snprintf(b, sizeof b, "misfit: chi2 = %.4g on %d dof (p = %.2g < %g); the law does not "
                    "describe these points within their SEs", s.chi2, s.n - s.p, *rec.chi2_p, options.misfit_p);
      rec.warnings.push_back(b);
    }
  }
  const LawData& d = f.data;
  const double scale = std::isfinite(s.s2) && s.s2 > 0 ? std::sqrt(s.s2) : NAN;
  for (std::size_t i = 0; i < s.residuals.size() && i < d.y.size(); ++i) {
    ResidualRow r;
    r.source = i < d.source.size() ? d.source[i] : "point " + std::to_string(i);
    auto at = [&](const std::vector<double>& v) { return i < v.size() ? v[i] : 0.0; };
    r.I = at(d.I);
    r.C = at(d.C);
    r.K = at(d.K);
    r.aux = at(d.aux);
    r.y = d.y[i];
    if (i < d.sigma.size()) r.sigma = d.sigma[i];
    r.residual = s.residuals[i];
    r.model = r.y - r.residual * r.sigma.value_or(1.0);
    r.standardized = r.residual / scale;
    // In units of each point's own SE when weighted, of the fit's s otherwise.
    const double in_sigma = s.weighted ? r.residual : r.standardized;
    if (std::fabs(in_sigma) > options.outlier_sigma) {
      char b[64];
      std::snprintf(b, sizeof b, ": residual %+.3g sigma", in_sigma);
      rec.outliers.push_back(r.source + b);
    }
    rec.residuals.push_back(r);
  }
  return rec;
}

// z from the printed interval (see ComparisonOptions); q_agree its quantile.
double IntervalZ(const ParameterEstimate& e, double diff, double pse, double q_agree) {
  const bool paper_above = diff < 0;
  const double w = paper_above ? e.ci_high - e.value : e.value - e.ci_low;
  if (std::isinf(w)) return 0.0;
  const double side_se = w / q_agree;
  return diff / std::sqrt(side_se * side_se + pse * pse);
}

}  // namespace

ComparisonTable Compare(const std::vector<LawFit>& fits, const PaperConstants& paper,
                        const ComparisonOptions& options, const std::string& provenance) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("ComparisonOptions: " + why);
  ComparisonTable t;
  t.provenance = provenance;
  t.paper_path = paper.path;
  for (const auto& f : fits) {
    const FitSummary& s = f.summary;
    const FitRecord rec = RecordOf(f, options);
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
      r.misfit = rec.misfit;
      r.start = Finite(e.start);
      r.lower = Finite(e.lower);
      r.upper = Finite(e.upper);
      r.dof = Finite(e.dof);
      const bool se_ok = std::isfinite(e.se) && e.se > 0;
      if (se_ok) r.se = e.se;
      const bool lo_ok = std::isfinite(e.ci_low) || e.ci_low_open;
      const bool hi_ok = std::isfinite(e.ci_high) || e.ci_high_open;
      if (lo_ok && hi_ok && se_ok) {
        r.ci_low_open = e.ci_low_open;
        r.ci_high_open = e.ci_high_open;
        if (std::isfinite(e.ci_low)) r.ci_low = e.ci_low;
        if (std::isfinite(e.ci_high)) r.ci_high = e.ci_high;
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
      } else if (!s.identifiable || !se_ok || !r.value || !(lo_ok && hi_ok)) {
        r.verdict = "not identifiable";
      } else if (e.at_bound) {
        r.verdict = "at bound";
      } else {
        // A misfit law's parameters say so whether or not the paper has a number.
        const bool has_z = r.paper && (r.paper_se || options.missing_paper_se == MissingPaperSe::kTreatAsZero);
        // z on the interval's t scale, reported as the normal deviate of the
        // same tail probability (on 1 dof, t = 10.6 is only z = 1.9).
        const double q = StudentTTwoSided(s.confidence, e.dof);
        if (has_z) r.z = StudentTToNormal(IntervalZ(e, *r.diff, r.paper_se.value_or(0.0), q), e.dof);
        if (rec.misfit) r.verdict = "misfit";
        else if (!r.paper) r.verdict = "no paper value";
        else if (!has_z) r.verdict = "no paper SE";
        else r.verdict = VerdictForZ(*r.z, NormalQuantile(0.5 * (1 + s.confidence)),
                                     NormalQuantile(0.5 * (1 + options.tension_confidence)));
      }
      // An estimate from a fit that did not converge or cannot identify it is
      // no number to stand behind: the table shows n/a (FullReport has the rest).
      if (r.verdict == "not converged" || r.verdict == "not identifiable") {
        r.value.reset();
        r.se.reset();
        r.ci_low.reset();
        r.ci_high.reset();
        r.ci_low_open = r.ci_high_open = false;
        r.diff.reset();
      }
      t.parameters.push_back(r);
    }
  }
  return t;
}

namespace {

// "[a, b]" with enough digits that the ends differ (never "[0.812, 0.812]"),
// and -inf/inf for open ends.
std::string IntervalText(const ParameterComparison& r, bool unicode) {
  if (!((r.ci_low || r.ci_low_open) && (r.ci_high || r.ci_high_open))) return unicode ? "n/a" : "";
  const char* inf = unicode ? "∞" : "inf";
  for (int prec = 4; prec <= 17; ++prec) {
    char fmt[8];
    std::snprintf(fmt, sizeof fmt, "%%.%dg", prec);
    const std::string lo = r.ci_low ? Num(r.ci_low, fmt) : std::string("-") + inf;
    const std::string hi = r.ci_high ? Num(r.ci_high, fmt) : std::string(inf);
    if (lo != hi || prec == 17) return "[" + lo + ", " + hi + "]";
  }
  return "";
}

std::string Flags(const ParameterComparison& r) {
  std::string f;
  if (r.ci_low_open) f += " open below";
  if (r.ci_high_open) f += " open above";
  return f;
}

std::string Join(const std::vector<std::string>& v) {
  std::string w;
  for (std::size_t k = 0; k < v.size(); ++k) w += (k ? "; " : "") + v[k];
  return w.empty() ? std::string("-") : w;
}

std::string JsonStrList(const std::vector<std::string>& v) {
  std::string o = "[";
  for (std::size_t k = 0; k < v.size(); ++k) o += (k ? ", " : "") + JsonStr(v[k]);
  return o + "]";
}

std::string JsonMatrix(const Eigen::MatrixXd& m) {
  std::string o = "[";
  for (Eigen::Index a = 0; a < m.rows(); ++a) {
    o += a ? ", [" : "[";
    for (Eigen::Index b = 0; b < m.cols(); ++b) o += (b ? ", " : "") + JsonNum(m(a, b));
    o += "]";
  }
  return o + "]";
}

}  // namespace

std::string ComparisonTable::Markdown() const {
  std::ostringstream o;
  o << "## Fitted constants vs Macaulay & Rognon\n\n";
  o << "| law | parameter | fitted ± SE | 95% CI | paper ± SE | difference | z | verdict |\n";
  o << "|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : parameters) {
    std::string ci = IntervalText(r, true);
    if (ci != "n/a") ci += " " + r.ci_method + Flags(r);
    std::string pap = "n/a";
    if (r.paper) pap = Num(r.paper) + " ± " + (r.paper_se ? Num(r.paper_se) : std::string("?"));
    o << "| " << Cell(r.law) << " | " << Cell(r.name) << " | " << Num(r.value) << " ± "
      << Num(r.se) << " | " << ci << " | " << pap << " | " << Num(r.diff, "%+.3g") << " | "
      << Num(r.z, "%+.2f") << " | " << r.verdict << " |\n";
  }
  o << "\n| fit | n | p | chi2/dof | chi2 p-value | converged | identifiable | data | warnings | notes |\n";
  o << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& f : fits) {
    o << "| " << Cell(f.law) << " | " << f.n << " | " << f.p << " | " << Num(f.chi2_dof) << " | "
      << (f.chi2_p ? Num(f.chi2_p, "%.2g") + (f.misfit ? " MISFIT" : "") : std::string("n/a"))
      << " | " << (f.converged ? "yes" : "no") << " | " << (f.identifiable ? "yes" : "no") << " | "
      << Cell(f.provenance.empty() ? "-" : f.provenance) << " | " << Cell(Join(f.warnings))
      << " | " << Cell(Join(f.notes)) << " |\n";
  }
  bool any_outlier = false;
  for (const auto& f : fits) any_outlier = any_outlier || !f.outliers.empty();
  if (any_outlier) {
    o << "\nResiduals beyond the outlier limit:\n";
    for (const auto& f : fits) {
      constexpr std::size_t kShown = 8;  // all of them are in comparison.json and residuals.csv
      for (std::size_t k = 0; k < f.outliers.size() && k < kShown; ++k)
        o << "- " << f.law << ": " << f.outliers[k] << "\n";
      if (f.outliers.size() > kShown)
        o << "- " << f.law << ": " << f.outliers.size() - kShown << " more (residuals.csv)\n";
    }
  }
  if (!notes.empty()) {
    o << "\nNotes:\n";
    for (const auto& n : notes) o << "- " << n << "\n";
  }
  o << "\nVerdict from the printed interval: t = (fitted - paper)/sqrt((w/q)^2 + paper SE^2), w the "
       "CI half-width facing the paper value, q its t quantile on the interval's dof; z is the normal "
       "deviate with t's tail probability; agrees |z| <= 1.96 (the paper value in the CI when it has "
       "no SE), tension |z| <= 2.97 (99.7%), disagrees beyond; misfit: the law's chi2 has p < 0.001 "
       "for its dof. ∞: a profile end that did not close.\n";
  if (!settings.empty()) {
    o << "Settings:";
    for (const auto& [k, v] : settings) o << " " << k << "=" << v << ";";
    o << "\n";
  }
  o << "Data: " << (provenance.empty() ? "(not recorded)" : provenance) << "\n";
  o << "Paper constants: " << paper_path << "\n";
  return o.str();
}

std::string ComparisonTable::Csv() const {
  std::ostringstream o;
  o << "name,law,value,se,ci_low,ci_high,ci_method,paper,paper_se,diff,z,verdict,n,chi2_dof,"
       "paper_source,ci_low_open,ci_high_open,dof,misfit,start,lower,upper\n";
  for (const auto& r : parameters) {
    o << CsvStr(r.name) << "," << CsvStr(r.law) << "," << CsvNum(r.value) << "," << CsvNum(r.se)
      << "," << (r.ci_low_open && !r.ci_low ? "-inf" : CsvNum(r.ci_low)) << ","
      << (r.ci_high_open && !r.ci_high ? "inf" : CsvNum(r.ci_high)) << "," << r.ci_method << ","
      << CsvNum(r.paper) << "," << CsvNum(r.paper_se) << "," << CsvNum(r.diff) << ","
      << CsvNum(r.z) << "," << CsvStr(r.verdict) << "," << r.n << "," << CsvNum(r.chi2_dof)
      << "," << CsvStr(r.paper_source) << "," << r.ci_low_open << "," << r.ci_high_open << ","
      << CsvNum(r.dof) << "," << r.misfit << "," << CsvNum(r.start) << "," << CsvNum(r.lower)
      << "," << CsvNum(r.upper) << "\n";
  }
  return o.str();
}

std::string ComparisonTable::CovarianceCsv() const {
  std::ostringstream o;
  o << "law,row,column,covariance,correlation\n";
  for (const auto& f : fits)
    for (std::size_t a = 0; a < f.parameter_names.size(); ++a)
      for (std::size_t b = 0; b < f.parameter_names.size(); ++b) {
        const bool in = Eigen::Index(a) < f.covariance.rows() && Eigen::Index(b) < f.covariance.cols();
        o << CsvStr(f.law) << "," << CsvStr(f.parameter_names[a]) << "," << CsvStr(f.parameter_names[b])
          << "," << (in ? CsvNum(Finite(f.covariance(a, b))) : "") << ","
          << (in && f.correlation.rows() == f.covariance.rows() ? CsvNum(Finite(f.correlation(a, b))) : "")
          << "\n";
      }
  return o.str();
}

std::string ComparisonTable::ResidualsCsv() const {
  std::ostringstream o;
  o << "law,source,I,C,K,aux,y,model,sigma,residual,standardized\n";
  for (const auto& f : fits)
    for (const auto& r : f.residuals)
      o << CsvStr(f.law) << "," << CsvStr(r.source) << "," << CsvNum(r.I) << "," << CsvNum(r.C) << ","
        << CsvNum(r.K) << "," << CsvNum(r.aux) << "," << CsvNum(r.y) << "," << CsvNum(r.model) << ","
        << CsvNum(r.sigma) << "," << CsvNum(r.residual) << "," << CsvNum(Finite(r.standardized)) << "\n";
  return o.str();
}

std::string ComparisonTable::Json() const {
  std::ostringstream o;
  o << "{\n  \"settings\": {";
  for (std::size_t k = 0; k < settings.size(); ++k)
    o << (k ? ", " : "") << JsonStr(settings[k].first) << ": " << JsonStr(settings[k].second);
  o << "},\n  \"parameters\": [";
  for (std::size_t k = 0; k < parameters.size(); ++k) {
    const auto& r = parameters[k];
    o << (k ? "," : "") << "\n    {\"name\": " << JsonStr(r.name) << ", \"law\": " << JsonStr(r.law)
      << ", \"value\": " << JsonNum(r.value) << ", \"se\": " << JsonNum(r.se) << ", \"ci95\": ";
    if ((r.ci_low || r.ci_low_open) && (r.ci_high || r.ci_high_open))
      o << "[" << JsonNum(r.ci_low) << ", " << JsonNum(r.ci_high) << "]";
    else
      o << "null";
    o << ", \"ci_low_open\": " << (r.ci_low_open ? "true" : "false")
      << ", \"ci_high_open\": " << (r.ci_high_open ? "true" : "false")
      << ", \"ci_method\": " << JsonStr(r.ci_method) << ", \"dof\": " << JsonNum(r.dof)
      << ", \"paper\": " << JsonNum(r.paper) << ", \"paper_se\": " << JsonNum(r.paper_se)
      << ", \"diff\": " << JsonNum(r.diff) << ", \"z\": " << JsonNum(r.z)
      << ", \"verdict\": " << JsonStr(r.verdict) << ", \"misfit\": " << (r.misfit ? "true" : "false")
      << ", \"start\": " << JsonNum(r.start) << ", \"bounds\": [" << JsonNum(r.lower) << ", "
      << JsonNum(r.upper) << "]}";
  }
  o << "\n  ],\n  \"fits\": [";
  for (std::size_t k = 0; k < fits.size(); ++k) {
    const auto& f = fits[k];
    o << (k ? "," : "") << "\n    {\"law\": " << JsonStr(f.law) << ", \"n\": " << f.n
      << ", \"p\": " << f.p << ", \"dof\": " << (f.n - f.p) << ", \"chi2\": " << JsonNum(f.chi2)
      << ", \"chi2_dof\": " << JsonNum(f.chi2_dof) << ", \"chi2_p\": " << JsonNum(f.chi2_p)
      << ", \"misfit\": " << (f.misfit ? "true" : "false") << ", \"s2\": " << JsonNum(f.s2)
      << ", \"aic\": " << JsonNum(f.aic) << ", \"bic\": " << JsonNum(f.bic)
      << ", \"weighted\": " << (f.weighted ? "true" : "false")
      << ", \"covariance_method\": " << JsonStr(f.covariance_method)
      << ", \"converged\": " << (f.converged ? "true" : "false")
      << ", \"identifiable\": " << (f.identifiable ? "true" : "false")
      << ", \"parameters\": " << JsonStrList(f.parameter_names)
      << ", \"covariance\": " << JsonMatrix(f.covariance)
      << ", \"correlation\": " << JsonMatrix(f.correlation) << ", \"fixed\": {";
    for (std::size_t w = 0; w < f.fixed.size(); ++w)
      o << (w ? ", " : "") << JsonStr(f.fixed[w].first) << ": " << JsonNum(f.fixed[w].second);
    o << "}, \"outliers\": " << JsonStrList(f.outliers) << ", \"warnings\": " << JsonStrList(f.warnings)
      << ", \"notes\": " << JsonStrList(f.notes) << ", \"provenance\": " << JsonStr(f.provenance) << "}";
  }
  o << "\n  ],\n  \"notes\": " << JsonStrList(notes) << ",\n  \"provenance\": " << JsonStr(provenance)
    << ",\n  \"paper_file\": " << JsonStr(paper_path) << "\n}\n";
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
  const std::pair<const char*, std::string> files[] = {
      {"comparison.md", table.Markdown()},       {"comparison.csv", table.Csv()},
      {"comparison.json", table.Json()},         {"covariance.csv", table.CovarianceCsv()},
      {"residuals.csv", table.ResidualsCsv()}};
  for (const auto& [name, text] : files) WriteFileAtomically((d / name).string(), text);
}

}  // namespace granrheo::fitting
