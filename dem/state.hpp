#pragma once
// Structure-of-arrays particle state. `id` is the grain's original index:
// the engine re-sorts grains spatially, so tests and output follow grains by id.

#include <cstdint>
#include <vector>

namespace granrheo::dem {

struct ParticleArrays {
  std::vector<double> x, y, vx, vy, omega, radius;
  std::vector<double> inv_mass, inv_inertia;  // disk: m = rho pi r^2, I = m r^2 / 2
  std::vector<double> fx, fy, torque;         // total force/torque of the last step
  // Low-pass filtered acceleration (EngineConfig::accel_filter_time); empty when off.
  std::vector<double> afx, afy;
  std::vector<std::int32_t> id;

  int size() const { return static_cast<int>(x.size()); }
  void Resize(int n) {
    for (auto* v : {&x, &y, &vx, &vy, &omega, &radius, &inv_mass, &inv_inertia, &fx, &fy, &torque})
      v->assign(n, 0.0);
    id.resize(n);
    for (int i = 0; i < n; ++i) id[i] = i;
  }
};

}  // namespace granrheo::dem
