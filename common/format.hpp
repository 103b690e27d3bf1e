// common/format.hpp: the project's number-to-text conversions, each written
// once. dem/, fitting/, app/ and tests/ all use these; pick by purpose:
//   RoundTrip   files read by programs (CSV cells, JSON): exact, shortest
//   RoundTripG  words a person or a parser reads back (--help defaults,
//               argument words, INI values): exact, %g's layout
//   Sig         tables, reports and messages: n significant digits
//   Fixed       columns that line up: n digits after the point
//   Duration    wall times in progress lines: 1h02m, 3m05s, 42s
//   Seconds     wall times in reports: 42.0 s, 125 s (2.1 min)
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

namespace granrheo::format {

// The fewest digits that read back bit for bit, in std::to_chars' shorter
// of fixed and scientific (1e-05, 0.001, 123456789).
inline std::string RoundTrip(double v) {
  char buf[64];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

// The fewest digits that read back bit for bit, in %g's layout (0.0001 and
// 1e-05, as printf's %g switches): what people expect to type.
inline std::string RoundTripG(double v) {
  char buf[64];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general).ptr);
}

// printf's %.*g: `digits` significant digits. 6 is what std::ostream prints
// by default, so Sig(v) == (std::ostringstream() << v).str().
inline std::string Sig(double v, int digits = 6) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

// printf's %.*f.
inline std::string Fixed(double v, int digits) {
  char buf[352];  // %f of DBL_MAX is 309 digits before the point
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// A wall time for progress lines, rounded to the second: 1h02m, 3m05s, 42s.
inline std::string Duration(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", s / 3600, s / 60 % 60);
  else if (s >= 60) std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%lds", s);
  return buf;
}

// A wall time for reports: 42.0 s, or 125 s (2.1 min) from a minute on.
inline std::string Seconds(double s) {
  char buf[64];
  if (s >= 60) std::snprintf(buf, sizeof buf, "%.0f s (%.1f min)", s, s / 60);
  else std::snprintf(buf, sizeof buf, "%.1f s", s);
  return buf;
}

}  // namespace granrheo::format
