#include "dem/neighbours.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "dem/simulation_error.hpp"

namespace granrheo::dem {

CellGrid MakeCellGrid(const LeesEdwardsBox& box, double cutoff) {
  CellGrid g;
  g.nx = static_cast<int>(std::floor(box.L / cutoff));
  g.ny = static_cast<int>(std::floor(box.h / cutoff));
  if (g.nx < 3 || g.ny < 3) {
    std::ostringstream out;
    out << "cell " << box.L << " x " << box.h << " too small for the neighbour list: need at least "
        << 3 * cutoff << " (3 x cutoff " << cutoff << ") in each direction";
    throw SimulationError(out.str());
  }
  g.nx = std::min(g.nx, 1 << 15);
  g.ny = std::min(g.ny, 1 << 15);
  g.wx = box.L / g.nx;
  g.wy = box.h / g.ny;
  return g;
}

void CellIndices(const CellGrid& g, int n, const double* x, const double* y, int* cell) {
  for (int i = 0; i < n; ++i) {
    int cx = static_cast<int>(x[i] / g.wx);
    int cy = static_cast<int>(y[i] / g.wy);
    cx = std::clamp(cx, 0, g.nx - 1);
    cy = std::clamp(cy, 0, g.ny - 1);
    cell[i] = cy * g.nx + cx;
  }
}

void SortByCell(int n, const int* cell, int ncell, std::vector<int>& start, std::vector<int>& fill,
                std::vector<int>& members) {
  start.assign(ncell + 1, 0);
  for (int i = 0; i < n; ++i) ++start[cell[i] + 1];
  for (int c = 0; c < ncell; ++c) start[c + 1] += start[c];
  fill.assign(start.begin(), start.end() - 1);
  members.resize(n);
  for (int i = 0; i < n; ++i) members[fill[cell[i]]++] = i;
}

void BuildNeighbourPairs(const LeesEdwardsBox& box, int n, const double* x, const double* y,
                         const double* radius, double max_radius, double skin, int threads,
                         NeighbourPairs& out, NeighbourWorkspace& ws) {
  const double cutoff = 2 * max_radius + skin;
  const CellGrid g = MakeCellGrid(box, cutoff);
  const int ncell = g.nx * g.ny;
  std::vector<int>& cell = ws.cell;
  const std::vector<int>& start = ws.start;
  const std::vector<int>& members = ws.members;
  cell.resize(n);
  CellIndices(g, n, x, y, cell.data());
  SortByCell(n, cell.data(), ncell, ws.start, ws.fill, ws.members);

  const int chunks = std::max(1, threads);
  if (static_cast<int>(ws.local.size()) < chunks) ws.local.resize(chunks);

#pragma omp parallel for num_threads(chunks) schedule(static, 1)
  for (int c = 0; c < chunks; ++c) {
    NeighbourWorkspace::Local& L = ws.local[c];
    L.i.clear();
    L.j.clear();
    L.sy.clear();
    const int i0 = static_cast<int>(static_cast<long long>(n) * c / chunks);
    const int i1 = static_cast<int>(static_cast<long long>(n) * (c + 1) / chunks);
    std::vector<std::pair<int, int>>& row = L.row;
    for (int i = i0; i < i1; ++i) {
      row.clear();
      const int cy = cell[i] / g.nx;
      for (int dyc = -1; dyc <= 1; ++dyc) {
        int ry = cy + dyc, sy = 0;
        if (ry < 0) { ry += g.ny; sy = -1; }
        else if (ry >= g.ny) { ry -= g.ny; sy = 1; }
        // Image of j at xj + sy*offset must lie within cutoff of xi.
        const double xc = x[i] - sy * box.offset;
        const int lo = static_cast<int>(std::floor((xc - cutoff) / g.wx));
        const int hi = static_cast<int>(std::floor((xc + cutoff) / g.wx));
        for (int cxr = lo; cxr <= hi; ++cxr) {
          const int cx = ((cxr % g.nx) + g.nx) % g.nx;
          const int cc = ry * g.nx + cx;
          for (int m = start[cc]; m < start[cc + 1]; ++m) {
            const int j = members[m];
            if (j <= i) continue;
            const double dx = box.Dx(x[i], x[j], sy);
            const double dy = box.Dy(y[i], y[j], sy);
            const double cut = radius[i] + radius[j] + skin;
            if (dx * dx + dy * dy < cut * cut) row.emplace_back(j, sy);
          }
        }
      }
      std::sort(row.begin(), row.end());
      for (auto [j, sy] : row) {
        L.i.push_back(i);
        L.j.push_back(j);
        L.sy.push_back(static_cast<std::int8_t>(sy));
      }
    }
  }
  out.clear();
  std::size_t total = 0;
  for (int c = 0; c < chunks; ++c) total += ws.local[c].i.size();
  out.i.reserve(total); out.j.reserve(total); out.sy.reserve(total);
  for (int c = 0; c < chunks; ++c) {
    const NeighbourWorkspace::Local& L = ws.local[c];
    out.i.insert(out.i.end(), L.i.begin(), L.i.end());
    out.j.insert(out.j.end(), L.j.begin(), L.j.end());
    out.sy.insert(out.sy.end(), L.sy.begin(), L.sy.end());
  }
  out.history.assign(total, 0.0);
}

std::vector<ImagePair> BruteForcePairs(const LeesEdwardsBox& box, int n, const double* x,
                                       const double* y, const double* radius, double extra) {
  std::vector<ImagePair> pairs;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      for (int sy = -1; sy <= 1; ++sy) {
        // All x images explicitly (not the minimum-image shortcut).
        for (int sx = -2; sx <= 2; ++sx) {
          const double dx = x[i] - (x[j] + sy * box.offset + sx * box.L);
          const double dy = y[i] - (y[j] + sy * box.h);
          const double cut = radius[i] + radius[j] + extra;
          if (dx * dx + dy * dy < cut * cut) pairs.push_back({i, j, sy});
        }
      }
    }
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

}  // namespace granrheo::dem
