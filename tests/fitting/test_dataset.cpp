// Dataset reading and validation: column matching by name, comments, extra
// columns, provenance across files, and every bad-input case naming file,
// line and column.
#include <H5Cpp.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "fitting/dataset.hpp"

namespace fs = std::filesystem;
using granrheo::fitting::Dataset;
using granrheo::fitting::DatasetError;
using granrheo::fitting::ReadCsv;
using granrheo::fitting::ReadDatasets;
using granrheo::fitting::ReadHdf5;
using granrheo::fitting::ValidateForLaws;

namespace {

const std::string kDir = GRANRHEO_SOURCE_DIR "/tests/fitting/data/datasets/";

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("granrheo_ds_" + std::to_string(::getpid()) + "_" +
             std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
             "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string Write(const std::string& name, const std::string& text) const {
    const auto p = path_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  std::string Path(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

// Expects ValidateForLaws (or the reader) to throw a DatasetError at file:line, column.
template <class F>
void ExpectError(F&& f, const std::string& file, int line, const std::string& column,
                 const std::string& fragment = "") {
  try {
    f();
    FAIL() << "no error thrown; expected " << file << ":" << line << " column " << column;
  } catch (const DatasetError& e) {
    EXPECT_EQ(e.file(), file) << e.what();
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.column(), column) << e.what();
    const std::string msg = e.what();
    EXPECT_NE(msg.find(file), std::string::npos) << msg;
    if (line > 0) EXPECT_NE(msg.find(":" + std::to_string(line)), std::string::npos) << msg;
    if (!column.empty()) EXPECT_NE(msg.find("'" + column + "'"), std::string::npos) << msg;
    if (!fragment.empty()) EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
  }
}

const std::string kHeader = "I,C,K,mu,mu_se,phi\n";

}  // namespace

TEST(Dataset, MatchesColumnsByNameAndSkipsCommentsAndExtras) {
  const Dataset ds = ReadCsv(kDir + "good_small.csv");
  ASSERT_EQ(ds.rows(), 3u);
  EXPECT_FALSE(ds.columns.count("notes"));  // not a schema column
  EXPECT_DOUBLE_EQ(ds.Column("I")[0], 0.01);
  EXPECT_DOUBLE_EQ(ds.Column("mu")[1], 0.35);
  EXPECT_DOUBLE_EQ(ds.Column("C")[2], 2.0);
  EXPECT_DOUBLE_EQ(ds.Column("K")[2], 1e-3);
  EXPECT_DOUBLE_EQ(ds.Column("phi")[2], 0.75);
  // Physical line numbers survive comments and blank lines.
  EXPECT_EQ(ds.row_line[0], 4);
  EXPECT_EQ(ds.row_line[1], 6);
  EXPECT_EQ(ds.row_line[2], 8);
  EXPECT_TRUE(ds.HasColumn("mu_se"));
  EXPECT_FALSE(ds.HasColumn("F"));
  EXPECT_NO_THROW(ValidateForLaws(ds, {"mu_d", "mu", "phi"}));
}

TEST(Dataset, SameValuesWhateverTheColumnOrder) {
  TempDir t;
  const auto a = t.Write("a.csv", "I,C,K,mu\n0.01,1,1e-3,0.4\n0.02,2,1e-4,0.5\n");
  const auto b = t.Write("b.csv", "junk,mu,K,C,I\nx,0.4,1e-3,1,0.01\ny,0.5,1e-4,2,0.02\n");
  const Dataset da = ReadCsv(a), db = ReadCsv(b);
  for (const char* c : {"I", "C", "K", "mu"})
    for (int r = 0; r < 2; ++r) EXPECT_EQ(da.Column(c)[r], db.Column(c)[r]) << c << r;
}

TEST(Dataset, ColumnsTheLawsDoNotUseMayBeAbsent) {
  TempDir t;
  const auto p = t.Write("m.csv", "I,C,mu\n0.01,0,0.3\n0.1,0,0.4\n");
  const Dataset ds = ReadCsv(p);
  EXPECT_NO_THROW(ValidateForLaws(ds, {"mu_d"}));  // no K, phi, F needed
  ExpectError([&] { ValidateForLaws(ds, {"phi"}); }, p, 0, "phi", "missing required column");
  ExpectError([&] { ValidateForLaws(ds, {"mu"}); }, p, 0, "K", "missing required column");
}

TEST(Dataset, ConcatenatesFilesWithProvenance) {
  TempDir t;
  const auto a = t.Write("a.csv", "I,C,K,mu\n0.01,0,1e-3,0.3\n0.02,0,1e-3,0.31\n");
  const auto b = t.Write("b.csv", "# second file\nI,C,K,mu\n0.05,1,1e-3,0.4\n");
  const Dataset ds = ReadDatasets({a, b});
  ASSERT_EQ(ds.rows(), 3u);
  ASSERT_EQ(ds.files.size(), 2u);
  EXPECT_EQ(ds.files[0].path, a);
  EXPECT_EQ(ds.files[1].path, b);
  EXPECT_EQ(ds.files[0].rows, 2u);
  EXPECT_EQ(ds.files[1].rows, 1u);
  EXPECT_EQ(ds.row_file[2], 1);
  EXPECT_EQ(ds.Where(2), b + ":3");
  EXPECT_DOUBLE_EQ(ds.Column("I")[2], 0.05);
  const std::string prov = ds.Provenance();
  EXPECT_NE(prov.find(a), std::string::npos);
  EXPECT_NE(prov.find(b), std::string::npos);
  EXPECT_NE(prov.find("2 rows"), std::string::npos);
}

TEST(Dataset, ConcatenationWithAColumnMissingFromOneFileNamesThatFile) {
  TempDir t;
  const auto a = t.Write("a.csv", "I,C,K,mu,phi\n0.01,0,1e-3,0.3,0.8\n");
  const auto b = t.Write("b.csv", "I,C,K,mu\n0.05,1,1e-3,0.4\n");
  const Dataset ds = ReadDatasets({a, b});
  EXPECT_FALSE(ds.HasColumn("phi"));
  EXPECT_TRUE(std::isnan(ds.Column("phi")[1]));
  ExpectError([&] { ValidateForLaws(ds, {"phi"}); }, b, 0, "phi", "missing required column");
  EXPECT_NO_THROW(ValidateForLaws(ds, {"mu_d", "mu"}));
}

TEST(Dataset, SeColumnInOnlySomeFilesIsRejected) {
  TempDir t;
  const auto a = t.Write("a.csv", "I,C,K,mu,mu_se\n0.01,0,1e-3,0.3,0.01\n");
  const auto b = t.Write("b.csv", "I,C,K,mu\n0.05,0,1e-3,0.4\n");
  const Dataset ds = ReadDatasets({a, b});
  ExpectError([&] { ValidateForLaws(ds, {"mu_d"}); }, b, 0, "mu_se");
}

TEST(Dataset, ShippedBadFilesNameLineAndColumn) {
  const std::string zero = kDir + "bad_zero_se.csv";
  ExpectError([&] { ValidateForLaws(ReadCsv(zero), {"mu_d"}); }, zero, 3, "mu_se", "> 0");
  const std::string phi = kDir + "bad_phi_range.csv";
  ExpectError([&] { ValidateForLaws(ReadCsv(phi), {"phi"}); }, phi, 4, "phi", "(0,1)");
}

struct BadCase {
  const char* name;
  const char* row;  // second data row, with header kHeader
  const char* law;
  const char* column;
  const char* fragment;
};

class DatasetBadValue : public ::testing::TestWithParam<BadCase> {};

TEST_P(DatasetBadValue, NamesFileLineAndColumn) {
  const BadCase& c = GetParam();
  TempDir t;
  // Line 1: comment, 2: header, 3: good row, 4: the bad row.
  const auto p = t.Write(std::string(c.name) + ".csv",
                         "# case\n" + kHeader + "0.01,1,1e-3,0.3,0.01,0.8\n" + c.row + "\n");
  ExpectError([&] { ValidateForLaws(ReadCsv(p), {c.law}); }, p, 4, c.column, c.fragment);
}

INSTANTIATE_TEST_SUITE_P(
    AllCases, DatasetBadValue,
    ::testing::Values(BadCase{"nan_mu", "0.02,1,1e-3,nan,0.01,0.8", "mu_d", "mu", "NaN"},
                      BadCase{"empty_mu", "0.02,1,1e-3,,0.01,0.8", "mu_d", "mu", "NaN or empty"},
                      BadCase{"inf_I", "inf,1,1e-3,0.3,0.01,0.8", "mu_d", "I", "infinite"},
                      BadCase{"zero_se", "0.02,1,1e-3,0.3,0,0.8", "mu_d", "mu_se", "> 0"},
                      BadCase{"neg_se", "0.02,1,1e-3,0.3,-0.01,0.8", "mu", "mu_se", "> 0"},
                      BadCase{"nan_se", "0.02,1,1e-3,0.3,nan,0.8", "mu", "mu_se", "NaN"},
                      BadCase{"zero_I", "0,1,1e-3,0.3,0.01,0.8", "mu_d", "I", "I must be > 0"},
                      BadCase{"neg_I", "-0.1,1,1e-3,0.3,0.01,0.8", "phi", "I", "I must be > 0"},
                      BadCase{"neg_C", "0.02,-1,1e-3,0.3,0.01,0.8", "mu_d", "C", "C must be >= 0"},
                      BadCase{"zero_K", "0.02,1,0,0.3,0.01,0.8", "mu", "K", "K must be > 0"},
                      BadCase{"neg_mu", "0.02,1,1e-3,-0.3,0.01,0.8", "mu", "mu", "mu must be > 0"},
                      BadCase{"phi_one", "0.02,1,1e-3,0.3,0.01,1", "phi", "phi", "(0,1)"},
                      BadCase{"phi_zero", "0.02,1,1e-3,0.3,0.01,0", "phi", "phi", "(0,1)"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Dataset, BadValueInAColumnNoLawUsesIsIgnored) {
  TempDir t;
  const auto p = t.Write("x.csv", kHeader + "0.01,0,1e-3,0.3,0.01,1.5\n");
  EXPECT_NO_THROW(ValidateForLaws(ReadCsv(p), {"mu_d"}));  // phi unused
  ExpectError([&] { ValidateForLaws(ReadCsv(p), {"phi"}); }, p, 2, "phi");
}

TEST(Dataset, ReadErrorsNameFileLineAndColumn) {
  TempDir t;
  const auto text = t.Write("text.csv", "I,C,mu\n0.01,0,0.3\n0.02,zero,0.3\n");
  ExpectError([&] { ReadCsv(text); }, text, 3, "C", "not a number");
  const auto ragged = t.Write("ragged.csv", "I,C,mu\n0.01,0,0.3\n0.02,0\n");
  ExpectError([&] { ReadCsv(ragged); }, ragged, 3, "", "fields");
  const auto quote = t.Write("quote.csv", "I,C,mu\n0.01,\"0,0.3\n");
  ExpectError([&] { ReadCsv(quote); }, quote, 2, "", "quote");
  const auto none = t.Write("none.csv", "# only a comment\n");
  ExpectError([&] { ReadCsv(none); }, none, 0, "", "no header");
  const auto norows = t.Write("norows.csv", "I,C,mu\n");
  ExpectError([&] { ReadCsv(norows); }, norows, 0, "", "no data rows");
  const auto noschema = t.Write("noschema.csv", "x,y\n1,2\n");
  ExpectError([&] { ReadCsv(noschema); }, noschema, 1, "", "schema");
  const auto dup = t.Write("dup.csv", "I,C,I\n1,2,3\n");
  ExpectError([&] { ReadCsv(dup); }, dup, 1, "I", "twice");
  ExpectError([&] { ReadCsv(t.Path("missing.csv")); }, t.Path("missing.csv"), 0, "", "cannot open");
  ExpectError([&] { ReadDatasets({}); }, "--data", 0, "", "no input");
  // A directory is named as one (it read as an empty file), with its measurements.csv when it has one.
  fs::create_directories(t.Path("runs"));
  ExpectError([&] { granrheo::fitting::ReadDataset(t.Path("runs")); }, t.Path("runs"), 0, "", "is a directory, not a measurements file (give");
  t.Write("runs/measurements.csv", "I,C,mu\n");
  ExpectError([&] { granrheo::fitting::ReadDataset(t.Path("runs")); }, t.Path("runs"), 0, "",
              "(its measurements: " + t.Path("runs") + "/measurements.csv)");
}

TEST(Dataset, ReadsHdf5MeasurementsGroupIncludingIntegerColumns) {
  TempDir t;
  const std::string p = t.Path("m.h5");
  {
    H5::H5File f(p, H5F_ACC_TRUNC);
    H5::Group g = f.createGroup("/measurements");
    hsize_t n[1] = {3};
    H5::DataSpace s(1, n);
    const double I[3] = {0.01, 0.02, 0.05}, mu[3] = {0.3, 0.32, 0.36};
    const int C[3] = {0, 0, 2};
    const double extra[3] = {9, 9, 9};
    g.createDataSet("I", H5::PredType::NATIVE_DOUBLE, s).write(I, H5::PredType::NATIVE_DOUBLE);
    g.createDataSet("mu", H5::PredType::NATIVE_DOUBLE, s).write(mu, H5::PredType::NATIVE_DOUBLE);
    g.createDataSet("C", H5::PredType::NATIVE_INT, s).write(C, H5::PredType::NATIVE_INT);
    g.createDataSet("not_schema", H5::PredType::NATIVE_DOUBLE, s)
        .write(extra, H5::PredType::NATIVE_DOUBLE);
  }
  const Dataset ds = granrheo::fitting::ReadDataset(p);  // by extension
  ASSERT_EQ(ds.rows(), 3u);
  EXPECT_EQ(ds.files[0].format, "hdf5");
  EXPECT_FALSE(ds.columns.count("not_schema"));
  EXPECT_DOUBLE_EQ(ds.Column("C")[2], 2.0);
  EXPECT_DOUBLE_EQ(ds.Column("mu")[1], 0.32);
  EXPECT_NO_THROW(ValidateForLaws(ds, {"mu_d"}));
  // Concatenated with a CSV, HDF5 rows keep their own provenance.
  const auto c = t.Write("c.csv", "I,C,mu\n0.1,0,0.4\n");
  const Dataset both = ReadDatasets({c, p});
  ASSERT_EQ(both.rows(), 4u);
  EXPECT_EQ(both.Where(3), p + ":3");
}

TEST(Dataset, Hdf5ProblemsAreNamed) {
  TempDir t;
  const std::string nogroup = t.Path("nogroup.h5");
  { H5::H5File f(nogroup, H5F_ACC_TRUNC); f.createGroup("/other"); }
  ExpectError([&] { ReadHdf5(nogroup); }, nogroup, 0, "", "/measurements");

  const std::string ragged = t.Path("ragged.h5");
  {
    H5::H5File f(ragged, H5F_ACC_TRUNC);
    H5::Group g = f.createGroup("/measurements");
    hsize_t n3[1] = {3}, n2[1] = {2};
    const double v[3] = {0.01, 0.02, 0.03};
    g.createDataSet("I", H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, n3))
        .write(v, H5::PredType::NATIVE_DOUBLE);
    g.createDataSet("mu", H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, n2))
        .write(v, H5::PredType::NATIVE_DOUBLE);
  }
  ExpectError([&] { ReadHdf5(ragged); }, ragged, 0, "mu", "length");

  const std::string badvalue = t.Path("badvalue.h5");
  {
    H5::H5File f(badvalue, H5F_ACC_TRUNC);
    H5::Group g = f.createGroup("/measurements");
    hsize_t n[1] = {2};
    const double I[2] = {0.01, 0.02}, C[2] = {0, 0}, mu[2] = {0.3, NAN};
    H5::DataSpace s(1, n);
    g.createDataSet("I", H5::PredType::NATIVE_DOUBLE, s).write(I, H5::PredType::NATIVE_DOUBLE);
    g.createDataSet("C", H5::PredType::NATIVE_DOUBLE, s).write(C, H5::PredType::NATIVE_DOUBLE);
    g.createDataSet("mu", H5::PredType::NATIVE_DOUBLE, s).write(mu, H5::PredType::NATIVE_DOUBLE);
  }
  // HDF5 "line" is row index + 1.
  ExpectError([&] { ValidateForLaws(ReadHdf5(badvalue), {"mu_d"}); }, badvalue, 2, "mu", "NaN");

  const std::string notfile = t.Write("garbage.h5", "this is not HDF5\n");
  ExpectError([&] { ReadHdf5(notfile); }, notfile, 0, "", "HDF5");
}

TEST(Dataset, WriteCsvRoundTrips) {
  TempDir t;
  const Dataset a = ReadCsv(kDir + "good_small.csv");
  const auto p = t.Path("rt.csv");
  granrheo::fitting::WriteCsv(a, p);
  const Dataset b = ReadCsv(p);
  ASSERT_EQ(b.rows(), a.rows());
  for (const auto& [name, v] : a.columns)
    for (std::size_t r = 0; r < v.size(); ++r) EXPECT_EQ(b.Column(name)[r], v[r]) << name;
  for (const auto& e : fs::directory_iterator(fs::path(p).parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  // pandas-default friendly: the first line is the header, numbers are the
  // shortest that round-trip (0.1, not 0.10000000000000001).
  std::ifstream in(p);
  std::string first, all((std::istreambuf_iterator<char>(in)), {});
  first = all.substr(0, all.find('\n'));
  EXPECT_EQ(first.rfind("I,", 0), 0u) << first;
  EXPECT_EQ(all.find('#'), std::string::npos);
  EXPECT_EQ(all.find("00000000"), std::string::npos) << all;
}

TEST(Dataset, UnknownLawIsRejected) {
  const Dataset ds = ReadCsv(kDir + "good_small.csv");
  EXPECT_THROW(ValidateForLaws(ds, {"mu_dd"}), std::invalid_argument);
}

// The same file twice, or a row pasted twice, is refused with both places
// named: fitted twice, a run's weight doubles and every SE shrinks by sqrt(2).
TEST(Dataset, DuplicatedRowsAndFilesAreRefused) {
  TempDir t;
  const std::string head = "I,C,K,mu,mu_se\n";
  const auto a = t.Write("a.csv", head + "0.01,0,0.001,0.31,0.003\n0.1,0,0.001,0.42,0.004\n");
  try {
    ReadDatasets({a, a});
    FAIL() << "the same file twice was read";
  } catch (const DatasetError& e) {
    EXPECT_NE(std::string(e.what()).find("given twice"), std::string::npos) << e.what();
  }
  const auto dup = t.Write("dup.csv", head + "0.01,0,0.001,0.31,0.003\n0.1,0,0.001,0.42,0.004\n0.01,0,0.001,0.31,0.003\n");
  try {
    ValidateForLaws(ReadCsv(dup), {"mu_d"});
    FAIL() << "a duplicated row was accepted";
  } catch (const DatasetError& e) {
    EXPECT_EQ(e.line(), 4);
    EXPECT_NE(std::string(e.what()).find("dup.csv:2"), std::string::npos) << e.what();
  }
  // A copy under another name is caught by its rows.
  const auto copy = t.Write("copy.csv", head + "0.01,0,0.001,0.31,0.003\n");
  EXPECT_THROW(ValidateForLaws(ReadDatasets({a, copy}), {"mu_d"}), DatasetError);
  // Replicas differ in their values: accepted.
  const auto rep = t.Write("rep.csv", head + "0.01,0,0.001,0.31,0.003\n0.01,0,0.001,0.312,0.003\n");
  EXPECT_NO_THROW(ValidateForLaws(ReadCsv(rep), {"mu_d"}));
}
