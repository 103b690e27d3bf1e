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

}  // namespace

Sample ObserveEngine(const Engine& engine, const ObserveOptions& opt) {
  Sample s;
  const auto& p = engine.particles();
  const auto& box = engine.box();
  const int n = p.size();
  const double area = box.L * box.h;
  const double gd = box.shear_rate;
  s.strain = engine.strain();
  s.time = engine.time();
  s.height = box.h;
  s.width = box.L;

  // Kinetic part, velocity relative to the mean flow gammadot*(y - h/2).
  // Positions may be unwrapped in y; the linear profile makes v' image-invariant.
  double kxx = 0, kyy = 0, kxy = 0, ekin = 0, grain_area = 0;
  for (int i = 0; i < n; ++i) {
    const double m = 1.0 / p.inv_mass[i];
    const double ux = p.vx[i] - gd * (p.y[i] - 0.5 * box.h);
    const double uy = p.vy[i];
    kxx += m * ux * ux;
    kyy += m * uy * uy;
    kxy += m * ux * uy;
    ekin += 0.5 * m * (ux * ux + uy * uy) + 0.5 * p.omega[i] * p.omega[i] / p.inv_inertia[i];
    grain_area += std::numbers::pi * p.radius[i] * p.radius[i];
  }

  // Contact part over contact ends: end i gets (f, l_i = -a_i n), end j gets
  // (-f, l_j = +a_j n), n = (r_i - r_j)/|r_i - r_j|.
  const ContactSnapshot c = engine.Contacts();
  const std::size_t nc = c.size();
  double fxlx = 0, fyly = 0, fxly = 0, fylx = 0, max_delta = 0;
  double sum_f = 0, sum_l = 0, sum_ff = 0, sum_ll = 0, sum_fl = 0;
  double sum_bb = 0;  // centre-to-centre branch b = r_i - r_j, once per contact
  for (std::size_t k = 0; k < nc; ++k) {
    sum_bb += c.dx[k] * c.dx[k];
    const double dist = std::sqrt(c.dx[k] * c.dx[k] + c.dy[k] * c.dy[k]);
    const double nx = c.dx[k] / dist, ny = c.dy[k] / dist;
    const double ends_l[2][2] = {{-c.ai[k] * nx, -c.ai[k] * ny}, {c.aj[k] * nx, c.aj[k] * ny}};
    const double ends_f[2][2] = {{c.fx[k], c.fy[k]}, {-c.fx[k], -c.fy[k]}};
    for (int e = 0; e < 2; ++e) {
      const double fx = ends_f[e][0], fy = ends_f[e][1];
      const double lx = ends_l[e][0], ly = ends_l[e][1];
      fxlx += fx * lx;
      fyly += fy * ly;
      fxly += fx * ly;
      fylx += fy * lx;
      sum_f += fy;
      sum_l += lx;
      sum_ff += fy * fy;
      sum_ll += lx * lx;
      sum_fl += fy * lx;
    }
    max_delta = std::max(max_delta, c.delta[k]);
  }
  s.sxx = (-fxlx + kxx) / area;
  s.syy = (-fyly + kyy) / area;
  s.sxy = (fxly - kxy) / area;
  s.syx = (fylx - kxy) / area;
  s.syy_contact = -fyly / area;
  s.sxy_contact = fxly / area;
  s.mu = s.syy != 0 ? s.sxy / s.syy : 0;
  s.phi = grain_area / area;
  s.Z = n > 0 ? 2.0 * nc / n : 0;
  s.nc = 2.0 * nc / area;
  if (nc > 0) {
    const double ends = 2.0 * nc;
    const double mf = sum_f / ends, ml = sum_l / ends;
    const double var_f = std::max(0.0, sum_ff / ends - mf * mf);
    const double var_l = std::max(0.0, sum_ll / ends - ml * ml);
    const double cov = sum_fl / ends - mf * ml;
    const double sf = std::sqrt(var_f), sl = std::sqrt(var_l);
    s.F = sf / (opt.pressure * opt.diameter);
    s.alpha_l = sl / opt.diameter;
    // std(b^x) over contacts: b and -b are the same contact seen from either
    // grain, so the mean is zero and the sd is the rms.
    s.alpha_l_cc = std::sqrt(sum_bb / nc) / opt.diameter;
    s.corr = (sf > 0 && sl > 0) ? cov / (sf * sl) : 0;
    // beta F = nc * cov(f^y, l^x) d^2... with d = 1: nc * std_l * corr * std_f / P.
    s.beta = s.nc * s.alpha_l * s.corr * opt.diameter * opt.diameter;
  }
  s.identity_residual = s.sxy_contact - s.beta * s.F * opt.pressure;
  s.max_overlap = max_delta / opt.diameter;
  s.kinetic_energy = n > 0 ? ekin / n : 0;

  // Accelerations from the total forces of the last step, and their
  // low-pass filtered counterpart when the engine keeps one.
  // t_i = d sqrt(rho/P) = I/gammadot; with d = rho = P = 1 the unit d/t_i^2 is 1.
  const double unit = opt.diameter / (opt.diameter * opt.diameter / opt.pressure);
  std::vector<double> ax(n), ay(n);
  for (int i = 0; i < n; ++i) {
    ax[i] = p.fx[i] * p.inv_mass[i];
    ay[i] = p.fy[i] * p.inv_mass[i];
  }
  const double var = PooledVariance(ax.data(), ay.data(), n);
  s.A = std::sqrt(var / 2.0) / unit;
  s.A_magnitude = std::sqrt(var) / unit;
  s.A_filtered = p.afx.empty() ? std::numeric_limits<double>::quiet_NaN()
                               : std::sqrt(PooledVariance(p.afx.data(), p.afy.data(), n) / 2.0) / unit;

  if (opt.profile_bins > 0) {
    std::vector<double> sum(opt.profile_bins, 0.0), count(opt.profile_bins, 0.0);
    for (int i = 0; i < n; ++i) {
      double x = p.x[i], y = p.y[i], vx = p.vx[i];
      box.Wrap(x, y, vx);
      int b = static_cast<int>(y / box.h * opt.profile_bins);
      b = std::clamp(b, 0, opt.profile_bins - 1);
      sum[b] += vx;
      count[b] += 1;
    }
    s.velocity_profile.resize(opt.profile_bins);
    const double scale = gd * box.h;
    for (int b = 0; b < opt.profile_bins; ++b)
      s.velocity_profile[b] = (count[b] > 0 && scale != 0) ? sum[b] / count[b] / scale : 0.0;
  }
  return s;
}

}  // namespace granrheo::dem
