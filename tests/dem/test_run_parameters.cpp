// The parameter table (dem/run_parameters.hpp): every settable row reads its
// own text back exactly, changes its own field and no other, and the
// validation messages of the structs lead back to the row that sets them.
#include <cstdio>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "dem/run_parameters.hpp"

namespace gd = granrheo::dem;

namespace {

// 17 significant digits: every double, independently of the code under test.
std::string Digits17(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

// A value of `row` unlike its default, as text the row must take.
std::string OtherText(const gd::ParameterRow& row, const gd::RunParameters& base) {
  const auto v = row.get(base);
  if (const auto* d = std::get_if<double>(&v)) return Digits17(*d * 1.5 + 0.0123456789);
  if (const auto* i = std::get_if<long long>(&v)) return std::to_string(*i + 3);
  if (const auto* u = std::get_if<std::uint64_t>(&v)) return std::to_string(*u + 12345678901234567ULL);
  for (const char* w : {"stratified", "random", "repulsive", "total", "spectral", "blocking", "dmt"}) {
    gd::RunParameters p = base;
    if (row.set(p, w).empty() && row.get(p) != v) return w;
  }
  return "";
}

TEST(RunParameters, NamesAndFlagsAreUnique) {
  std::set<std::string> names, flags;
  for (const auto& row : gd::RunParameterTable()) {
    EXPECT_TRUE(names.insert(std::string(row.group) + "/" + row.name).second) << row.name;
    if (row.flag) {
      EXPECT_TRUE(flags.insert(row.flag).second) << row.flag;
    }
    EXPECT_EQ(row.flag == nullptr, row.set == nullptr) << row.name;
    EXPECT_NE(std::string(row.help), "") << row.name;
  }
  EXPECT_EQ(gd::RecordedParametersOf({}).size(), gd::RunParameterTable().size());
}

TEST(RunParameters, EverySettableRowSetsItsOwnFieldExactly) {
  const gd::RunParameters base;
  const auto before = gd::RecordedParametersOf(base);
  int settable = 0;
  for (const auto& row : gd::RunParameterTable()) {
    if (!row.flag) continue;
    ++settable;
    SCOPED_TRACE(row.flag);
    // The default's own text leaves everything as it was.
    gd::RunParameters same = base;
    ASSERT_EQ(row.set(same, gd::ValueText(row.get(base))), "");
    EXPECT_EQ(gd::RecordedParametersOf(same).size(), before.size());
    for (std::size_t k = 0; k < before.size(); ++k)
      EXPECT_EQ(gd::RecordedParametersOf(same)[k].value, before[k].value) << before[k].name;
    // Another value: read back exactly, and no other settable row moves.
    const std::string text = OtherText(row, base);
    ASSERT_NE(text, "");
    gd::RunParameters p = base;
    ASSERT_EQ(row.set(p, text), "") << text;
    const auto got = row.get(p);
    if (const auto* d = std::get_if<double>(&got)) {
      EXPECT_EQ(*d, std::strtod(text.c_str(), nullptr));
      // ... and its text reads back to the same double.
      EXPECT_EQ(std::strtod(gd::ValueText(row.get(p)).c_str(), nullptr), *d);
    } else {
      EXPECT_EQ(gd::ValueText(row.get(p)), text);
    }
    for (const auto& other : gd::RunParameterTable())
      if (other.flag && &other != &row) {
        EXPECT_EQ(other.get(p), other.get(base)) << other.flag;
      }
  }
  EXPECT_GE(settable, 25);
}

TEST(RunParameters, BadTextIsRefusedWithTheKindOfValueExpected) {
  gd::RunParameters p;
  EXPECT_EQ(gd::ParameterByFlag("grains")->set(p, "1.5"), "an integer is expected");
  EXPECT_EQ(gd::ParameterByFlag("grains")->set(p, "1e9"), "an integer is expected");
  EXPECT_NE(gd::ParameterByFlag("seed")->set(p, "-1"), "");  // would wrap to 2^64 - 1
  EXPECT_EQ(p.scene.seed, gd::Scene{}.seed);
  EXPECT_EQ(gd::ParameterByFlag("I")->set(p, "0.1x"), "a number is expected");
  EXPECT_EQ(gd::ParameterByFlag("coulomb-base")->set(p, "sideways"), "not 'repulsive' or 'total'");
  EXPECT_EQ(gd::ParameterByFlag("I")->set(p, "0.0123456789"), "");
  EXPECT_EQ(p.scene.I, 0.0123456789);
}

// IsValid() names a field; the table turns it into the flag a user typed.
TEST(RunParameters, ValidationMessagesLeadToTheirRow) {
  std::string why;
  gd::RunOptions run;
  run.frame_every_strain = -1;
  ASSERT_FALSE(run.IsValid(&why));
  const auto* r = gd::ParameterOfMessage(why);
  ASSERT_NE(r, nullptr) << why;
  EXPECT_STREQ(r->flag, "snapshots");
  run = {};
  run.window_strain = 0;
  ASSERT_FALSE(run.IsValid(&why));
  EXPECT_EQ(why, "window_strain = 0: must be > 0");
  ASSERT_NE(gd::ParameterOfMessage(why), nullptr);
  EXPECT_STREQ(gd::ParameterOfMessage(why)->flag, "strain");
  EXPECT_EQ(gd::WithFlagName(why), "--strain 0: must be > 0");
  run = {};
  run.steady.transient_safety_factor = 0.5;
  ASSERT_FALSE(run.IsValid(&why));
  EXPECT_STREQ(gd::ParameterOfMessage(why)->flag, "transient-safety");
  gd::Scene scene;
  scene.grains = 10;
  ASSERT_FALSE(scene.IsValid(&why));
  EXPECT_STREQ(gd::ParameterOfMessage(why)->flag, "grains");
  gd::SimulationOptions sim;
  sim.skin = 0;
  ASSERT_FALSE(sim.IsValid(gd::Scene{}, &why));
  EXPECT_STREQ(gd::ParameterOfMessage(why)->flag, "skin");
  // A bad scene is SimulationOptions' refusal too, with the scene's reason.
  ASSERT_FALSE(gd::SimulationOptions{}.IsValid(scene, &why));
  EXPECT_EQ(why, "grains = 10: must be >= 100");
}

// IsValid's contract (Ceres's): true leaves *why alone, false writes it, and
// why may be null.
TEST(RunParameters, IsValidTakesANullWhyAndWritesOnlyOnFailure) {
  std::string why = "untouched";
  EXPECT_TRUE(gd::Scene{}.IsValid(&why));
  EXPECT_TRUE(gd::SimulationOptions{}.IsValid(gd::Scene{}, &why));
  EXPECT_TRUE(gd::RunOptions{}.IsValid(&why));
  EXPECT_EQ(why, "untouched");
  EXPECT_TRUE(gd::Scene{}.IsValid(nullptr));
  EXPECT_TRUE(gd::SimulationOptions{}.IsValid(gd::Scene{}, nullptr));
  EXPECT_TRUE(gd::RunOptions{}.IsValid(nullptr));
  gd::Scene scene;
  scene.I = 0;
  gd::SimulationOptions sim;
  sim.threads = -1;
  gd::RunOptions run;
  run.check_strain = 0;
  EXPECT_FALSE(scene.IsValid(nullptr));
  EXPECT_FALSE(gd::SimulationOptions{}.IsValid(scene, nullptr));
  EXPECT_FALSE(sim.IsValid(gd::Scene{}, nullptr));
  EXPECT_FALSE(run.IsValid(nullptr));
  // The limit the stability envelope lowers.
  scene = {};
  scene.steps_per_collision = 5;
  EXPECT_FALSE(scene.IsValid(&why));
  EXPECT_EQ(why.rfind("steps_per_collision = 5: must be >= ", 0), 0u) << why;
  EXPECT_TRUE(scene.IsValid(&why, 5));
}

}  // namespace
