#include "dem/observers.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>
#include <numbers>

namespace granrheo::dem {

namespace {

// Mean over grains of |a - <a>|^2 (both components).
double PooledVariance(const double* ax, const double* ay, int n) {
  if (n <= 0) return 0;
  double mx = 0, my = 0;
  for (int i = 0; i < n; ++i) {
    mx += ax[i];
    my += ay[i];
  }
  mx /= n;
  my /= n;
  double var = 0;
  for (int i = 0; i < n; ++i) var += (ax[i] - mx) * (ax[i] - mx) + (ay[i] - my) * (ay[i] - my);
  return var / n;
}

// Kinetic sums over grains, with the velocity relative to the mean flow
// gammadot*(y - h/2). Positions may be unwrapped in y; the linear profile
// makes v' image-invariant.
struct GrainSums {
  double kxx = 0, kyy = 0, kxy = 0, ekin = 0, grain_area = 0;
};

GrainSums SumGrains(const ParticleArrays& p, const LeesEdwardsBox& box, int n) {
  const double gd = box.shear_rate;
  GrainSums g;
  for (int i = 0; i < n; ++i) {
    const double m = 1.0 / p.inv_mass[i];
    const double ux = p.vx[i] - gd * (p.y[i] - 0.5 * box.h);
    const double uy = p.vy[i];
    g.kxx += m * ux * ux;
    g.kyy += m * uy * uy;
    g.kxy += m * ux * uy;
    g.ekin += 0.5 * m * (ux * ux + uy * uy) + 0.5 * p.omega[i] * p.omega[i] / p.inv_inertia[i];
    g.grain_area += std::numbers::pi * p.radius[i] * p.radius[i];
  }
  return g;
}

// Sums over contact ends: end i gets (f, l_i = -a_i n), end j gets
// (-f, l_j = +a_j n), n = (r_i - r_j)/|r_i - r_j|.
struct ContactSums {
  std::size_t nc = 0, touching = 0;  // interacting pairs; those in contact (delta > 0)
  double fxlx = 0, fyly = 0, fxly = 0, fylx = 0, max_delta = 0;
  double sum_f = 0, sum_l = 0, sum_ff = 0, sum_ll = 0, sum_fl = 0;
  double sum_bb = 0;  // centre-to-centre branch b = r_i - r_j, once per contact
};

ContactSums SumContacts(const ContactSnapshot& c) {
  ContactSums t;
  t.nc = c.size();
  for (std::size_t k = 0; k < t.nc; ++k) {
    t.sum_bb += c.dx[k] * c.dx[k];
    const double dist = std::sqrt(c.dx[k] * c.dx[k] + c.dy[k] * c.dy[k]);
    const double nx = c.dx[k] / dist, ny = c.dy[k] / dist;
    const double ends_l[2][2] = {{-c.ai[k] * nx, -c.ai[k] * ny}, {c.aj[k] * nx, c.aj[k] * ny}};
    const double ends_f[2][2] = {{c.fx[k], c.fy[k]}, {-c.fx[k], -c.fy[k]}};
    for (int e = 0; e < 2; ++e) {
      const double fx = ends_f[e][0], fy = ends_f[e][1];
      const double lx = ends_l[e][0], ly = ends_l[e][1];
      t.fxlx += fx * lx;
      t.fyly += fy * ly;
      t.fxly += fx * ly;
      t.fylx += fy * lx;
      t.sum_f += fy;
      t.sum_l += lx;
      t.sum_ff += fy * fy;
      t.sum_ll += lx * lx;
      t.sum_fl += fy * lx;
    }
    t.max_delta = std::max(t.max_delta, c.delta[k]);
    t.touching += c.delta[k] > 0;
  }
  return t;
}

// The stress from both sums (signs: observers.hpp), mu, and
// the packing: phi, Z, contact density.
void AssembleStress(const GrainSums& g, const ContactSums& t, double area, int n, Sample* s) {
  s->sxx = (-t.fxlx + g.kxx) / area;
  s->syy = (-t.fyly + g.kyy) / area;
  s->sxy = (t.fxly - g.kxy) / area;
  s->syx = (t.fylx - g.kxy) / area;
  s->syy_contact = -t.fyly / area;
  s->sxy_contact = t.fxly / area;
  s->mu = s->syy != 0 ? s->sxy / s->syy : 0;
  s->phi = g.grain_area / area;
  s->Z = n > 0 ? 2.0 * t.nc / n : 0;
  s->Z_touching = n > 0 ? 2.0 * t.touching / n : 0;
  s->nc = 2.0 * t.nc / area;
}

// The spread of contact forces and branches, their correlation, and the
// mu = beta F identity's residual; needs s->nc and s->sxy_contact.
void ContactStatistics(const ContactSums& t, const ObserveOptions& opt, Sample* s) {
  if (t.nc > 0) {
    const double ends = 2.0 * t.nc;
    const double mf = t.sum_f / ends, ml = t.sum_l / ends;
    const double var_f = std::max(0.0, t.sum_ff / ends - mf * mf);
    const double var_l = std::max(0.0, t.sum_ll / ends - ml * ml);
    const double cov = t.sum_fl / ends - mf * ml;
    const double sf = std::sqrt(var_f), sl = std::sqrt(var_l);
    s->F = sf / (opt.pressure * opt.diameter);
    s->alpha_l = sl / opt.diameter;
    // std(b^x) over contacts: b and -b are the same contact seen from either
    // grain, so the mean is zero and the sd is the rms.
    s->alpha_l_cc = std::sqrt(t.sum_bb / t.nc) / opt.diameter;
    s->corr = (sf > 0 && sl > 0) ? cov / (sf * sl) : 0;
    // beta F = nc * cov(f^y, l^x) d^2... with d = 1: nc * std_l * corr * std_f / P.
    s->beta = s->nc * s->alpha_l * s->corr * opt.diameter * opt.diameter;
  }
  s->identity_residual = s->sxy_contact - s->beta * s->F * opt.pressure;
  s->max_overlap = t.max_delta / opt.diameter;
}

// Accelerations from the total forces of the last step, and their
// low-pass filtered counterpart when the engine keeps one.
// t_i = d sqrt(rho/P) = I/gammadot; with d = rho = P = 1 the unit d/t_i^2 is 1.
void Accelerations(const ParticleArrays& p, int n, const ObserveOptions& opt, Sample* s) {
  const double unit = opt.diameter / (opt.diameter * opt.diameter / opt.pressure);
  std::vector<double> ax(n), ay(n);
  for (int i = 0; i < n; ++i) {
    ax[i] = p.fx[i] * p.inv_mass[i];
    ay[i] = p.fy[i] * p.inv_mass[i];
  }
  const double var = PooledVariance(ax.data(), ay.data(), n);
  s->A = std::sqrt(var / 2.0) / unit;
  s->A_magnitude = std::sqrt(var) / unit;
  s->A_filtered = p.afx.empty() ? std::numeric_limits<double>::quiet_NaN()
                                : std::sqrt(PooledVariance(p.afx.data(), p.afy.data(), n) / 2.0) / unit;
}

// Mean vx in `bins` slabs of y, over gammadot h (0 for an empty slab).
std::vector<double> VelocityProfile(const ParticleArrays& p, const LeesEdwardsBox& box, int n, int bins) {
  std::vector<double> sum(bins, 0.0), count(bins, 0.0);
  for (int i = 0; i < n; ++i) {
    double x = p.x[i], y = p.y[i], vx = p.vx[i];
    box.Wrap(x, y, vx);
    int b = static_cast<int>(y / box.h * bins);
    b = std::clamp(b, 0, bins - 1);
    sum[b] += vx;
    count[b] += 1;
  }
  std::vector<double> profile(bins);
  const double scale = box.shear_rate * box.h;
  for (int b = 0; b < bins; ++b) profile[b] = (count[b] > 0 && scale != 0) ? sum[b] / count[b] / scale : 0.0;
  return profile;
}

}  // namespace

// Grain sums, contact sums, then the Sample's fields from them, stage by stage.
Sample ObserveEngine(const Engine& engine, const ObserveOptions& opt, ContactSnapshot* scratch) {
  Sample s;
  const auto& p = engine.particles();
  const auto& box = engine.box();
  const int n = p.size();
  const double area = box.L * box.h;
  s.strain = engine.strain();
  s.time = engine.time();
  s.height = box.h;
  s.width = box.L;
  const GrainSums g = SumGrains(p, box, n);
  ContactSnapshot own;
  ContactSnapshot& contacts = scratch != nullptr ? *scratch : own;
  engine.Contacts(contacts);
  const ContactSums t = SumContacts(contacts);
  AssembleStress(g, t, area, n, &s);
  ContactStatistics(t, opt, &s);
  s.kinetic_energy = n > 0 ? g.ekin / n : 0;
  Accelerations(p, n, opt, &s);
  if (opt.profile_bins > 0) s.velocity_profile = VelocityProfile(p, box, n, opt.profile_bins);
  return s;
}

}  // namespace granrheo::dem
