// Pipeline end to end on synthetic datasets with known constants (the truth
// is the generator's input; derived truths are computed here from the laws),
// plus the law-selection rules.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "fitting/dataset.hpp"
#include "fitting/paper.hpp"
#include "fitting/pipeline.hpp"
#include "fitting/synthetic.hpp"

using namespace granrheo::fitting;

namespace {

SyntheticOptions PaperSynthetic(std::uint64_t seed) {
  const auto paper = ReadPaperConstants(DefaultPaperConstantsPath());
  const auto sampling = ReadPaperSampling(SamplingPathFor(DefaultPaperConstantsPath()));
  auto o = SyntheticOptions::FromPaper(paper, sampling);
  o.seed = seed;
  return o;
}

const LawFit& FitNamed(const PipelineResult& r, const std::string& law) {
  for (const auto& f : r.fits)
    if (f.law == law) return f;
  throw std::runtime_error("no fit " + law);
}

void ExpectRecovered(const LawFit& f, const std::string& name, double truth) {
  const auto* e = f.summary.Find(name);
  ASSERT_NE(e, nullptr) << f.law << " has no " << name;
  ASSERT_TRUE(std::isfinite(e->se) && e->se > 0) << name;
  EXPECT_LE(std::fabs(e->value - truth), 3 * e->se)
      << f.law << "." << name << " = " << e->value << " +- " << e->se << ", truth " << truth;
  // The interval the table reports must be a real interval around the value.
  EXPECT_LT(e->ci_low, e->value) << name;
  EXPECT_GT(e->ci_high, e->value) << name;
}

double MuD(const SyntheticOptions& o, double I) {
  return o.truth.at("mu0") + (o.truth.at("mu2") - o.truth.at("mu0")) / (1 + o.truth.at("I0") / I);
}

}  // namespace

