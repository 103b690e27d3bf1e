#pragma once
// ContactLaw: composes the pieces of contact/pieces.hpp at compile time.
// Call order: normal first (friction needs the normal force), then friction.
// The touch test (Interacts) and the list's extra reach (MaxRange) are the
// law's too, so the engine writes them once for every law.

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
  static_assert(AdhesionPiece<Adhesion>);
  Normal normal;
  Damping damping;
  Friction friction;
  Adhesion adhesion;

  static constexpr bool has_friction = Friction::enabled;
  static constexpr bool has_adhesion = Adhesion::enabled;
  // Acts beyond touching (a gap up to adhesion.Range(r_i, r_j)).
  static constexpr bool ranged = Adhesion::ranged;
  // Per-pair history: friction's elongation plus the adhesion's own.
  static constexpr int history_width = (Friction::enabled ? 1 : 0) + Adhesion::history_width;
  // A bond per pair (the adhesion's history): it forms on touching and acts
  // across a gap only while it lasts (JKR-like, capillary).
  static constexpr bool bonded = Adhesion::history_width > 0;
  static_assert(Adhesion::history_width <= 1, "the engine stores one bond scalar per pair");

  // The one touch test: does the pair at squared distance d2 interact?
  // Without a range exactly d2 < (r_i + r_j)^2; a bonded law reaches beyond
  // touching only for a pair whose bond lasts (`bond`).
  bool Interacts(double d2, double ri, double rj, bool bond = false) const {
    const double rr = ri + rj;
    if constexpr (bonded) {
      const double reach = rr + adhesion.Range(ri, rj);
      return d2 < rr * rr || (bond && d2 < reach * reach);
    } else if constexpr (ranged) {
      const double reach = rr + adhesion.Range(ri, rj);
      return d2 < reach * reach;
    } else {
      return d2 < rr * rr;
    }
  }
  // A bound on the range over all pairs, for the neighbour list and its skin.
  double MaxRange(double max_radius) const {
    if constexpr (ranged) return std::max(adhesion.Range(max_radius, max_radius), 0.0);
    return 0;
  }

  // c.delta > 0: overlap (a ranged law also sees gaps, delta < 0);
  // c.vn: (v_i - v_j).n; c.vt: relative tangential velocity of the contact
  // points; s_old: history; dt: time step.
  ContactForce Evaluate(const ContactContext& c, double s_old, double dt) const {
    double f_rep = normal.Force(c.delta) + damping.Force(c.vn, c.reduced_mass);
    if constexpr (ranged) f_rep = c.delta > 0 ? f_rep : 0.0;  // no spring across a gap
    double f_tot = f_rep;
    if constexpr (Adhesion::enabled) f_tot += adhesion.Force(c);
    double ft = 0, s = 0;
    if constexpr (Friction::enabled) {
      double base = f_rep;
      if constexpr (Friction::total_base) base = f_tot;
      const double limit = friction.mu * std::max(base, 0.0);
      const double s_new = s_old + c.vt * dt;
      const double trial = -friction.kt * s_new;
      ft = std::min(std::max(trial, -limit), limit);
      // Sliding: the spring is reset to the length that carries the limit.
      s = (std::abs(trial) > limit) ? -ft * friction.inv_kt : s_new;
      if constexpr (ranged) s = c.delta > 0 ? s : 0.0;  // the spring starts at touching
    }
    return {f_tot, ft, s};
  }

  // The pair-only form (tests): equal radii are not needed by any piece that
  // ignores them; ranged pieces need the full context.
  ContactForce Evaluate(double delta, double vn, double vt, double reduced_mass, double s_old, double dt) const {
    return Evaluate(ContactContext{delta, 0.5, 0.5, 1.0, 0.0, vn, vt, reduced_mass}, s_old, dt);
  }
};

}  // namespace granrheo::dem::contact
