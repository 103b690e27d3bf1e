#include "dem/engine.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <tuple>

#include "dem/contact/law.hpp"
#include "dem/simulation_error.hpp"

namespace granrheo::dem {

namespace {

inline std::pair<std::size_t, std::size_t> Split(std::size_t n, int c, int chunks) {
  return {n * c / chunks, n * (c + 1) / chunks};
}

}  // namespace

Engine::Engine(const EngineConfig& config, ParticleArrays particles, LeesEdwardsBox box)
    : config_(config), p_(std::move(particles)), box_(box) {
  if (config_.threads < 1) config_.threads = 1;
  const int n = p_.size();
  if (n < 2) throw std::invalid_argument("Engine: need at least 2 grains");
  if (!(config_.dt > 0)) throw std::invalid_argument("Engine: dt must be > 0");
  if (!(config_.skin > 0)) throw std::invalid_argument("Engine: skin must be > 0");
  // Fill any missing arrays (tests may pass only x, y, radius).
  for (auto* v : {&p_.vx, &p_.vy, &p_.omega, &p_.fx, &p_.fy, &p_.torque})
    if (static_cast<int>(v->size()) != n) v->assign(n, 0.0);
  if (static_cast<int>(p_.id.size()) != n) {
    p_.id.resize(n);
    for (int i = 0; i < n; ++i) p_.id[i] = i;
  }
  if (static_cast<int>(p_.y.size()) != n || static_cast<int>(p_.radius.size()) != n)
    throw std::invalid_argument("Engine: x, y and radius must have the same length");
  InitMasses();
  box_.shear_rate = config_.shear_rate;
  config_.barostat_law.shear_rate = config_.shear_rate;
  Refresh();
  ResetAccelFilter();
}

void Engine::ResetAccelFilter() {
  if (!(config_.accel_filter_time > 0)) {
    p_.afx.clear();
    p_.afy.clear();
    return;
  }
  const int n = p_.size();
  p_.afx.resize(n);
  p_.afy.resize(n);
  for (int i = 0; i < n; ++i) {
    p_.afx[i] = p_.fx[i] * p_.inv_mass[i];
    p_.afy[i] = p_.fy[i] * p_.inv_mass[i];
  }
}


void Engine::InitMasses() {
  const int n = p_.size();
  p_.inv_mass.resize(n);
  p_.inv_inertia.resize(n);
  max_radius_ = 0;
  for (int i = 0; i < n; ++i) {
    const double r = p_.radius[i];
    if (!(r > 0)) throw std::invalid_argument("Engine: radius must be > 0");
    const double m = std::numbers::pi * r * r;  // rho = 1 (mass per area)
    p_.inv_mass[i] = 1.0 / m;
    p_.inv_inertia[i] = 2.0 / (m * r * r);
    max_radius_ = std::max(max_radius_, r);
  }
}

void Engine::SetShearRate(double shear_rate) {
  config_.shear_rate = shear_rate;
  box_.shear_rate = shear_rate;
  config_.barostat_law.shear_rate = shear_rate;
}

void Engine::Refresh() {
  Rebuild();
  ForcesDispatch();
}

void Engine::SetupWorkspaces() {
  const int T = std::max(1, config_.threads);
  chunks_.resize(T);
  u2max_.assign(6 * T, 0.0);
  kin_.assign(T, 0.0);
  const int n = p_.size();
  for (int c = 0; c < T; ++c) {
    Chunk& ch = chunks_[c];
    std::tie(ch.p0, ch.p1) = Split(pairs_.size(), c, T);
    const std::size_t m = ch.p1 - ch.p0;
    for (auto* v : {&ch.fx, &ch.fy, &ch.ti, &ch.tj}) v->resize(m);
    ch.cand.resize(m);
    ch.ci.resize(m);
    ch.cj.resize(m);
    ch.foreign.resize(2 * m);
    // Pairs are sorted by i: chunk c owns the grains from its first pair's i
    // up to the next chunk's, and writes their forces directly.
    ch.own0 = c == 0 ? 0 : (ch.p0 < pairs_.size() ? pairs_.i[ch.p0] : n);
  }
  for (int c = 0; c < T; ++c) chunks_[c].own1 = c + 1 < T ? chunks_[c + 1].own0 : n;
}

template <class Law>
bool Engine::TouchingAnyImage(const Law& law, int a, int b, bool bond) const {
  for (int sy = -1; sy <= 1; ++sy) {
    const double dx = box_.Dx(p_.x[a], p_.x[b], sy), dy = box_.Dy(p_.y[a], p_.y[b], sy);
    if (law.Interacts(dx * dx + dy * dy, p_.radius[a], p_.radius[b], bond)) return true;
  }
  return false;
}

void Engine::UpdateListRange() {
  DispatchLaw([this](const auto& law) { list_range_ = law.MaxRange(max_radius_); });
}

void Engine::Rebuild() {
  const int n = p_.size();
  UpdateListRange();
  // The list reaches the law's range plus the skin (skin + 0 = skin exactly).
  const double list_skin = config_.skin + list_range_;
  // 1. Remember the histories of touching pairs (non-touching ones are zero)
  //    and the bonds that last.
  RebuildWorkspace& ws = rebuild_ws_;
  std::vector<Kept>& kept = ws.kept;
  kept.clear();
  const bool bonds = !pairs_.bond.empty();
  for (std::size_t q = 0; q < pairs_.size(); ++q) {
    const double bond = bonds ? pairs_.bond[q] : 0.0;
    if (pairs_.history[q] != 0.0 || bond != 0.0) kept.push_back({pairs_.i[q], pairs_.j[q], pairs_.history[q], bond});
  }

  // 2. Wrap every grain back into the cell.
  for (int i = 0; i < n; ++i) box_.Wrap(p_.x[i], p_.y[i], p_.vx[i]);

  // 3. Spatial sort by cell, every sort_every rebuilds; histories follow.
  if (config_.sort_every > 0 && rebuilds_ % config_.sort_every == 0) {
    const CellGrid g = MakeCellGrid(box_, 2 * max_radius_ + list_skin);
    std::vector<int>& cell = ws.cell;
    std::vector<int>& order = ws.order;  // new -> old
    std::vector<int>& new_index = ws.new_index;
    cell.resize(n);
    new_index.resize(n);
    CellIndices(g, n, p_.x.data(), p_.y.data(), cell.data());
    // Stable: the order std::stable_sort by cell gives, without its buffer.
    SortByCell(n, cell.data(), g.nx * g.ny, ws.start, ws.fill, order);
    for (int k = 0; k < n; ++k) new_index[order[k]] = k;
    auto permute = [&](auto& v, auto& copy) {
      copy.assign(v.begin(), v.end());
      for (int k = 0; k < n; ++k) v[k] = copy[order[k]];
    };
    for (auto* v : {&p_.x, &p_.y, &p_.vx, &p_.vy, &p_.omega, &p_.radius, &p_.inv_mass,
                    &p_.inv_inertia, &p_.fx, &p_.fy, &p_.torque})
      permute(*v, ws.copy);
    if (!p_.afx.empty()) {
      permute(p_.afx, ws.copy);
      permute(p_.afy, ws.copy);
    }
    permute(p_.id, ws.copy_id);
    for (auto& k : kept) {
      k.a = new_index[k.a];
      k.b = new_index[k.b];
      if (k.a > k.b) std::swap(k.a, k.b);  // the scalar history is symmetric in (i, j)
    }
  }
  std::sort(kept.begin(), kept.end(),
            [](const Kept& l, const Kept& r) { return l.a != r.a ? l.a < r.a : l.b < r.b; });

  // 4. New list.
  BuildNeighbourPairs(box_, n, p_.x.data(), p_.y.data(), p_.radius.data(), max_radius_,
                      list_skin, config_.threads, pairs_, ws.list);

  // Fixed x image of each pair until the next rebuild (positions are wrapped now).
  pairs_.xshift.resize(pairs_.size());
  pairs_.syd.resize(pairs_.size());
  for (std::size_t q = 0; q < pairs_.size(); ++q) {
    const double base = pairs_.sy[q] * box_.offset;
    const double dx = p_.x[pairs_.i[q]] - p_.x[pairs_.j[q]] - base;
    pairs_.xshift[q] = base + box_.L * std::rint(dx / box_.L);
    pairs_.syd[q] = pairs_.sy[q];
  }

  // 5. Carry the histories and bonds over (both sequences are sorted by (i, j)).
  DispatchLaw([&](const auto& law) {
    using Law = std::decay_t<decltype(law)>;
    if constexpr (Law::bonded) pairs_.bond.assign(pairs_.size(), 0.0);
    else pairs_.bond.clear();
    std::size_t q = 0;
    for (const Kept& k : kept) {
      while (q < pairs_.size() &&
             (pairs_.i[q] < k.a || (pairs_.i[q] == k.a && pairs_.j[q] < k.b)))
        ++q;
      if (q < pairs_.size() && pairs_.i[q] == k.a && pairs_.j[q] == k.b) {
        pairs_.history[q] = k.s;
        if constexpr (Law::bonded) pairs_.bond[q] = k.bond;
      } else if (TouchingAnyImage(law, k.a, k.b, k.bond != 0.0))
        ++lost_histories_;  // a contact left out of the list: a bug
      // else the pair separated since its last force: its history ends anyway
      // (a skin smaller than one step's motion leaves such pairs out)
    }
  });

  x0_ = p_.x;
  y0_ = p_.y;
  h0_ = box_.h;
  offset_since_ = 0;
  ++rebuilds_;
  SetupWorkspaces();
}

template <class F>
void Engine::DispatchLaw(F&& f) const {
  using namespace contact;
  const HookeNormal normal{config_.k_n};
  const auto damping = RestitutionDamping::Make(config_.restitution, config_.k_n);
  const bool friction = config_.friction > 0 && config_.k_t > 0;
  const bool total = config_.coulomb_base == CoulombBase::kTotal;
  // The one runtime -> template dispatch, outside the force loop: the
  // adhesion row from the table (contact/adhesion_table.hpp), NoAdhesion when
  // it vanishes (f0 = 0), then the friction variant; without adhesion both
  // Coulomb bases are the same force, so only one is instantiated.
  VisitAdhesion(config_.adhesion_law, AdhesionParameters{config_.f0, config_.adhesion_range},
                config_.force_adhesion_kernel, [&]<class Ad>(const Ad& ad) {
                  using Law = ContactLaw<HookeNormal, RestitutionDamping, CoulombFriction, Ad>;
                  using LawTotal = ContactLaw<HookeNormal, RestitutionDamping, CoulombFrictionTotal, Ad>;
                  if (!friction) {
                    f(ContactLaw<HookeNormal, RestitutionDamping, NoFriction, Ad>{normal, damping, {}, ad});
                  } else if constexpr (Ad::enabled) {
                    if (total)
                      f(LawTotal{normal, damping, CoulombFrictionTotal::Make(config_.k_t, config_.friction), ad});
                    else
                      f(Law{normal, damping, CoulombFriction::Make(config_.k_t, config_.friction), ad});
                  } else {
                    f(Law{normal, damping, CoulombFriction::Make(config_.k_t, config_.friction), ad});
                  }
                });
}

void Engine::ForcesDispatch() {
  DispatchLaw([this](const auto& law) { ComputeForces(law); });
  if (!ext_fx_.empty()) {
    for (int i = 0; i < p_.size(); ++i) {
      p_.fx[i] += ext_fx_[p_.id[i]];
      p_.fy[i] += ext_fy_[p_.id[i]];
    }
  }
}

void Engine::SetExternalForces(std::vector<double> fx, std::vector<double> fy) {
  if (!fx.empty() && (static_cast<int>(fx.size()) != p_.size() || fy.size() != fx.size()))
    throw std::invalid_argument("Engine::SetExternalForces: need one force per grain");
  ext_fx_ = std::move(fx);
  ext_fy_ = std::move(fy);
}

namespace {

// What the force passes read: grains and neighbour pairs, and the cell's
// shift of the pairs across the Lees-Edwards boundary. Each pass copies the
// pointers into __restrict locals (GCC trusts those, not struct members),
// and is inlined into the chunk loop, so the code is that of one function.
struct PairOperands {
  const double *x, *y, *vx, *vy, *w, *r, *im;
  const std::int32_t *pi, *pj;
  const double *xshift, *syd;
  double* hist;
  double* bond;  // a bonded law's bonds (else null)
  double drift, hbox, vjump, dt;
};

// Per touching pair: the two grains, the force on i, the torques on i and j.
struct PairForces {
  std::int32_t *ci, *cj;
  double *fx, *fy, *ti, *tj;
};

// Pass 1: indices of the touching pairs of [p0, p1), branch-free, and
// nothing else (few live values: no spills); histories of separated pairs
// reset. Returns how many touch.
template <class Law>
[[gnu::always_inline]] inline int TouchingPairs(const PairOperands& o, const Law& law, std::size_t p0, std::size_t p1,
                                                std::int32_t* __restrict cand) {
  const double* __restrict x = o.x;
  const double* __restrict y = o.y;
  const double* __restrict r = o.r;
  const std::int32_t* __restrict pi = o.pi;
  const std::int32_t* __restrict pj = o.pj;
  const double* __restrict pxs = o.xshift;
  const double* __restrict psyd = o.syd;
  double* __restrict hist = o.hist;
  const double drift = o.drift, hbox = o.hbox;
  int nc = 0;
  for (std::size_t q = p0; q < p1; ++q) {
    const int i = pi[q], j = pj[q];
    const double sy = psyd[q];
    const double dx = x[i] - x[j] - pxs[q] - sy * drift;
    const double dy = y[i] - y[j] - sy * hbox;
    bool touch;
    if constexpr (Law::bonded) {
      // The bond forms on touching and lasts while the pair is within reach.
      touch = law.Interacts(dx * dx + dy * dy, r[i], r[j], o.bond[q] != 0.0);
      o.bond[q] = static_cast<double>(touch);
    } else {
      touch = law.Interacts(dx * dx + dy * dy, r[i], r[j]);
    }
    hist[q] *= static_cast<double>(touch);
    cand[nc] = static_cast<std::int32_t>(q);
    nc += touch;
  }
  return nc;
}

// Pass 2: contact forces of the touching pairs, a pure map over gathered
// operands (vectorised; each pair appears once, so the history scatter has
// no conflicts). Adds to syy (sum of fy dy) and raises max_delta.
template <class Law>
[[gnu::always_inline]] inline void TouchingForces(const PairOperands& o, const Law& law,
                                                  const std::int32_t* __restrict cand, int nc, const PairForces& out,
                                                  double& syy_out, double& max_delta_out) {
  const double* __restrict x = o.x;
  const double* __restrict y = o.y;
  const double* __restrict vx = o.vx;
  const double* __restrict vy = o.vy;
  const double* __restrict w = o.w;
  const double* __restrict r = o.r;
  const double* __restrict im = o.im;
  const std::int32_t* __restrict pi = o.pi;
  const std::int32_t* __restrict pj = o.pj;
  const double* __restrict pxs = o.xshift;
  const double* __restrict psyd = o.syd;
  double* __restrict hist = o.hist;
  std::int32_t* __restrict ci = out.ci;
  std::int32_t* __restrict cj = out.cj;
  double* __restrict cfx = out.fx;
  double* __restrict cfy = out.fy;
  double* __restrict cti = out.ti;
  double* __restrict ctj = out.tj;
  const double drift = o.drift, hbox = o.hbox, vjump = o.vjump, dt = o.dt;
  double syy = 0, maxd = 0;
#pragma omp simd reduction(+ : syy) reduction(max : maxd)
  for (int k = 0; k < nc; ++k) {
    const int q = cand[k];
    const int i = pi[q], j = pj[q];
    const double sy = psyd[q];
    const double dx = x[i] - x[j] - pxs[q] - sy * drift;
    const double dy = y[i] - y[j] - sy * hbox;
    const double dist = std::sqrt(dx * dx + dy * dy);
    const double inv = 1.0 / dist;
    const double nx = dx * inv, ny = dy * inv;
    const double delta = r[i] + r[j] - dist;
    const double ai = r[i] - 0.5 * delta, aj = r[j] - 0.5 * delta;
    const double dvx = vx[i] - vx[j] - sy * vjump;
    const double dvy = vy[i] - vy[j];
    const double vn = dvx * nx + dvy * ny;
    const double vt = -dvx * ny + dvy * nx - ai * w[i] - aj * w[j];
    const double meff = 1.0 / (im[i] + im[j]);
    const auto f = law.Evaluate({delta, r[i], r[j], nx, ny, vn, vt, meff}, hist[q], dt);
    hist[q] = f.s;
    const double fx = f.fn * nx - f.ft * ny;
    const double fy = f.fn * ny + f.ft * nx;
    ci[k] = i;
    cj[k] = j;
    cfx[k] = fx;
    cfy[k] = fy;
    cti[k] = -ai * f.ft;
    ctj[k] = -aj * f.ft;
    syy += fy * dy;
    maxd = std::max(maxd, delta);
  }
  syy_out = syy;
  max_delta_out = maxd;
}

}  // namespace

// Pass 3: forces on the chunk's own grains [o0, o1) directly (no atomics,
// no per-thread copies of the force arrays); the few on other chunks'
// grains (chunk edges, Lees-Edwards neighbours) are queued in ch.foreign.
void Engine::AddOwnForces(Chunk& ch, int nc, double* __restrict bx, double* __restrict by, double* __restrict bt) {
  const int o0 = ch.own0, o1 = ch.own1;
  const std::int32_t* __restrict ci = ch.ci.data();
  const std::int32_t* __restrict cj = ch.cj.data();
  const double* __restrict cfx = ch.fx.data();
  const double* __restrict cfy = ch.fy.data();
  const double* __restrict cti = ch.ti.data();
  const double* __restrict ctj = ch.tj.data();
  Chunk::Foreign* __restrict fl = ch.foreign.data();
  int nf = 0;
  for (int k = 0; k < nc; ++k) {
    const int i = ci[k], j = cj[k];
    if (i >= o0 && i < o1) {
      bx[i] += cfx[k]; by[i] += cfy[k]; bt[i] += cti[k];
    } else {
      fl[nf++] = {i, cfx[k], cfy[k], cti[k]};
    }
    if (j >= o0 && j < o1) {
      bx[j] -= cfx[k]; by[j] -= cfy[k]; bt[j] += ctj[k];
    } else {
      fl[nf++] = {j, -cfx[k], -cfy[k], ctj[k]};
    }
  }
  ch.nforeign = nf;
}

// The queued forces in a fixed order (results depend only on the thread
// count), and the chunks' sums: the contact stress and the largest overlap.
void Engine::AddForeignForcesAndSums() {
  double* __restrict bx = p_.fx.data();
  double* __restrict by = p_.fy.data();
  double* __restrict bt = p_.torque.data();
  for (const Chunk& ch : chunks_) {
    for (int k = 0; k < ch.nforeign; ++k) {
      const auto& e = ch.foreign[k];
      bx[e.i] += e.fx; by[e.i] += e.fy; bt[e.i] += e.t;
    }
  }
  double syy = 0, maxd = 0;
  for (const Chunk& ch : chunks_) {
    syy += ch.syy;
    maxd = std::max(maxd, ch.max_delta);
  }
  syy_contact_ = syy / (box_.L * box_.h);
  max_overlap_ = maxd;
}

// Contact forces in three passes per chunk of pairs, one chunk per thread:
// which pairs touch, their forces, and the forces added to the grains.
template <class Law>
void Engine::ComputeForces(const Law& law_ref) {
  const Law law = law_ref;  // local copy: no aliasing with the output arrays
  const int T = static_cast<int>(chunks_.size());
  const PairOperands o{p_.x.data(),     p_.y.data(),     p_.vx.data(),     p_.vy.data(),   p_.omega.data(),
                       p_.radius.data(), p_.inv_mass.data(), pairs_.i.data(), pairs_.j.data(),
                       pairs_.xshift.data(), pairs_.syd.data(), pairs_.history.data(),
                       Law::bonded ? pairs_.bond.data() : nullptr, offset_since_, box_.h, box_.shear_rate * box_.h, config_.dt};
  double* __restrict bx = p_.fx.data();
  double* __restrict by = p_.fy.data();
  double* __restrict bt = p_.torque.data();

#pragma omp parallel for num_threads(T) schedule(static, 1)
  for (int c = 0; c < T; ++c) {
    Chunk& ch = chunks_[c];
    std::fill(bx + ch.own0, bx + ch.own1, 0.0);
    std::fill(by + ch.own0, by + ch.own1, 0.0);
    std::fill(bt + ch.own0, bt + ch.own1, 0.0);
    const int nc = TouchingPairs(o, law, ch.p0, ch.p1, ch.cand.data());
    TouchingForces(o, law, ch.cand.data(), nc,
                   {ch.ci.data(), ch.cj.data(), ch.fx.data(), ch.fy.data(), ch.ti.data(), ch.tj.data()}, ch.syy,
                   ch.max_delta);
    AddOwnForces(ch, nc, bx, by, bt);
  }
  AddForeignForcesAndSums();
}

// One velocity-Verlet step under the barostat, in its named stages:
// plan the cell's change, kick and drift, move the cell, rebuild the list
// when a pair could have come into contact unseen, forces, kick again.
void Engine::Step() {
  const StepPlan plan = PlanStep();
  const Displacements u = KickDrift(plan);
  AdvanceCell(plan, u);
  RebuildIfNeeded(plan, u);
  ForcesDispatch();
  CheckOverlap();
  SecondKick(plan);
}

// The barostat's height rate, and the cell's stretch and shear over the step.
Engine::StepPlan Engine::PlanStep() const {
  StepPlan p;
  p.dt = config_.dt;
  p.hdt = 0.5 * p.dt;
  const double rate = config_.barostat ? config_.barostat_law.Rate(barostat_syy()) : config_.fixed_height_rate;
  p.s = std::exp(rate * p.dt);
  p.doff = box_.shear_rate * box_.h * p.dt;
  p.stretch_kick = box_.shear_rate * (p.s - 1);
  p.half_h = 0.5 * box_.h;
  // Affine map since the rebuild: x' = x + a y, y' = sfac y.
  p.a = (offset_since_ + p.doff) / h0_;
  p.sfac = box_.h * p.s / h0_;
  return p;
}

namespace {

struct KickDriftStep {
  double dt, hdt, s, stretch_kick, half_h, a, sfac, yc;
};

// One chunk of KickDrift. Its own function so that the arrays are restrict
// parameters and the loop vectorizes (inside the parallel region GCC saw them
// through the region's shared struct and did not). Every grain's update is
// elementwise, and max/min are exact in any order, so trajectories are
// bit-identical; only the NaN check's sum is reassociated.
void KickDriftChunk(const KickDriftStep& k, std::size_t i0, std::size_t i1, double* __restrict x,
                    double* __restrict y, double* __restrict vx, double* __restrict vy, double* __restrict w,
                    const double* __restrict fx, const double* __restrict fy, const double* __restrict tq,
                    const double* __restrict im, const double* __restrict iI, const double* __restrict x0,
                    const double* __restrict y0, double* out) {
  const double dt = k.dt, hdt = k.hdt, s = k.s, stretch_kick = k.stretch_kick, half_h = k.half_h;
  const double a = k.a, sfac = k.sfac, yc = k.yc;
  double m = 0, sum = 0;
  double uxlo = 1e300, uxhi = -1e300, uylo = 1e300, uyhi = -1e300;
#pragma omp simd reduction(max : m, uxhi, uyhi) reduction(min : uxlo, uylo) reduction(+ : sum)
  for (std::size_t i = i0; i < i1; ++i) {
    vx[i] += hdt * fx[i] * im[i];
    vy[i] += hdt * fy[i] * im[i];
    w[i] += hdt * tq[i] * iI[i];
    x[i] += vx[i] * dt;
    // The height change stretches y by s and the mean flow with it: vx
    // keeps its peculiar part vx - gammadot (y - h/2) (the flow is zero at
    // mid-height, as the preparation sets it). Without this a grain's
    // velocity relative to the flow depended on whether it had been wrapped
    // across y = 0 (the image jump gammadot h follows h), so a run that
    // rebuilds every step left the lazy one at the first crossing.
    const double yt = y[i] + vy[i] * dt;
    y[i] = yt * s;
    vx[i] += stretch_kick * (yt - half_h);
    const double ux = x[i] - x0[i] - a * (y0[i] - yc);
    const double uy = y[i] - sfac * y0[i];
    const double u2 = ux * ux + uy * uy;
    m = std::max(m, u2);
    sum += u2;
    uxlo = std::min(uxlo, ux);
    uxhi = std::max(uxhi, ux);
    uylo = std::min(uylo, uy);
    uyhi = std::max(uyhi, uy);
  }
  out[0] = m; out[1] = sum; out[2] = uxlo; out[3] = uxhi; out[4] = uylo; out[5] = uyhi;
}

// One chunk of SecondKick, for the same reason; returns sum m vy^2. The kicks
// vectorize; the kinetic sum stays a second, in-order pass (the barostat reads
// it, so its rounding must not change).
double SecondKickChunk(std::size_t i0, std::size_t i1, double hdt, double cf, double* __restrict vx,
                       double* __restrict vy, double* __restrict w, const double* __restrict fx,
                       const double* __restrict fy, const double* __restrict tq, const double* __restrict im,
                       const double* __restrict iI, double* __restrict afx, double* __restrict afy) {
  // The filter rides on the kick's F/m; the kick keeps the unfiltered
  // loop's rounding: trajectories are bit-identical with the filter on or off.
  if (afx != nullptr) {
    for (std::size_t i = i0; i < i1; ++i) {
      vx[i] += hdt * fx[i] * im[i];
      vy[i] += hdt * fy[i] * im[i];
      w[i] += hdt * tq[i] * iI[i];
      afx[i] += cf * (fx[i] * im[i] - afx[i]);
      afy[i] += cf * (fy[i] * im[i] - afy[i]);
    }
  } else {
    for (std::size_t i = i0; i < i1; ++i) {
      vx[i] += hdt * fx[i] * im[i];
      vy[i] += hdt * fy[i] * im[i];
      w[i] += hdt * tq[i] * iI[i];
    }
  }
  double k = 0;
  for (std::size_t i = i0; i < i1; ++i) k += vy[i] * vy[i] / im[i];
  return k;
}

}  // namespace

// Half kick, drift and the height's stretch, fused in one pass; returns the
// non-affine displacements since the rebuild (max, sum and ranges).
Engine::Displacements Engine::KickDrift(const StepPlan& plan) {
  const int n = p_.size();
  const int T = static_cast<int>(chunks_.size());
  const double dt = plan.dt, hdt = plan.hdt, s = plan.s, stretch_kick = plan.stretch_kick, half_h = plan.half_h;
  const double a = plan.a, sfac = plan.sfac;
  double* __restrict x = p_.x.data();
  double* __restrict y = p_.y.data();
  double* __restrict vx = p_.vx.data();
  double* __restrict vy = p_.vy.data();
  double* __restrict w = p_.omega.data();
  const double* __restrict fx = p_.fx.data();
  const double* __restrict fy = p_.fy.data();
  const double* __restrict tq = p_.torque.data();
  const double* __restrict im = p_.inv_mass.data();
  const double* __restrict iI = p_.inv_inertia.data();
  const double* __restrict x0 = x0_.data();
  const double* __restrict y0 = y0_.data();

  // Per chunk: max |u|^2, sum |u|^2 (NaN check) and the ranges of u_x, u_y.
  std::vector<double>& part = u2max_;
  const double yc = 0.5 * h0_;  // shear reference at mid-height, where the mean flow is ~0
  const KickDriftStep k{dt, hdt, s, stretch_kick, half_h, a, sfac, yc};
#pragma omp parallel for num_threads(T) schedule(static, 1)
  for (int c = 0; c < T; ++c) {
    const auto [i0, i1] = Split(n, c, T);
    KickDriftChunk(k, i0, i1, x, y, vx, vy, w, fx, fy, tq, im, iI, x0, y0, &part[6 * c]);
  }
  Displacements u;
  for (int c = 0; c < T; ++c) {
    const double* in = &part[6 * c];
    u.max2 = std::max(u.max2, in[0]);
    u.sum2 += in[1];
    u.xlo = std::min(u.xlo, in[2]);
    u.xhi = std::max(u.xhi, in[3]);
    u.ylo = std::min(u.ylo, in[4]);
    u.yhi = std::max(u.yhi, in[5]);
  }
  return u;
}

// The Lees-Edwards offset, the height, the clock; a NaN anywhere stops the run.
void Engine::AdvanceCell(const StepPlan& plan, const Displacements& u) {
  box_.AdvanceOffset(plan.dt);
  offset_since_ += plan.doff;
  box_.h *= plan.s;
  strain_ += box_.shear_rate * plan.dt;
  time_ += plan.dt;
  ++steps_;
  if (!std::isfinite(u.sum2) || !std::isfinite(box_.h)) {
    std::ostringstream out;
    out << "flow blew up at step " << steps_ << " (time " << time_
        << "): a grain position or the cell height is not finite (NaN)";
    throw SimulationError(out.str());
  }
  umax2_ = u.max2;
}

// Non-affine displacements u_i = r_i - A r_i(rebuild) change any pair's
// separation by at most min(2 u_max, range of u) (translation invariant);
// the affine part changes a listed pair's separation by at most
// (|a| + |sfac - 1|) times its listed length. A pair listed at distance
// < r_i + r_j + range + skin cannot come into the law's range r_i + r_j + range
// unnoticed while the sum < skin (range 0 for a law acting only in contact).
void Engine::RebuildIfNeeded(const StepPlan& plan, const Displacements& u) {
  const double relative = std::min(2 * std::sqrt(u.max2), std::hypot(u.xhi - u.xlo, u.yhi - u.ylo));
  const double drift = (std::abs(plan.a) + std::abs(plan.sfac - 1)) * (2 * max_radius_ + (config_.skin + list_range_));
  if (relative + drift >= config_.skin) Rebuild();
}

void Engine::CheckOverlap() const {
  if (max_overlap_ <= config_.max_overlap) return;
  std::ostringstream out;
  out << "flow blew up at step " << steps_ << " (time " << time_ << "): overlap " << max_overlap_
      << " exceeds max_overlap " << config_.max_overlap << " (time step too large or grains too soft)";
  throw SimulationError(out.str());
}

// The second half kick, the acceleration filter riding on it, and the
// kinetic part of syy the barostat reads next step.
void Engine::SecondKick(const StepPlan& plan) {
  const int n = p_.size();
  const int T = static_cast<int>(chunks_.size());
  const double dt = plan.dt, hdt = plan.hdt;
  double* __restrict vx = p_.vx.data();
  double* __restrict vy = p_.vy.data();
  double* __restrict w = p_.omega.data();
  const double* __restrict fx = p_.fx.data();
  const double* __restrict fy = p_.fy.data();
  const double* __restrict tq = p_.torque.data();
  const double* __restrict im = p_.inv_mass.data();
  const double* __restrict iI = p_.inv_inertia.data();
  std::vector<double>& kin = kin_;
  // The acceleration filter (EngineConfig::accel_filter_time) rides on the
  // second half kick, which already holds F/m; without it the loop is unchanged.
  const bool filter = !p_.afx.empty();
  const double cf = filter ? -std::expm1(-dt / config_.accel_filter_time) : 0.0;
  double* __restrict afx = p_.afx.data();
  double* __restrict afy = p_.afy.data();
#pragma omp parallel for num_threads(T) schedule(static, 1)
  for (int c = 0; c < T; ++c) {
    const auto [i0, i1] = Split(n, c, T);
    kin[c] = SecondKickChunk(i0, i1, hdt, cf, vx, vy, w, fx, fy, tq, im, iI, filter ? afx : nullptr,
                             filter ? afy : nullptr);
  }
  double k = 0;
  for (int c = 0; c < T; ++c) k += kin[c];
  syy_kinetic_ = k / (box_.L * box_.h);
}

template <class Law>
void Engine::ContactsImpl(const Law& law, ContactSnapshot& out) const {
  const LeesEdwardsBox& box = box_;
  for (std::size_t q = 0; q < pairs_.size(); ++q) {
    const int i = pairs_.i[q], j = pairs_.j[q], sy = pairs_.sy[q];
    const double dx = box.Dx(p_.x[i], p_.x[j], sy);
    const double dy = box.Dy(p_.y[i], p_.y[j], sy);
    const double rr = p_.radius[i] + p_.radius[j];
    const bool bond = Law::bonded && pairs_.bond[q] != 0.0;
    if (!law.Interacts(dx * dx + dy * dy, p_.radius[i], p_.radius[j], bond)) continue;
    const double dist = std::sqrt(dx * dx + dy * dy);
    const double nx = dx / dist, ny = dy / dist;
    const double delta = rr - dist;
    const double ai = p_.radius[i] - 0.5 * delta, aj = p_.radius[j] - 0.5 * delta;
    const double dvx = box.Dvx(p_.vx[i], p_.vx[j], sy);
    const double dvy = p_.vy[i] - p_.vy[j];
    const double vn = dvx * nx + dvy * ny;
    const double vt = -dvx * ny + dvy * nx - ai * p_.omega[i] - aj * p_.omega[j];
    const double meff = 1.0 / (p_.inv_mass[i] + p_.inv_mass[j]);
    // History as stored after the last step: zero elongation increment here.
    const auto f = law.Evaluate({delta, p_.radius[i], p_.radius[j], nx, ny, vn, vt, meff}, pairs_.history[q], 0.0);
    out.i.push_back(i);
    out.j.push_back(j);
    out.dx.push_back(dx);
    out.dy.push_back(dy);
    out.fx.push_back(f.fn * nx - f.ft * ny);
    out.fy.push_back(f.fn * ny + f.ft * nx);
    out.ai.push_back(ai);
    out.aj.push_back(aj);
    out.delta.push_back(delta);
    out.fn.push_back(f.fn);
    out.ft.push_back(f.ft);
  }
}

ContactSnapshot Engine::Contacts() const {
  ContactSnapshot out;
  Contacts(out);
  return out;
}

void Engine::Contacts(ContactSnapshot& out) const {
  out.clear();
  DispatchLaw([&](const auto& law) { ContactsImpl(law, out); });
}

EngineState Engine::State() const {
  EngineState st;
  st.particles = p_;
  st.particles.inv_mass.clear();
  st.particles.inv_inertia.clear();
  st.pairs = pairs_;
  st.pairs.syd.clear();
  st.x0 = x0_;
  st.y0 = y0_;
  st.box = box_;
  st.h0 = h0_;
  st.offset_since = offset_since_;
  st.strain = strain_;
  st.time = time_;
  st.steps = steps_;
  st.rebuilds = rebuilds_;
  st.lost_histories = lost_histories_;
  st.syy_contact = syy_contact_;
  st.syy_kinetic = syy_kinetic_;
  st.max_overlap = max_overlap_;
  st.barostat = config_.barostat;
  st.fixed_height_rate = config_.fixed_height_rate;
  return st;
}

void Engine::Restore(const EngineConfig& config, EngineState st) {
  config_ = config;
  if (config_.threads < 1) config_.threads = 1;
  ParticleArrays& p = st.particles;
  const std::size_t n = p.x.size();
  for (auto* v : {&p.y, &p.vx, &p.vy, &p.omega, &p.radius, &p.fx, &p.fy, &p.torque})
    if (v->size() != n) throw std::runtime_error("checkpoint: particle arrays differ in length");
  if (p.id.size() != n) throw std::runtime_error("checkpoint: id array has the wrong length");
  std::vector<double> afx = std::move(p.afx), afy = std::move(p.afy);
  p.afx.clear();
  p.afy.clear();
  p_ = std::move(p);
  InitMasses();
  UpdateListRange();
  pairs_ = std::move(st.pairs);
  pairs_.syd.assign(pairs_.sy.begin(), pairs_.sy.end());
  x0_ = std::move(st.x0);
  y0_ = std::move(st.y0);
  const std::size_t m = pairs_.i.size();
  if (pairs_.j.size() != m || pairs_.sy.size() != m || pairs_.history.size() != m || pairs_.xshift.size() != m)
    throw std::runtime_error("checkpoint: contact-pair arrays differ in length");
  DispatchLaw([&](const auto& law) {
    if constexpr (std::decay_t<decltype(law)>::bonded) {
      if (pairs_.bond.empty()) pairs_.bond.assign(m, 0.0);  // a state saved without bonds: none formed yet
      if (pairs_.bond.size() != m) throw std::runtime_error("checkpoint: contact-pair bonds have the wrong length");
    } else {
      pairs_.bond.clear();
    }
  });
  for (std::size_t k = 0; k < m; ++k) {
    if (pairs_.i[k] < 0 || pairs_.j[k] < 0 || static_cast<std::size_t>(pairs_.i[k]) >= n ||
        static_cast<std::size_t>(pairs_.j[k]) >= n)
      throw std::runtime_error("checkpoint: contact pair " + std::to_string(k) + " names a grain outside 0.." +
                               std::to_string(n ? n - 1 : 0));
    if (pairs_.sy[k] < -1 || pairs_.sy[k] > 1)
      throw std::runtime_error("checkpoint: contact pair " + std::to_string(k) + " has an image shift other than -1, 0, 1");
  }
  if (x0_.size() != n || y0_.size() != n) throw std::runtime_error("checkpoint: reference positions have the wrong length");
  for (std::size_t i = 0; i < n; ++i) {
    if (!(p_.radius[i] > 0) || !std::isfinite(p_.x[i]) || !std::isfinite(p_.y[i]))
      throw std::runtime_error("checkpoint: grain " + std::to_string(i) + " has a non-finite position or radius <= 0");
    if (p_.id[i] < 0 || static_cast<std::size_t>(p_.id[i]) >= n)
      throw std::runtime_error("checkpoint: grain " + std::to_string(i) + " has an id outside 0.." + std::to_string(n - 1));
  }
  box_.L = st.box.L;
  box_.h = st.box.h;
  box_.offset = st.box.offset;
  if (!(box_.L > 0 && box_.h > 0 && std::isfinite(box_.L) && std::isfinite(box_.h) && std::isfinite(box_.offset)))
    throw std::runtime_error("checkpoint: the cell (L, h, offset) is not finite and positive");
  SetShearRate(st.box.shear_rate);
  h0_ = st.h0;
  offset_since_ = st.offset_since;
  strain_ = st.strain;
  time_ = st.time;
  steps_ = st.steps;
  rebuilds_ = st.rebuilds;
  lost_histories_ = st.lost_histories;
  syy_contact_ = st.syy_contact;
  syy_kinetic_ = st.syy_kinetic;
  max_overlap_ = st.max_overlap;
  config_.barostat = st.barostat;
  config_.fixed_height_rate = st.fixed_height_rate;
  SetupWorkspaces();
  // The filter's state, when the state has it and this run wants it (one
  // saved without the filter starts it from F/m).
  ResetAccelFilter();
  if (config_.accel_filter_time > 0 && !afx.empty() && !afy.empty()) {
    if (afx.size() != n || afy.size() != n) throw std::runtime_error("checkpoint: filtered accelerations have the wrong length");
    p_.afx = std::move(afx);
    p_.afy = std::move(afy);
  }
}

}  // namespace granrheo::dem