TEST(Pipeline, StagedRecoversEveryConstantWithin3SE) {
  // Fixed seeds: a 3-SE check fails by chance ~0.3% of the time per
  // parameter; calibration over many seeds is the coverage test's job.
  for (std::uint64_t seed : {1u, 2u, 4u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const auto so = PaperSynthetic(seed);
    const Dataset ds = MakeSyntheticDataset(so);
    // The generator's sigma is exact, so the SEs are taken as absolute here:
    // then "within 3 SE" is a 99.7% statement for every fit, however small
    // (a scaled s^2 on 5 dof would make it a Student-t one).
    PipelineOptions po;
    po.fit.absolute_sigma = true;
    const PipelineResult r = RunPipeline(ds, po);
    const std::vector<std::string> expect_laws = {"mu_d", "mu", "phi", "F0", "quasi_static",
                                                  "acceleration", "kappa"};
    EXPECT_EQ(r.laws, expect_laws);
    for (const char* n : {"mu0", "mu2", "I0"}) ExpectRecovered(FitNamed(r, "mu_d"), n, so.truth.at(n));
    for (const char* n : {"b", "I1"}) ExpectRecovered(FitNamed(r, "mu"), n, so.truth.at(n));
    for (const char* n : {"phi0", "bphi", "cphi"}) ExpectRecovered(FitNamed(r, "phi"), n, so.truth.at(n));
    ExpectRecovered(FitNamed(r, "acceleration"), "aA", so.truth.at("aA"));
    // F0 is read at the lowest I, where the generator's F = F0(C) + kappa A
    // exceeds F0 by kappa aA I_min: the paper's approximation. The estimator's
    // target is the weighted least-squares slope of the noise-free
    // F(I_min, C) - 1 on C, computed here; it differs from alphac by that bias.
    const double Imin = so.I.front(), K = so.K;
    const double kap = so.truth.at("kappa"), aA = so.truth.at("aA"), ac = so.truth.at("alphac");
    auto F_true = [&](double C, double I) { return 1 + ac * C + kap * aA * I; };
    double swc = 0, swcc = 0;
    for (double c : so.C) {
      const double w = 1 / std::pow(so.rel_noise_F * F_true(c, Imin), 2);
      swc += w * c * (F_true(c, Imin) - 1);
      swcc += w * c * c;
    }
    const double alphac_target = swc / swcc;
    EXPECT_GT(alphac_target, ac);  // the bias is real and positive when kappa > 0
    ExpectRecovered(FitNamed(r, "F0"), "alphac", alphac_target);
    // Fig. 2b's line is exact for the law at fixed I and K.
    const double a = MuD(so, Imin);
    const double s = a * so.truth.at("b") * std::sqrt(K) / (Imin + so.truth.at("I1"));
    ExpectRecovered(FitNamed(r, "quasi_static"), "qs_a", a);
    ExpectRecovered(FitNamed(r, "quasi_static"), "qs_s", s);
    // kappa at C with F0 = 1 + alphac_target C fixed: its target is the
    // weighted slope of F_true - F0 on A through the origin.
    int kappas = 0;
    for (double c : so.C) {
      double swa = 0, swaa = 0;
      for (double I : so.I) {
        const double A = aA * I, w = 1 / std::pow(so.rel_noise_F * F_true(c, I), 2);
        swa += w * A * (F_true(c, I) - (1 + alphac_target * c));
        swaa += w * A * A;
      }
      char name[32];
      std::snprintf(name, sizeof name, "kappa_C%g", c);
      ExpectRecovered(FitNamed(r, name), "kappa", swa / swaa);
      ++kappas;
    }
    EXPECT_EQ(kappas, static_cast<int>(so.C.size()));
    // Point counts follow the selection rules.
    const std::size_t nI = so.I.size(), nC = so.C.size();
    EXPECT_EQ(FitNamed(r, "mu_d").summary.n, static_cast<int>(nI));
    EXPECT_EQ(FitNamed(r, "mu").summary.n, static_cast<int>(ds.rows() - nI));
    EXPECT_EQ(FitNamed(r, "phi").summary.n, static_cast<int>(ds.rows()));
    EXPECT_EQ(FitNamed(r, "F0").summary.n, static_cast<int>(nC));
    EXPECT_EQ(FitNamed(r, "acceleration").summary.n, static_cast<int>(nI * nC));
  }
}

TEST(Pipeline, JointRecoversAllFiveWithin3SE) {
  for (std::uint64_t seed : {4u, 5u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const auto so = PaperSynthetic(seed);
    PipelineOptions po;
    po.mode = MuMode::kJoint;
    po.laws = {"mu_d", "mu"};
    po.fit.absolute_sigma = true;
    const PipelineResult r = RunPipeline(MakeSyntheticDataset(so), po);
    ASSERT_EQ(r.laws, std::vector<std::string>{"mu_joint"});
    ASSERT_EQ(r.fits.size(), 1u);
    for (const char* n : {"mu0", "mu2", "I0", "b", "I1"})
      ExpectRecovered(r.fits[0], n, so.truth.at(n));
  }
}

TEST(Pipeline, StagedPropagationWidensOnlyTheErrors) {
  const Dataset ds = MakeSyntheticDataset(PaperSynthetic(1));
  PipelineOptions on, off;
  on.laws = off.laws = {"mu", "F0", "kappa"};
  off.propagate_upstream = false;
  const auto ron = RunPipeline(ds, on), roff = RunPipeline(ds, off);
  for (const char* law : {"mu", "kappa_C4", "kappa_C10"}) {
    const auto& a = FitNamed(ron, law).summary;
    const auto& b = FitNamed(roff, law).summary;
    ASSERT_EQ(a.parameters.size(), b.parameters.size());
    for (std::size_t i = 0; i < a.parameters.size(); ++i) {
      EXPECT_EQ(a.parameters[i].value, b.parameters[i].value) << law;
      EXPECT_GT(a.parameters[i].se, b.parameters[i].se) << law;
      EXPECT_LT(a.parameters[i].ci_low, b.parameters[i].ci_low) << law;
      EXPECT_GT(a.parameters[i].ci_high, b.parameters[i].ci_high) << law;
    }
  }
  // kappa at C: F = F0 + kappa A with F0 = 1 + alphac C fixed, so by hand
  // d kappa/d alphac = -C sum(w A)/sum(w A^2) (weighted least squares through
  // a fixed intercept); the added variance is that squared times SE(alphac)^2.
  const auto& f0 = FitNamed(ron, "F0").summary;
  const double se_a = f0.Find("alphac")->se;
  const double c = 4;
  double swA = 0, swAA = 0;
  for (std::size_t r = 0; r < ds.rows(); ++r) {
    if (ds.Column("C")[r] != c || ds.Column("K")[r] != 1e-3) continue;
    const double A = ds.Column("A")[r], w = 1 / std::pow(ds.Column("F_se")[r], 2);
    swA += w * A;
    swAA += w * A * A;
  }
  const double dk = -c * swA / swAA;
  // The conditional part is scaled by the chi^2 that counts alphac's
  // uncertainty, not by the conditional one (rho = chi2 / chi2_conditional).
  const LawFit& k4 = FitNamed(ron, "kappa_C4");
  ASSERT_TRUE(std::isfinite(k4.chi2_conditional));
  const double rho = k4.summary.chi2 / k4.chi2_conditional;
  EXPECT_LT(rho, 1.0);
  const double se_on = k4.summary.parameters[0].se;
  const double se_off = FitNamed(roff, "kappa_C4").summary.parameters[0].se;
  EXPECT_NEAR(se_on * se_on - rho * se_off * se_off, dk * dk * se_a * se_a, 1e-3 * dk * dk * se_a * se_a);
}

TEST(Pipeline, UnweightedWithoutSeColumns) {
  auto so = PaperSynthetic(7);
  so.write_se = false;
  PipelineOptions po;
  po.laws = {"mu_d", "phi"};
  const PipelineResult r = RunPipeline(MakeSyntheticDataset(so), po);
  for (const auto& f : r.fits) EXPECT_FALSE(f.summary.weighted) << f.law;
  for (const char* n : {"mu0", "mu2", "I0"}) ExpectRecovered(FitNamed(r, "mu_d"), n, so.truth.at(n));
}

TEST(Pipeline, LawResolution) {
  const Dataset ds = MakeSyntheticDataset(PaperSynthetic(1));
  PipelineOptions po;
  po.laws = {"g"};
  EXPECT_EQ(ResolveLaws(ds, po), (std::vector<std::string>{"mu_d", "mu"}));  // staged pulls mu_d
  po.laws = {"phi", "mu_d", "phi"};
  EXPECT_EQ(ResolveLaws(ds, po), (std::vector<std::string>{"mu_d", "phi"}));
  po.laws = {"mu_joint", "phi"};
  EXPECT_EQ(ResolveLaws(ds, po), (std::vector<std::string>{"mu_joint", "phi"}));
  po.laws = {"mu_d"};
  po.mode = MuMode::kJoint;
  EXPECT_EQ(ResolveLaws(ds, po), (std::vector<std::string>{"mu_d"}));
  po.laws = {"bogus"};
  EXPECT_THROW(ResolveLaws(ds, po), std::invalid_argument);

  // Extras only where their columns exist.
  Dataset no_A = ds;
  no_A.columns.erase("A");
  for (auto& f : no_A.files) f.columns.erase(std::find(f.columns.begin(), f.columns.end(), "A"));
  EXPECT_EQ(ResolveLaws(no_A, {}),
            (std::vector<std::string>{"mu_d", "mu", "phi", "F0", "quasi_static"}));
}

// A merge of files written before a column existed: the default extra that
// needs it is left out and the result says why; asked for, it is refused.
TEST(Pipeline, DefaultExtraWithEmptyCellsIsLeftOutAndSaid) {
  Dataset ds = MakeSyntheticDataset(PaperSynthetic(1));
  ASSERT_TRUE(ds.HasColumn("A"));
  ds.columns["A"][3] = NAN;
  ds.columns["A"][7] = NAN;
  const PipelineResult r = RunPipeline(ds, {});
  auto has = [&](const char* law) { return std::find(r.laws.begin(), r.laws.end(), law) != r.laws.end(); };
  EXPECT_FALSE(has("acceleration"));
  EXPECT_TRUE(has("phi"));
  bool said = false;
  for (const auto& n : r.notes)
    said = said || (n.find("'acceleration' not fitted") != std::string::npos &&
                    n.find("'A' is empty in 2 of") != std::string::npos && n.find(ds.Where(3)) != std::string::npos);
  EXPECT_TRUE(said);
  PipelineOptions po;
  po.laws = {"acceleration"};
  EXPECT_THROW(RunPipeline(ds, po), DatasetError);
}

TEST(Pipeline, BadDatasetStopsBeforeAnyFit) {
  Dataset ds = MakeSyntheticDataset(PaperSynthetic(1));
  ds.columns["phi"][5] = 1.5;
  PipelineOptions po;
  po.laws = {"mu_d", "phi"};
  try {
    RunPipeline(ds, po);
    FAIL() << "expected DatasetError";
  } catch (const DatasetError& e) {
    EXPECT_EQ(e.column(), "phi");
    EXPECT_EQ(e.line(), ds.row_line[5]);
  }
  po.laws = {"mu_d"};  // phi unused: fine
  EXPECT_NO_THROW(RunPipeline(ds, po));
  // Default laws need phi: a dataset without it is rejected naming the column.
  Dataset no_phi = MakeSyntheticDataset(PaperSynthetic(1));
  no_phi.columns.erase("phi");
  for (auto& f : no_phi.files) f.columns.erase(std::find(f.columns.begin(), f.columns.end(), "phi"));
  try {
    RunPipeline(no_phi, {});
    FAIL() << "expected DatasetError";
  } catch (const DatasetError& e) {
    EXPECT_EQ(e.column(), "phi");
  }
}

TEST(Pipeline, SelectionOptions) {
  const auto so = PaperSynthetic(2);
  Dataset ds = MakeSyntheticDataset(so);
  const std::size_t nI = so.I.size();
  PipelineOptions po;
  po.laws = {"mu_d", "mu"};
  po.mu_d_cmax = 1.0;  // C in {0, 1}
  po.cohesive_cmin = 1.0;
  auto r = RunPipeline(ds, po);
  std::size_t n_le1 = 0, n_gt1 = 0;
  for (double c : ds.Column("C")) (c <= 1.0 ? n_le1 : n_gt1)++;
  EXPECT_EQ(FitNamed(r, "mu_d").summary.n, static_cast<int>(n_le1));
  EXPECT_EQ(FitNamed(r, "mu").summary.n, static_cast<int>(n_gt1));
  // Staged mu holds mu_d's values fixed.
  const auto& mu = FitNamed(r, "mu");
  EXPECT_EQ(mu.summary.fixed.at("I0"), FitNamed(r, "mu_d").summary.Find("I0")->value);

  // drop_banded removes flagged rows before every fit.
  ds.columns["banded"][0] = 1;  // a C = 0 row
  ds.columns["banded"][1] = 1;
  PipelineOptions pb;
  pb.laws = {"mu_d"};
  pb.drop_banded = true;
  EXPECT_EQ(RunPipeline(ds, pb).fits[0].summary.n, static_cast<int>(nI - 2));
  pb.drop_banded = false;
  EXPECT_EQ(RunPipeline(ds, pb).fits[0].summary.n, static_cast<int>(nI));

  // F0 / quasi_static: one point per C at the figure K; a C whose lowest I is
  // not the dataset's lowest is skipped.
  Dataset sparse = MakeSyntheticDataset(so);
  for (std::size_t r0 = 0; r0 < sparse.rows(); ++r0)
    if (sparse.Column("C")[r0] == 10 && sparse.Column("I")[r0] == so.I.front())
      sparse.columns["I"][r0] = so.I.front() * 1.5;  // C = 10 now starts higher
  PipelineOptions pf;
  pf.laws = {"F0", "quasi_static"};
  const auto rf = RunPipeline(sparse, pf);
  EXPECT_EQ(FitNamed(rf, "F0").summary.n, static_cast<int>(so.C.size() - 1));
  pf.quasi_static_imax = so.I.front() * 2;
  EXPECT_EQ(FitNamed(RunPipeline(sparse, pf), "F0").summary.n, static_cast<int>(so.C.size()));
  pf.figure_K = 1e-4;  // only cohesive C were run there
  EXPECT_EQ(FitNamed(RunPipeline(sparse, pf), "F0").summary.n, static_cast<int>(so.C.size() - 1));
}

TEST(Pipeline, KappaF0Choices) {
  const auto so = PaperSynthetic(3);
  const Dataset ds = MakeSyntheticDataset(so);
  PipelineOptions po;
  po.laws = {"F0", "kappa"};
  const auto rl = RunPipeline(ds, po);
  const double alphac = FitNamed(rl, "F0").summary.Find("alphac")->value;
  EXPECT_NEAR(FitNamed(rl, "kappa_C4").summary.fixed.at("F0"), 1 + alphac * 4, 1e-12);
  po.kappa_f0 = KappaF0::kMeasured;
  const auto rm = RunPipeline(ds, po);
  double f_low = NAN;
  for (std::size_t r = 0; r < ds.rows(); ++r)
    if (ds.Column("C")[r] == 4 && ds.Column("K")[r] == so.K && ds.Column("I")[r] == so.I.front())
      f_low = ds.Column("F")[r];
  EXPECT_EQ(FitNamed(rm, "kappa_C4").summary.fixed.at("F0"), f_low);
}

// The per-C fits come in increasing C whatever the rows' order (the report's
// kappa rows read kappa_C0, kappa_C0.5, kappa_C1, ...).
TEST(Pipeline, PerCFitsComeInIncreasingC) {
  auto so = PaperSynthetic(4);
  std::reverse(so.C.begin(), so.C.end());  // rows now start at the largest C
  ASSERT_GT(so.C.front(), so.C.back());
  PipelineOptions po;
  po.laws = {"F0", "kappa"};
  const auto r = RunPipeline(MakeSyntheticDataset(so), po);
  std::vector<double> cs;
  for (const auto& f : r.fits)
    if (f.law.rfind("kappa_C", 0) == 0) cs.push_back(std::stod(f.law.substr(7)));
  EXPECT_EQ(cs.size(), so.C.size());
  EXPECT_TRUE(std::is_sorted(cs.begin(), cs.end()));
}

TEST(Pipeline, TooFewPointsIsReportedNotHidden) {
  auto so = PaperSynthetic(1);
  so.I = {so.I.front(), so.I.back()};  // 2 points at C = 0 for a 3-parameter law
  PipelineOptions po;
  po.laws = {"mu_d"};
  const auto r = RunPipeline(MakeSyntheticDataset(so), po);
  ASSERT_EQ(r.fits.size(), 1u);
  EXPECT_FALSE(r.fits[0].summary.identifiable);
  EXPECT_FALSE(r.fits[0].summary.warnings.empty());
}

TEST(Pipeline, AccelerationNeedsNoCohesionColumn) {
  // The acceleration law reads I, K and A only. A file without C is a valid
  // input for it (found by the CSV fuzzer: the figure-level selection asked
  // every row for its C and threw std::out_of_range).
  std::istringstream in("I,K,A\n0.01,0.001,0.105\n0.03,0.001,0.31\n0.1,0.001,1.06\n0.3,0.001,3.1\n");
  const Dataset ds = ReadCsvStream(in, "no_c.csv");
  ASSERT_TRUE(DatasetSupportsLaw(ds, "acceleration"));
  PipelineOptions po;
  po.laws = {"acceleration"};
  const auto r = RunPipeline(ds, po);
  const auto* aA = FitNamed(r, "acceleration").summary.Find("aA");
  ASSERT_NE(aA, nullptr);
  EXPECT_EQ(FitNamed(r, "acceleration").summary.n, 4);
  // A = aA I through the origin: weighted least squares by hand.
  const double I[] = {0.01, 0.03, 0.1, 0.3}, A[] = {0.105, 0.31, 1.06, 3.1};
  double sxy = 0, sxx = 0;
  for (int k = 0; k < 4; ++k) sxy += I[k] * A[k], sxx += I[k] * I[k];
  EXPECT_NEAR(aA->value, sxy / sxx, 1e-6 * sxy / sxx);
}

// --mu-d-cmax above --cohesive-cmin puts the same rows in mu_d and in the
// staged mu: said, with the count, since the SEs and chi2 do not model it.
TEST(Pipeline, RowsSharedByMuDAndTheStagedMuAreSaid) {
  const Dataset ds = MakeSyntheticDataset(PaperSynthetic(2));
  PipelineOptions po;
  po.laws = {"mu"};
  po.mu_d_cmax = 1;  // C = 0 and C = 1 rows in mu_d; C = 1 also in mu
  const auto r = RunPipeline(ds, po);
  const auto& mu = FitNamed(r, "mu");
  bool said = false;
  for (const auto& n : mu.notes) said = said || n.find("fitted both in mu_d and here") != std::string::npos;
  EXPECT_TRUE(said);
  // 10 I at K = 1e-3 and 10 at each of the two extra K for C = 1.
  bool counted = false;
  for (const auto& n : mu.notes) counted = counted || n.rfind("30 rows", 0) == 0;
  EXPECT_TRUE(counted);
  po.mu_d_cmax = 0;
  const auto apart = RunPipeline(ds, po);  // kept: FitNamed returns a reference into it
  for (const auto& n : FitNamed(apart, "mu").notes) EXPECT_EQ(n.find("fitted both"), std::string::npos) << n;
}

// A measured F0 (--kappa-f0 measured) brings its SE's dof when the file has
// F_se_dof: the interval's Welch-Satterthwaite dof falls below the one for
// an F0 whose SE is taken as known.
TEST(Pipeline, MeasuredF0CarriesTheDofOfItsSE) {
  Dataset ds = MakeSyntheticDataset(PaperSynthetic(3));
  PipelineOptions po;
  po.laws = {"kappa"};
  po.kappa_f0 = KappaF0::kMeasured;
  const double known = FitNamed(RunPipeline(ds, po), "kappa_C4").summary.parameters[0].dof;
  ds.columns["F_se_dof"] = std::vector<double>(ds.rows(), 3.0);
  ds.files[0].columns.push_back("F_se_dof");
  const double estimated = FitNamed(RunPipeline(ds, po), "kappa_C4").summary.parameters[0].dof;
  EXPECT_TRUE(std::isfinite(known) && std::isfinite(estimated)) << known << " " << estimated;
  EXPECT_LT(estimated, known);
}

// Replicas of one case share their pooled SE (dof-weighted), said in the
// provenance; rows without dof, or a case run once, keep their own.
TEST(Pipeline, ReplicaSEsArePooledOnTheirDof) {
  Dataset ds;
  SourceFile src{"pool", "test", {}, 0};
  src.columns = {"I", "C", "K", "mu", "mu_se", "mu_se_dof"};
  for (const auto& c : src.columns) ds.columns[c];
  auto add = [&](double I, double mu, double se, double dof) {
    ds.columns["I"].push_back(I);
    ds.columns["C"].push_back(0);
    ds.columns["K"].push_back(1e-3);
    ds.columns["mu"].push_back(mu);
    ds.columns["mu_se"].push_back(se);
    ds.columns["mu_se_dof"].push_back(dof);
    ds.row_file.push_back(0);
    ds.row_line.push_back(static_cast<int>(ds.row_line.size() + 2));
  };
  const double Is[] = {1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3};
  for (double I : Is) add(I, 0.3 + 0.65 / (1 + 0.05 / I), 0.004, 8);
  add(0.1, 0.3 + 0.65 / 1.5, 0.001, 2);  // a replica of I = 0.1 with a small SE on 2 dof
  src.rows = ds.row_file.size();
  ds.files.push_back(src);
  PipelineOptions po;
  po.laws = {"mu_d"};
  po.intrinsic_scatter = false;
  const auto pooled = RunPipeline(ds, po);
  ASSERT_EQ(pooled.fits.size(), 1u);
  const LawData& d = pooled.fits[0].data;
  const double expect = std::sqrt((8 * 0.004 * 0.004 + 2 * 0.001 * 0.001) / 10);
  EXPECT_NEAR(d.sigma[4], expect, 1e-15);
  EXPECT_NEAR(d.sigma[6], expect, 1e-15);
  EXPECT_EQ(d.sigma_dof[6], 10);
  EXPECT_EQ(d.sigma[0], 0.004);  // run once: its own
  EXPECT_NE(d.provenance.find("pooled over the replicas of 1 cases"), std::string::npos) << d.provenance;
  po.pool_replica_se = false;
  const auto own = RunPipeline(ds, po);
  EXPECT_EQ(own.fits[0].data.sigma[6], 0.001);
  EXPECT_EQ(own.fits[0].data.provenance.find("pooled"), std::string::npos);
}

// A law acting across a gap has its own W, not C sqrt(K)/I: g reads the
// dataset's W column where there is one. Noise-free mu made with W twice
// C sqrt(K)/I: with the column the fit gives the generator's b; without it,
// the same mu reads as twice the b (g depends on b W only).
TEST(Pipeline, GReadsTheDatasetsWColumnWhereThereIsOne) {
  const double mu0 = 0.27, mu2 = 0.9, I0 = 0.3, b = 0.5, I1 = 0.06, K = 1e-3;
  std::ostringstream with_w, without_w;
  with_w << "I,C,K,W,mu,mu_se\n";
  without_w << "I,C,K,mu,mu_se\n";
  for (double I : {0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3})
    for (double C : {0.0, 1.0, 2.0, 5.0, 10.0}) {
      const double W = 2 * C * std::sqrt(K) / I;
      const double mu = (mu0 + (mu2 - mu0) / (1 + I0 / I)) * (1 + b * W / (1 + I1 / I));
      with_w << I << "," << C << "," << K << "," << W << "," << mu << "," << 1e-3 * mu << "\n";
      without_w << I << "," << C << "," << K << "," << mu << "," << 1e-3 * mu << "\n";
    }
  PipelineOptions po;
  po.laws = {"mu_d", "mu"};
  po.fit.absolute_sigma = true;
  std::istringstream a(with_w.str()), c(without_w.str());
  const PipelineResult rw = RunPipeline(ReadCsvStream(a, "with_w.csv"), po);
  const PipelineResult rc = RunPipeline(ReadCsvStream(c, "without_w.csv"), po);
  const auto* bw = FitNamed(rw, "mu").summary.Find("b");
  const auto* bc = FitNamed(rc, "mu").summary.Find("b");
  ASSERT_NE(bw, nullptr);
  ASSERT_NE(bc, nullptr);
  EXPECT_NEAR(bw->value, b, 1e-4);
  EXPECT_NEAR(bc->value, 2 * b, 2e-4);
  EXPECT_NEAR(FitNamed(rw, "mu").summary.Find("I1")->value, I1, 1e-4);
  EXPECT_NE(FitNamed(rw, "mu").data.provenance.find("W from column W"), std::string::npos)
      << FitNamed(rw, "mu").data.provenance;
  EXPECT_NE(FitNamed(rc, "mu").data.provenance.find("W = C sqrt(K)/I"), std::string::npos);
}
