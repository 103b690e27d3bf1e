#pragma once
// ContactLaw: composes the pieces of contact/pieces.hpp at compile time.
// Call order: normal first (friction needs the normal force), then friction.

#include <algorithm>
#include <cmath>

#include "dem/contact/pieces.hpp"

namespace granrheo::dem::contact {

struct ContactForce {
  double fn;  // normal force on grain i along n = (r_i - r_j)/|r_i - r_j| (repulsion > 0)
  double ft;  // tangential force on grain i along t = (-n_y, n_x)
  double s;   // updated tangential spring elongation (history)
};

template <class Normal, class Damping, class Friction, class Adhesion>
struct ContactLaw {
  Normal normal;
  Damping damping;
  Friction friction;
  Adhesion adhesion;

  static constexpr bool has_friction = Friction::enabled;
  static constexpr bool has_adhesion = Adhesion::enabled;

  // delta > 0: overlap; vn: (v_i - v_j).n; vt: relative tangential velocity of
  // the contact points; s_old: history; dt: time step.
  ContactForce Evaluate(double delta, double vn, double vt, double reduced_mass, double s_old,
                        double dt) const {
    const double f_rep = normal.Force(delta) + damping.Force(vn, reduced_mass);
    double f_tot = f_rep;
    if constexpr (Adhesion::enabled) f_tot += adhesion.Force(delta);
    double ft = 0, s = 0;
    if constexpr (Friction::enabled) {
      double base = f_rep;
      if constexpr (Friction::total_base) base = f_tot;
      const double limit = friction.mu * std::max(base, 0.0);
      const double s_new = s_old + vt * dt;
      const double trial = -friction.kt * s_new;
      ft = std::min(std::max(trial, -limit), limit);
      // Sliding: the spring is reset to the length that carries the limit.
      s = (std::abs(trial) > limit) ? -ft * friction.inv_kt : s_new;
    }
    return {f_tot, ft, s};
  }
};

}  // namespace granrheo::dem::contact
