#include "fitting/profile.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace granrheo::fitting {

ProfileEnd FindProfileEnd(const ProfileObjective& objective, double estimate, double s_min,
                          double threshold, int direction, double bound,
                          const ProfileOptions& options) {
  if (direction != -1 && direction != 1) {
    throw std::invalid_argument("FindProfileEnd: direction must be -1 or +1");
  }
  if (!(threshold > 0) || !(options.step > 0) || !std::isfinite(options.step)) {
    throw std::invalid_argument("FindProfileEnd: threshold and step must be positive and finite");
  }
  ProfileEnd end;
  auto delta = [&](double v, bool* ok) {
    ++end.evaluations;
    const double s = objective(v, ok);
    if (*ok && !std::isfinite(s)) *ok = false;
    return s - s_min - threshold;
  };

  // Bracket: inside at the estimate (delta = -threshold), step out until positive.
  double v_in = estimate, d_in = -threshold;
  double v_out = estimate, d_out = -threshold;
  bool bracketed = false;
  for (int k = 0; k <= options.max_doublings; ++k) {
    double v = estimate + direction * options.step * std::ldexp(1.0, k);
    bool hit_bound = false;
    if (std::isfinite(bound) && direction * (v - bound) >= 0) {
      v = bound;
      hit_bound = true;
    }
    bool ok = true;
    const double d = delta(v, &ok);
    if (!ok) {
      std::ostringstream msg;
      msg << "refit failed at " << v;
      end.note = msg.str();
      end.refit_failed = true;
      return end;
    }
    if (d >= 0) {
      v_out = v;
      d_out = d;
      bracketed = true;
      break;
    }
    v_in = v;
    d_in = d;
    if (hit_bound) {
      end.ok = true;
      end.at_bound = true;
      end.value = bound;
      end.note = "reached bound";
      return end;
    }
  }
  if (!bracketed) {
    std::ostringstream msg;
    msg << "objective did not cross the threshold within " << options.step
        << " * 2^" << options.max_doublings << " of the estimate";
    end.note = msg.str();
    return end;
  }

  // Illinois: regula falsi that halves the stale end's value to keep
  // superlinear convergence.
  int stale = 0;
  double v = v_out;
  for (int it = 0; it < options.max_refinements; ++it) {
    v = v_in - d_in * (v_out - v_in) / (d_out - d_in);
    bool ok = true;
    const double d = delta(v, &ok);
    if (!ok) {
      std::ostringstream msg;
      msg << "refit failed at " << v;
      end.note = msg.str();
      end.refit_failed = true;
      return end;
    }
    if (std::abs(d) <= options.rel_tolerance * threshold ||
        std::abs(v_out - v_in) <= 1e-14 * std::max(1.0, std::abs(v))) {
      end.ok = true;
      end.value = v;
      return end;
    }
    if (d < 0) {
      v_in = v;
      d_in = d;
      if (stale == -1) d_out *= 0.5;
      stale = -1;
    } else {
      v_out = v;
      d_out = d;
      if (stale == 1) d_in *= 0.5;
      stale = 1;
    }
  }
  end.ok = true;  // best estimate after max_refinements
  end.value = v;
  end.note = "root finder hit its evaluation limit";
  return end;
}

}  // namespace granrheo::fitting
