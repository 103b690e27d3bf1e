#pragma once
// Engine: the time stepper for an arbitrary set of disks in a Lees-Edwards
// cell. Simulation drives it for the paper's scene; tests drive it directly
// with two or three grains. Units are whatever the caller uses (Simulation:
// d = rho = P = 1).
//
// One step (velocity Verlet with spin):
//   1. v += F/m dt/2, omega += T/I dt/2
//   2. r += v dt; LE offset += gammadot h dt
//   3. h *= exp(rate dt), y *= exp(rate dt)   (barostat or fixed rate)
//   4. rebuild the neighbour list if the displacement check demands it
//   5. contact forces (two passes: pack touching pairs, then compute)
//   6. v += F/m dt/2, omega += T/I dt/2

#include <cstdint>
#include <string>
#include <vector>

#include "dem/barostat.hpp"
#include "dem/contact/adhesion_table.hpp"
#include "dem/lees_edwards.hpp"
#include "dem/neighbours.hpp"
#include "dem/scene.hpp"
#include "dem/state.hpp"

namespace granrheo::dem {

struct EngineConfig {
  double k_n = 1000;           // normal stiffness
  double k_t = 500;            // tangential stiffness
  double friction = 0.5;       // mu_p
  double restitution = 0.5;    // e_n, exact per pair
  double f0 = 0;               // adhesion force; 0 selects the no-adhesion kernel
  // Which row of contact/adhesion_table.hpp; a law that vanishes at its
  // parameters (f0 = 0) runs the no-adhesion kernel.
  contact::AdhesionLaw adhesion_law = contact::AdhesionLaw::kConstant;
  double adhesion_range = 0;   // interaction range beyond touching, for a ranged law
  CoulombBase coulomb_base = CoulombBase::kRepulsive;
  double shear_rate = 0;       // gammadot of the Lees-Edwards images
  double dt = 1e-3;
  double skin = 0.3;           // Verlet skin (absolute length)
  int threads = 1;             // chunks = threads; results depend only on this
  double max_overlap = 0.1;    // SimulationError when an overlap exceeds this (length)
  int sort_every = 8;          // spatial re-sort every n rebuilds; 0 = never
  // Height control: barostat when enabled, otherwise the fixed rate hdot/h.
  bool barostat = false;
  BarostatLaw barostat_law{};
  double fixed_height_rate = 0;
  // Time constant of the exponential low-pass filter on each grain's
  // acceleration F/m (particles().afx, afy): a_f += (1 - e^(-dt/tau)) (F/m - a_f)
  // every step (exact for a force constant over the step: a step input is
  // filtered to 1 - e^(-k dt/tau) after k steps). A fixed tau >> t_c gives the rigid-grain limit of the
  // acceleration fluctuation (dem/MEASUREMENTS.md). 0 = off: no arrays, no cost.
  double accel_filter_time = 0;
  // Tests: run the adhesive kernel even when f0 == 0 (must match the plain one).
  bool force_adhesion_kernel = false;
};

// Per-contact data of the current configuration (diagnostics; Observe only).
struct ContactSnapshot {
  std::vector<int> i, j;
  std::vector<double> dx, dy;      // r_i - r_j(image)
  std::vector<double> fx, fy;      // force on i
  std::vector<double> ai, aj;      // distance of the contact point from each centre
  std::vector<double> delta;
  std::vector<double> ft, fn;
  std::size_t size() const { return i.size(); }
  void clear() {
    for (auto* v : {&i, &j}) v->clear();
    for (auto* v : {&dx, &dy, &fx, &fy, &ai, &aj, &delta, &ft, &fn}) v->clear();
  }
};

// What a checkpoint keeps of an engine (its data, apart from the config,
// its model, which the caller gives again): particles, contact pairs with
// their histories, the cell, the clock and the counters. The workspace
// (chunks, buffers) is rebuilt from it. Written by dem/io/engine_state.*.
struct EngineState {
  ParticleArrays particles;  // inv_mass and inv_inertia are not kept (derived); afx, afy when filtered
  NeighbourPairs pairs;      // i, j, sy, history, xshift (syd is derived)
  std::vector<double> x0, y0;  // positions at the last rebuild
  LeesEdwardsBox box{};
  double h0 = 1, offset_since = 0, strain = 0, time = 0;
  std::int64_t steps = 0, rebuilds = 0, lost_histories = 0;
  double syy_contact = 0, syy_kinetic = 0, max_overlap = 0;
  bool barostat = false;
  double fixed_height_rate = 0;
};

class Engine {
 public:
  Engine() = default;
  // Particles need x, y, vx, vy, omega, radius (masses from rho = 1 unless set
  // by the caller, see SetDensity). Computes the list and the first forces.
  Engine(const EngineConfig& config, ParticleArrays particles, LeesEdwardsBox box);

  void Step();
  void Run(std::int64_t steps) { for (std::int64_t s = 0; s < steps; ++s) Step(); }

  // After editing particles()/box() directly: rebuild and recompute forces.
  void Refresh();
  void SetShearRate(double shear_rate);
  void SetBarostat(bool enabled) { config_.barostat = enabled; }
  void SetFixedHeightRate(double rate) { config_.fixed_height_rate = rate; }
  void ResetClock() { strain_ = 0; time_ = 0; }
  void ResetCounters() { steps_ = 0; rebuilds_ = 0; }  // a warm start counts its own steps
  // Constant external force per grain, indexed by grain id (tests: pulling
  // and pressing pairs). Empty vectors switch it off.
  void SetExternalForces(std::vector<double> fx, std::vector<double> fy);

