#pragma once
// Height control at prescribed normal stress P:
//   hdot/h = gain * shear_rate * (syy - P)/P,  |hdot/h| <= max_rate * shear_rate.
// The gain is in units of the shear rate, so the control is slow against the
// flow's own rates; see dem/README.md for the tuning across K.

#include <algorithm>

namespace granrheo::dem {

struct BarostatLaw {
  double gain = 0.5;
  double max_rate = 0.1;
  double shear_rate = 0.1;
  double pressure = 1.0;

  double Rate(double syy) const {
    const double cap = max_rate * shear_rate;
    return std::clamp(gain * shear_rate * (syy - pressure) / pressure, -cap, cap);
  }
};

}  // namespace granrheo::dem
