#pragma once
// Snapshots of one configuration for visualisation: grains and the contact
// force network, in formats Ovito and ParaView open with their defaults.
//
//   WriteVtp        VTK XML PolyData (ParaView): one vertex per grain (point
//                   data radius, id, velocity, omega) and one line per contact
//                   (cell data force_normal, force_magnitude), drawn to the
//                   partner's periodic image where the contact crosses the
//                   Lees-Edwards boundary, so no line spans the cell.
//   WriteExtendedXyz  extended XYZ (Ovito): id, position, velocity, radius,
//                   omega per grain; the cell in Lattice, with the Lees-
//                   Edwards offset, strain and time as frame attributes.
//   WriteContactsCsv  the contact network as a CSV table (pandas, gnuplot):
//                   grain ids i, j, the segment from grain i's centre to
//                   its partner's image nearest to it (x1, y1, x2, y2), and
//                   force_normal, force_magnitude; a header line, no comment.
//
// Both are written to a temp file and renamed; they throw std::runtime_error
// naming the file.

#include <filesystem>

#include "dem/engine.hpp"

namespace granrheo::dem::io {

struct SnapshotFrame {
  const Engine* engine = nullptr;  // particles, box and contacts
  double strain = 0;
  double time = 0;
};

void WriteVtp(const std::filesystem::path& path, const SnapshotFrame& frame);
void WriteExtendedXyz(const std::filesystem::path& path, const SnapshotFrame& frame);
void WriteContactsCsv(const std::filesystem::path& path, const SnapshotFrame& frame);

}  // namespace granrheo::dem::io