  const EngineConfig& config() const { return config_; }
  // Tests: change parameters in place (call Refresh() afterwards).
  EngineConfig& mutable_config() { return config_; }
  const ParticleArrays& particles() const { return p_; }
  ParticleArrays& mutable_particles() { return p_; }
  const LeesEdwardsBox& box() const { return box_; }
  LeesEdwardsBox& mutable_box() { return box_; }
  const NeighbourPairs& pairs() const { return pairs_; }
  int size() const { return p_.size(); }

  double strain() const { return strain_; }
  double time() const { return time_; }
  std::int64_t steps() const { return steps_; }
  std::int64_t rebuilds() const { return rebuilds_; }
  // Pairs touching at a rebuild that the new list missed, so that their
  // history could not be carried over (must be 0).
  std::int64_t lost_histories() const { return lost_histories_; }
  // syy (contact + kinetic, positive in compression) seen by the barostat at the last step.
  double barostat_syy() const { return syy_contact_ + syy_kinetic_; }
  double last_max_overlap() const { return max_overlap_; }

  // Recomputes every touching contact with the contact law (no history update).
  ContactSnapshot Contacts() const;
  // The same into `out`, whose capacity is reused: an observer sampling every
  // few dozen steps then allocates nothing (fresh vectors page-faulted ~8 MB
  // per sample at 20,000 grains).
  void Contacts(ContactSnapshot& out) const;

  EngineState State() const;
  // Restores the whole state; the config (parameters) comes from the caller.
  // Throws std::runtime_error ("checkpoint: ...") on any index or length the
  // kernels would trust, so that a state that loads never crashes a run.
  void Restore(const EngineConfig& config, EngineState state);

  void Rebuild();

 private:
  template <class Law> void ComputeForces(const Law& law_ref);
  template <class Law> void ContactsImpl(const Law& law, ContactSnapshot& out) const;
  template <class F> void DispatchLaw(F&& f) const;
  void UpdateListRange();  // list_range_ from the law
  // Step()'s stages (engine.cpp), in order.
  struct StepPlan {
    double dt, hdt;
    double s;             // height factor over the step, exp(hdot/h dt)
    double doff;          // Lees-Edwards offset change
    double stretch_kick;  // gammadot (s - 1): the mean flow follows the stretch
    double half_h;
    double a, sfac;       // affine map since the rebuild: x' = x + a y, y' = sfac y
  };
  struct Displacements {  // non-affine, since the rebuild
    double max2 = 0, sum2 = 0, xlo = 1e300, xhi = -1e300, ylo = 1e300, yhi = -1e300;
  };
  StepPlan PlanStep() const;
  Displacements KickDrift(const StepPlan& plan);
  void AdvanceCell(const StepPlan& plan, const Displacements& u);
  void RebuildIfNeeded(const StepPlan& plan, const Displacements& u);
  void CheckOverlap() const;
  void SecondKick(const StepPlan& plan);
  void ForcesDispatch();  // contact (+ external) forces into p_.fx, fy, torque
  void SetupWorkspaces();
  template <class Law> bool TouchingAnyImage(const Law& law, int a, int b, bool bond) const;  // interacting under some image row (wrapped positions)
  void InitMasses();
  void ResetAccelFilter();  // a_f = F/m (or no arrays when the filter is off)

  EngineConfig config_{};
  ParticleArrays p_;
  LeesEdwardsBox box_{};
  NeighbourPairs pairs_;
  // Rebuild()'s scratch, kept so that a warm rebuild allocates nothing.
  struct Kept { std::int32_t a, b; double s, bond; };  // a pair's history and bond across a rebuild
  struct RebuildWorkspace {
    NeighbourWorkspace list;
    std::vector<Kept> kept;
    std::vector<int> cell, start, fill, order, new_index;  // the spatial sort's
    std::vector<double> copy;
    std::vector<std::int32_t> copy_id;
  } rebuild_ws_;
  double max_radius_ = 0;
  // The law's largest interaction range beyond touching (0 without one): the
  // list holds pairs within r_i + r_j + list_range_ + skin.
  double list_range_ = 0;

  double strain_ = 0, time_ = 0;
  std::int64_t steps_ = 0, rebuilds_ = 0, lost_histories_ = 0;
  double syy_contact_ = 0, syy_kinetic_ = 0, max_overlap_ = 0;

  // Reference for the displacement check: positions, height and offset drift since the rebuild.
  std::vector<double> x0_, y0_;
  double h0_ = 1, offset_since_ = 0;
  double umax2_ = 0;

  struct Chunk {
    std::size_t p0 = 0, p1 = 0;  // neighbour-pair range
    std::vector<std::int32_t> cand, ci, cj;
    std::vector<double> fx, fy, ti, tj;  // per touching pair
    int own0 = 0, own1 = 0;          // grains whose forces this chunk writes directly
    struct Foreign {
      std::int32_t i;
      double fx, fy, t;
    };
    std::vector<Foreign> foreign;    // forces on other chunks' grains, applied after
    int nforeign = 0;
    double syy = 0, max_delta = 0;
  };
  std::vector<Chunk> chunks_;
  // ComputeForces' last passes: a chunk's forces onto its own grains (the
  // others queued), then the queued ones and the chunks' sums.
  static void AddOwnForces(Chunk& ch, int nc, double* __restrict bx, double* __restrict by, double* __restrict bt);
  void AddForeignForcesAndSums();
  std::vector<double> ext_fx_, ext_fy_;
  std::vector<double> u2max_, kin_;  // per-chunk partial reductions
};

}  // namespace granrheo::dem
