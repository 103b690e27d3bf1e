#pragma once
// Verlet neighbour list under Lees-Edwards boundaries, built from a cell list.
// A pair (i < j) is listed once with the y-image sy of j (-1, 0, +1) for which
// |r_i - r_j(sy)| < r_i + r_j + skin; the x-image is the minimum image and the
// x shift sy*offset is applied at force time from the current offset.

#include <cstdint>
#include <utility>
#include <vector>

#include "dem/lees_edwards.hpp"

namespace granrheo::dem {

struct NeighbourPairs {
  std::vector<std::int32_t> i, j;
  std::vector<std::int8_t> sy;
  std::vector<double> history;  // tangential spring elongation per pair
  // Engine: 1 while a pair's adhesive bond lasts, for a law with one
  // (JKR-like, capillary; contact/pieces.hpp); empty otherwise.
  std::vector<double> bond;
  // Engine: x shift of j's image fixed at the rebuild (sy*offset + sx*L), so
  // that dx = x_i - x_j - xshift - sy*(offset drift since the rebuild).
  std::vector<double> xshift;
  std::vector<double> syd;  // Engine: sy as a double (gathers need 32/64-bit elements)
  std::size_t size() const { return i.size(); }
  void clear() { i.clear(); j.clear(); sy.clear(); history.clear(); bond.clear(); xshift.clear(); syd.clear(); }
};

struct CellGrid {
  int nx = 0, ny = 0;
  double wx = 0, wy = 0;
};

// Cells at least `cutoff` wide. Throws SimulationError if the box holds fewer
// than 3 cells in a direction (pairs would then have several images).
CellGrid MakeCellGrid(const LeesEdwardsBox& box, double cutoff);

// Cell index (cy * nx + cx) of each wrapped position.
void CellIndices(const CellGrid& grid, int n, const double* x, const double* y, int* cell);

// The grains in cell order, stable (a cell's grains keep their index order):
// members[start[c] .. start[c + 1]) are cell c's. `fill` is scratch. A
// counting sort: O(n + ncell), and no buffer beyond the caller's.
void SortByCell(int n, const int* cell, int ncell, std::vector<int>& start, std::vector<int>& fill,
                std::vector<int>& members);

// BuildNeighbourPairs' scratch, kept by its caller between rebuilds: the
// buffers keep their capacity, so a warm rebuild allocates nothing (at 50,000
// grains fresh buffers cost ~6 MB of page faults per rebuild, 5% of a run).
struct NeighbourWorkspace {
  std::vector<int> cell, start, members, fill;
  struct Local {  // one per thread, filled by that thread
    std::vector<std::int32_t> i, j;
    std::vector<std::int8_t> sy;
    std::vector<std::pair<int, int>> row;  // (j, sy) of one grain
  };
  std::vector<Local> local;
};

// Positions must be wrapped into the box. Pairs come out sorted by (i, j);
// history is zero. max_radius bounds r_i + r_j by 2*max_radius for the cells.
void BuildNeighbourPairs(const LeesEdwardsBox& box, int n, const double* x, const double* y,
                         const double* radius, double max_radius, double skin, int threads,
                         NeighbourPairs& out, NeighbourWorkspace& workspace);

// Reference: all pairs over all images with |r_i - r_j(image)| < r_i + r_j + extra,
// checking every y-image -1..1 and the minimum x image (O(N^2), for tests).
struct ImagePair {
  int i, j, sy;
  bool operator==(const ImagePair&) const = default;
  auto operator<=>(const ImagePair&) const = default;
};
std::vector<ImagePair> BruteForcePairs(const LeesEdwardsBox& box, int n, const double* x,
                                       const double* y, const double* radius, double extra);

}  // namespace granrheo::dem
