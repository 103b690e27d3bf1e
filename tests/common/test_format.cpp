// common/format.hpp: the round-trip forms read back bit for bit, and each
// other form prints what the code it replaced printed (printf, std::ostream).
#include "common/format.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iomanip>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace format = granrheo::format;

// Doubles from every binade: random bit patterns (subnormals to DBL_MAX,
// both signs, uniform in the exponent), with the ends and simple decimals.
std::vector<double> TestValues() {
  std::vector<double> v = {0.0,    -0.0,  5e-324, DBL_MIN, DBL_MAX, -DBL_MAX, 0.1,         1.0 / 3,
                           0.0001, 1e-05, 1e-4 / 3, 100,   1e5,     1e16,     1e17,        123456789,
                           2.5e-3, 0.95,  0.0123456789};
  std::mt19937_64 rng(20261220);
  while (v.size() < 10000) {
    const double x = std::bit_cast<double>(rng());
    if (std::isfinite(x)) v.push_back(x);
  }
  return v;
}

void ExpectReadsBack(const std::string& text, double v) {
  char* end = nullptr;
  const double back = std::strtod(text.c_str(), &end);
  ASSERT_EQ(*end, '\0') << text;
  EXPECT_EQ(std::bit_cast<std::uint64_t>(back), std::bit_cast<std::uint64_t>(v)) << text;
}

TEST(Format, RoundTripReadsBackBitForBit) {
  for (const double v : TestValues()) {
    ExpectReadsBack(format::RoundTrip(v), v);
    if (HasFailure()) return;  // one value is enough to see the bug
  }
}

TEST(Format, RoundTripGReadsBackBitForBit) {
  for (const double v : TestValues()) {
    ExpectReadsBack(format::RoundTripG(v), v);
    if (HasFailure()) return;
  }
}

TEST(Format, RoundTripIsTheShorterOfFixedAndScientific) {
  EXPECT_EQ(format::RoundTrip(0.1), "0.1");
  EXPECT_EQ(format::RoundTrip(0.001), "0.001");
  EXPECT_EQ(format::RoundTrip(0.0001), "1e-04");  // shorter than 0.0001; %g would not switch yet
  EXPECT_EQ(format::RoundTrip(1e-05), "1e-05");
  EXPECT_EQ(format::RoundTrip(123456789), "123456789");
  EXPECT_EQ(format::RoundTrip(1e20), "1e+20");
  EXPECT_EQ(format::RoundTrip(0.0123456789), "0.0123456789");
}

// %g's switch: scientific below 1e-4 and from 1e6 on (its precision 6).
TEST(Format, RoundTripGUsesGLayout) {
  EXPECT_EQ(format::RoundTripG(0.0001), "0.0001");
  EXPECT_EQ(format::RoundTripG(1e-05), "1e-05");
  EXPECT_EQ(format::RoundTripG(100), "100");
  EXPECT_EQ(format::RoundTripG(123456), "123456");
  EXPECT_EQ(format::RoundTripG(1e6), "1e+06");
  EXPECT_EQ(format::RoundTripG(1234567), "1.234567e+06");
  EXPECT_EQ(format::RoundTripG(0.0123456789), "0.0123456789");
  EXPECT_EQ(format::RoundTripG(5e-324), "5e-324");
  EXPECT_EQ(format::RoundTripG(-0.0), "-0");
}

// What `out << v` prints at the stream's default precision (6), at `precision`,
// and in std::fixed.
std::string Streamed(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string Streamed(double v, int precision) {
  std::ostringstream s;
  s << std::setprecision(precision) << v;
  return s.str();
}

std::string StreamedFixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

TEST(Format, SigIsWhatAStreamPrints) {
  const double inf = std::numeric_limits<double>::infinity();
  for (const double v : {0.0, -0.0, 1.0, -2.5, 0.1, 1.0 / 3, 123456.0, 1234567.0, 1e-5, 0.0001, 9.9999995,
                         999999.5, 1e300, -1e-300, 5e-324, inf, -inf, std::nan("")}) {
    EXPECT_EQ(format::Sig(v), Streamed(v)) << v;
    for (const int p : {1, 2, 3, 4, 8, 10, 17}) EXPECT_EQ(format::Sig(v, p), Streamed(v, p)) << v << " at " << p;
  }
  EXPECT_EQ(format::Sig(0.000123456789), "0.000123457");
  EXPECT_EQ(format::Sig(0.000123456789, 2), "0.00012");
}

TEST(Format, Fixed) {
  EXPECT_EQ(format::Fixed(3.14159, 2), "3.14");
  EXPECT_EQ(format::Fixed(-0.0001, 2), "-0.00");
  EXPECT_EQ(format::Fixed(95, 0), "95");
  EXPECT_EQ(format::Fixed(0.5, 0), "0");  // printf rounds half to even
  EXPECT_EQ(format::Fixed(1.5, 0), "2");
  for (const double v : {0.0, -1.0, 0.12345, 2.675, 1e-7, 123456.789, 1e22})
    for (const int d : {0, 1, 2, 4, 9})
      EXPECT_EQ(format::Fixed(v, d), StreamedFixed(v, d)) << v << " at " << d;
  // No truncation at the largest double: 309 digits, the point and 2 more.
  const std::string max = format::Fixed(DBL_MAX, 2);
  EXPECT_EQ(max.size(), 312u);
  EXPECT_EQ(std::strtod(max.c_str(), nullptr), DBL_MAX);
}

TEST(Format, Duration) {
  EXPECT_EQ(format::Duration(0), "0s");
  EXPECT_EQ(format::Duration(-5), "0s");
  EXPECT_EQ(format::Duration(42), "42s");
  EXPECT_EQ(format::Duration(59.4), "59s");
  EXPECT_EQ(format::Duration(59.6), "1m00s");
  EXPECT_EQ(format::Duration(185), "3m05s");
  EXPECT_EQ(format::Duration(3599.4), "59m59s");
  EXPECT_EQ(format::Duration(3599.5), "1h00m");
  EXPECT_EQ(format::Duration(3720), "1h02m");
  EXPECT_EQ(format::Duration(100 * 3600.0 + 59), "100h00m");
}

TEST(Format, Seconds) {
  EXPECT_EQ(format::Seconds(0), "0.0 s");
  EXPECT_EQ(format::Seconds(42), "42.0 s");
  EXPECT_EQ(format::Seconds(59.94), "59.9 s");
  EXPECT_EQ(format::Seconds(60), "60 s (1.0 min)");
  EXPECT_EQ(format::Seconds(125), "125 s (2.1 min)");
  EXPECT_EQ(format::Seconds(7200), "7200 s (120.0 min)");
}

}  // namespace
