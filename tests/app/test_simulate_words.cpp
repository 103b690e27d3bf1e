// A sweep hands each case to a child process as words (app/simulate_request.hpp,
// SimulateWords): ParseSimulate must read them back into the very request,
// every parameter of the table and every output, to the last bit.
// (`sweep --I 0.0123456789` ran and recorded I = 0.0123457.)
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "app/simulate_request.hpp"

namespace ga = granrheo::app;
namespace gd = granrheo::dem;

namespace {

int Parse(std::vector<std::string> words, ga::SimulateRequest& r) {
  words.insert(words.begin(), "simulate");
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  return ga::ParseSimulateOptions(static_cast<int>(argv.size()), argv.data(), r);
}

void ExpectSameParameters(const ga::SimulateRequest& a, const ga::SimulateRequest& b) {
  const auto x = gd::RecordedParametersOf(a.params), y = gd::RecordedParametersOf(b.params);
  ASSERT_EQ(x.size(), y.size());
  for (std::size_t k = 0; k < x.size(); ++k) EXPECT_EQ(x[k].value, y[k].value) << x[k].group << "/" << x[k].name;
}

TEST(SimulateWords, TheDefaultRequestIsNoWords) {
  EXPECT_TRUE(ga::SimulateWords(ga::DefaultSimulateRequest()).empty());
}

// Each settable row in turn at a value of many digits (or another choice).
TEST(SimulateWords, EveryParameterRoundTripsExactly) {
  for (const auto& row : gd::RunParameterTable()) {
    if (!row.flag) continue;
    SCOPED_TRACE(row.flag);
    ga::SimulateRequest r = ga::DefaultSimulateRequest();
    const auto v = row.get(r.params);
    std::string text;
    char digits[40];
    if (const auto* d = std::get_if<double>(&v)) {
      std::snprintf(digits, sizeof digits, "%.17g", *d * 1.37 + 0.0123456789);  // every bit of the double
      text = digits;
    }
    else if (const auto* i = std::get_if<long long>(&v)) text = std::to_string(*i + 7);
    else if (const auto* u = std::get_if<std::uint64_t>(&v)) text = std::to_string(*u + 9007199254740993ULL);
    else
      for (const char* w : {"random", "total", "blocking", "dmt"})
        if (gd::RunParameters p = r.params; row.set(p, w).empty()) text = w;
    ASSERT_EQ(row.set(r.params, text), "");
    const auto words = ga::SimulateWords(r);
    ASSERT_EQ(words.size(), 2u);
    EXPECT_EQ(words[0], std::string("--") + row.flag);
    ga::SimulateRequest back;
    ASSERT_EQ(Parse(words, back), -1);
    ExpectSameParameters(r, back);
  }
}

TEST(SimulateWords, ManyDigitsAndTheOutputsRoundTrip) {
  ga::SimulateRequest r = ga::DefaultSimulateRequest();
  r.params.scene.I = 0.0123456789;
  r.params.scene.C = 1.0 / 3.0;
  r.params.scene.K = 1e-4 * (1 + 1e-15);
  r.params.scene.seed = 18446744073709551615ULL;
  r.out_path = "dir/I0.0123457_C0.333333_K0.0001_s1.h5";
  r.csv_path = "m.csv";
  r.snapshot_prefix = "snap/x";
  r.warm_start_path = "donor.h5";
  r.checkpoint_path = "elsewhere.ckpt.h5";
  r.checkpoint_every_seconds = 12.5;
  r.progress_every_seconds = 0.1 + 0.2;
  r.quiet = r.resume = true;
  ga::SimulateRequest back;
  ASSERT_EQ(Parse(ga::SimulateWords(r), back), -1);
  ExpectSameParameters(r, back);
  EXPECT_EQ(back.params.scene.I, 0.0123456789);
  EXPECT_EQ(back.params.scene.K, r.params.scene.K);
  EXPECT_EQ(back.out_path, r.out_path);
  EXPECT_EQ(back.csv_path, r.csv_path);
  EXPECT_EQ(back.snapshot_prefix, r.snapshot_prefix);
  EXPECT_EQ(back.warm_start_path, r.warm_start_path);
  EXPECT_EQ(back.checkpoint_path, r.checkpoint_path);
  EXPECT_EQ(back.checkpoint_every_seconds, 12.5);
  EXPECT_EQ(back.progress_every_seconds, 0.1 + 0.2);
  EXPECT_TRUE(back.quiet);
  EXPECT_TRUE(back.resume);
  EXPECT_FALSE(back.dry_run);
}

}  // namespace
