#pragma once
// Lees-Edwards periodic boundaries: the one place that knows how images of the
// cell are shifted. The image of a point above the cell (image index sy = +1)
// sits at (x + offset, y + h) and moves with vx + shear_rate*h; sy = -1 is the
// mirror. offset = accumulated integral of shear_rate*h dt, kept in [0, L).
//
// Between neighbour-list rebuilds positions are left unwrapped (a grain may
// be up to a skin outside [0,L) x [0,h)); the pair separation is always taken
// with the pair's stored y-image and the minimum image in x, which stays exact
// while the offset moves. Wrap() is applied at rebuilds.

#include <cmath>

namespace granrheo::dem {

struct LeesEdwardsBox {
  double L = 1;           // width (x period)
  double h = 1;           // height (y period)
  double offset = 0;      // x shift of the image above, in [0, L)
  double shear_rate = 0;  // gammadot: velocity jump across the cell is shear_rate*h

  // Separation r_i - r_j(image sy) in x, minimum image in x.
  double Dx(double xi, double xj, int sy) const {
    double dx = xi - xj - sy * offset;
    return dx - L * std::rint(dx / L);
  }
  double Dy(double yi, double yj, int sy) const { return yi - yj - sy * h; }
  // vx_i - vx_j(image sy).
  double Dvx(double vxi, double vxj, int sy) const { return vxi - vxj - sy * shear_rate * h; }

  // Map a grain back into [0,L) x [0,h): crossing the top moves it to the
  // bottom, shifted by -offset in x and -shear_rate*h in vx (and vice versa).
  void Wrap(double& x, double& y, double& vx) const {
    if (y >= h || y < 0) {
      const double k = std::floor(y / h);  // number of periods crossed
      y -= k * h;
      x -= k * offset;
      vx -= k * shear_rate * h;
      if (y >= h) y -= h;  // round-off guard: y/h just below an integer
      if (y < 0) y = 0;
    }
    x -= L * std::floor(x / L);
    if (x >= L) x -= L;
  }

  // Advance the offset by one time step at the current height.
  void AdvanceOffset(double dt) {
    offset += shear_rate * h * dt;
    offset -= L * std::floor(offset / L);
    if (offset >= L) offset -= L;
  }
};

}  // namespace granrheo::dem
