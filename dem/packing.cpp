#include "dem/packing.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace granrheo::dem {

Packing RandomLoosePacking(const PackingOptions& o, std::mt19937_64& rng) {
  const int n = o.grains;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<double> radius(n);
  double area = 0;
  for (int i = 0; i < n; ++i) {
    const double u = o.stratified_sizes ? (i + unit(rng)) / n : unit(rng);
    const double d = (1 - o.polydispersity) + 2 * o.polydispersity * u;
    radius[i] = 0.5 * d;
    area += std::numbers::pi * radius[i] * radius[i];
  }
  // Place the large grains first: RSA jams much later that way.
  std::sort(radius.begin(), radius.end(), std::greater<>());
  Packing out;
  out.L = std::sqrt(area / (o.solid_fraction * o.aspect));
  out.h = o.aspect * out.L;
  const double dmax = 2 * radius.front();
  const int nx = std::max(1, static_cast<int>(out.L / dmax));
  const int ny = std::max(1, static_cast<int>(out.h / dmax));
  const double wx = out.L / nx, wy = out.h / ny;
  std::vector<std::vector<int>> cells(static_cast<std::size_t>(nx) * ny);
  ParticleArrays& p = out.particles;
  p.Resize(n);
  for (int i = 0; i < n; ++i) {
    bool placed = false;
    for (int attempt = 0; attempt < o.max_attempts_per_grain && !placed; ++attempt) {
      const double x = unit(rng) * out.L, y = unit(rng) * out.h;
      const int cx = std::min(nx - 1, static_cast<int>(x / wx));
      const int cy = std::min(ny - 1, static_cast<int>(y / wy));
      bool ok = true;
      for (int dy = -1; dy <= 1 && ok; ++dy)
        for (int dx = -1; dx <= 1 && ok; ++dx) {
          const int ux = ((cx + dx) % nx + nx) % nx, uy = ((cy + dy) % ny + ny) % ny;
          for (int j : cells[static_cast<std::size_t>(uy) * nx + ux]) {
            double rx = x - p.x[j], ry = y - p.y[j];
            rx -= out.L * std::rint(rx / out.L);
            ry -= out.h * std::rint(ry / out.h);
            const double rr = radius[i] + p.radius[j];
            if (rx * rx + ry * ry < rr * rr) { ok = false; break; }
          }
        }
      if (!ok) continue;
      p.x[i] = x;
      p.y[i] = y;
      p.radius[i] = radius[i];
      cells[static_cast<std::size_t>(cy) * nx + cx].push_back(i);
      placed = true;
    }
    if (!placed) {
      std::ostringstream msg;
      msg << "random loose packing: could not place grain " << i << " of " << n
          << " at solid fraction " << o.solid_fraction;
      throw std::runtime_error(msg.str());
    }
  }
  return out;
}

}  // namespace granrheo::dem
