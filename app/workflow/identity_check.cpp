#include "app/workflow/identity_check.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <system_error>

#include "common/format.hpp"
#include "dem/io/run_file.hpp"
#include "fitting/statistics.hpp"

namespace fs = std::filesystem;

namespace granrheo::workflow {

double IdentityRun::z() const { return se > 0 ? mean / se : (mean == 0 ? 0.0 : INFINITY); }

bool IdentityCheck::Holds(const IdentityRun& r) const { return r.error.empty() && std::abs(r.z()) <= z_max; }

int IdentityCheck::Failed() const {
  return static_cast<int>(std::count_if(runs.begin(), runs.end(), [&](const IdentityRun& r) { return !Holds(r); }));
}

double IdentityCheck::WorstZ() const {
  double worst = 0;
  for (const IdentityRun& r : runs)
    if (r.error.empty()) worst = std::max(worst, std::abs(r.z()));
  return worst;
}

namespace {

IdentityRun ReadIdentityRun(const fs::path& f) {
  using dem::io::ReadAttribute;
  IdentityRun r;
  r.name = f.filename().string();
  try {
    const dem::RunParameters p = dem::io::ReadRunParameters(f);
    r.I = p.scene.I;
    r.C = p.scene.C;
    r.K = p.scene.K;
    r.seed = p.scene.seed;
    r.mean = ReadAttribute(f, "/steady/identity_residual", "mean");
    r.se = ReadAttribute(f, "/steady/identity_residual", "se");
    r.relative = ReadAttribute(f, "/steady", "identity_relative");
    r.mu = ReadAttribute(f, "/steady/mu", "mean");
    r.mu_contact = ReadAttribute(f, "/steady/sxy_contact", "mean") / ReadAttribute(f, "/steady/syy", "mean");
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  return r;
}

}  // namespace

IdentityCheck CheckIdentity(const std::vector<fs::path>& files, double family_alpha) {
  IdentityCheck check;
  check.family_alpha = family_alpha;
  for (const auto& f : files) {
    std::error_code ec;
    if (fs::is_regular_file(f, ec)) check.runs.push_back(ReadIdentityRun(f));
  }
  const std::size_t m = check.runs.size();
  check.z_max = m > 0 ? fitting::NormalQuantile(1 - family_alpha / (2.0 * m)) : 0;
  return check;
}

std::string IdentityCheck::Markdown() const {
  const auto n = [](double v) { return format::Sig(v); };
  std::ostringstream md;
  md << "## Check: mu = beta F in every run\n\n"
     << "beta F P (beta = n_c alpha_l corr, our n_c and alpha_l) is the contact stress sigma_yx^c, so the "
        "residual sigma_xy^c - beta F P is the antisymmetric contact stress: zero on average in a steady flow. "
        "Each run's mean residual is tested against its SE, |z| <= "
     << n(z_max) << " (Bonferroni over the " << runs.size() << " runs at a family-wise alpha of " << family_alpha
     << "). mu also carries the kinetic stress: mu_contact / mu is shown beside it.\n\n"
     << "| I | C | K | seed | mean residual / P | SE | z | residual / sigma_xy^c | mu | mu_contact / mu | verdict |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const IdentityRun& r : runs) {
    if (!r.error.empty()) {
      md << "| " << r.name << " | | | | | | | | | | **unreadable**: " << r.error << " |\n";
      continue;
    }
    md << "| " << n(r.I) << " | " << n(r.C) << " | " << n(r.K) << " | " << r.seed << " | " << n(r.mean) << " | "
       << n(r.se) << " | " << n(r.z()) << " | " << n(r.relative) << " | " << n(r.mu) << " | "
       << n(r.mu_contact / r.mu) << " | " << (Holds(r) ? "holds" : "**violated**") << " |\n";
  }
  md << "\n" << runs.size() << " runs checked, largest |z| " << n(WorstZ()) << ": "
     << (Passed() ? "**holds**" : "**failed**") << ".\n";
  return md.str();
}

}  // namespace granrheo::workflow
