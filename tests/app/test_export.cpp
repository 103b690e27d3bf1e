// granrheo export: the frames `simulate --snapshots EVERY` keeps in the run
// file, written as one extended-XYZ trajectory (Ovito), VTP files with a PVD
// collection (ParaView) and contact tables; the last frame equals the final
// configuration `simulate --snapshot` writes from the engine itself.
#include <cmath>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "binary_fixture.hpp"

namespace fs = std::filesystem;

namespace {

class Export : public granrheo::testing::BinaryTest {
 protected:
  Export() : BinaryTest("granrheo_test_export") {}
  // A short run keeping frames every 0.25 strain, and its final snapshot.
  void Simulate() {
    ASSERT_EQ(RunCommand("simulate --I 0.3 --grains 200 --strain 1 --min-transient-strain 0.5 --seed 2 "
                         "--snapshots 0.25 --out run.h5 --snapshot final --quiet"),
              0)
        << Err();
  }
  // The frames of an extended-XYZ file: each frame's header line and its rows.
  struct XyzFrame {
    std::string header;
    std::vector<std::string> rows;
  };
  std::vector<XyzFrame> ReadXyz(const fs::path& p) const {
    const auto lines = Lines(Slurp(p));
    std::vector<XyzFrame> out;
    for (std::size_t k = 0; k < lines.size();) {
      const std::size_t n = std::stoul(lines[k]);
      XyzFrame f{lines.at(k + 1), {}};
      for (std::size_t i = 0; i < n; ++i) f.rows.push_back(lines.at(k + 2 + i));
      out.push_back(f);
      k += 2 + n;
    }
    return out;
  }
  static double Strain(const std::string& header) {
    std::smatch m;
    EXPECT_TRUE(std::regex_search(header, m, std::regex("strain=([-0-9.eE+]+)"))) << header;
    return std::stod(m[1]);
  }
};

}  // namespace

TEST_F(Export, XyzTrajectoryHoldsEveryFrameAndEndsAtTheFinalState) {
  Simulate();
  ASSERT_EQ(RunCommand("export run.h5 --format xyz --out traj"), 0) << Err();
  const auto frames = ReadXyz(dir_ / "traj.xyz");
  // Strain 0, every 0.25 up to the end of the run (>= 1.5: transient 0.5 + window 1).
  ASSERT_GE(frames.size(), 7u);
  for (std::size_t k = 0; k + 1 < frames.size(); ++k) {
    EXPECT_NEAR(Strain(frames[k].header), 0.25 * k, 0.011) << "frame " << k;
    EXPECT_EQ(frames[k].rows.size(), 200u);
    EXPECT_NE(frames[k].header.find("Lattice="), std::string::npos);
    EXPECT_NE(frames[k].header.find("lees_edwards_offset="), std::string::npos);
  }
  const auto final = ReadXyz(dir_ / "final.xyz");
  ASSERT_EQ(final.size(), 1u);
  EXPECT_EQ(frames.back().header, final[0].header);
  EXPECT_EQ(frames.back().rows, final[0].rows);
  EXPECT_NE(frames.front().rows, frames.back().rows);
  // One frame alone.
  ASSERT_EQ(RunCommand("export run.h5 --format xyz --out one --frames 2"), 0) << Err();
  const auto one = ReadXyz(dir_ / "one.xyz");
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].rows, frames[2].rows);
}

TEST_F(Export, VtpFilesAndACollectionWithTheStrainAsTime) {
  Simulate();
  ASSERT_EQ(RunCommand("export run.h5 --format vtp --out f"), 0) << Err();
  const std::string pvd = Slurp(dir_ / "f.pvd");
  std::regex entry("timestep=\"([^\"]+)\"[^>]*file=\"([^\"]+)\"");
  std::vector<double> t;
  for (auto it = std::sregex_iterator(pvd.begin(), pvd.end(), entry); it != std::sregex_iterator(); ++it) {
    t.push_back(std::stod((*it)[1]));
    EXPECT_TRUE(fs::exists(dir_ / (*it)[2].str())) << (*it)[2];
  }
  ASSERT_GE(t.size(), 7u);
  for (std::size_t k = 1; k < t.size(); ++k) EXPECT_GT(t[k], t[k - 1]);
  // The last frame's network is the final snapshot's.
  EXPECT_EQ(Slurp(dir_ / ("f_" + std::string(6 - std::to_string(t.size() - 1).size(), '0') +
                          std::to_string(t.size() - 1) + ".vtp")),
            Slurp(dir_ / "final.vtp"));
  ASSERT_EQ(RunCommand("export run.h5 --format csv --out c --frames last"), 0) << Err();
  bool found = false;
  for (const auto& e : fs::directory_iterator(dir_))
    if (e.path().filename().string().starts_with("c_") && e.path().extension() == ".csv") {
      EXPECT_EQ(Slurp(e.path()), Slurp(dir_ / "final.contacts.csv"));
      found = true;
    }
  EXPECT_TRUE(found);
}

TEST_F(Export, BadInputIsNamed) {
  ASSERT_EQ(RunCommand("simulate --I 0.3 --grains 150 --strain 0.5 --min-transient-strain 0.5 --out plain.h5 --quiet"), 0)
      << Err();
  EXPECT_EQ(RunCommand("export plain.h5 --format xyz --out x"), 2);
  EXPECT_NE(Err().find("--snapshots"), std::string::npos) << Err();
  EXPECT_EQ(RunCommand("export missing.h5 --format xyz --out x"), 2);
  EXPECT_NE(Err().find("missing.h5"), std::string::npos) << Err();
  Simulate();
  EXPECT_EQ(RunCommand("export run.h5 --format pdb --out x"), 2);
  EXPECT_NE(Err().find("pdb"), std::string::npos) << Err();
  EXPECT_EQ(RunCommand("export run.h5 --format xyz --out x --frames 999"), 2);
  EXPECT_NE(Err().find("999"), std::string::npos) << Err();
  EXPECT_FALSE(fs::exists(dir_ / "x.xyz"));
}
