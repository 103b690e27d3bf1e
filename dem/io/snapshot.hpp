#pragma once
// Snapshots of one configuration for visualisation: grains and the contact
// force network, in formats Ovito and ParaView open with their defaults.
//
//   CaptureFrame    copies a configuration (grains wrapped into the cell,
//                   contacts with their forces) into a SnapshotFrame, a plain
//                   value that the run keeps (`simulate --snapshots EVERY`),
//                   stores in the run file (/frames) and `granrheo export`
//                   reads back.
//   WriteVtp        VTK XML PolyData (ParaView): one vertex per grain (point
//                   data radius, id, velocity, omega) and one line per contact
//                   (cell data force_normal, force_magnitude), drawn to the
//                   partner's periodic image where the contact crosses the
//                   Lees-Edwards boundary, so no line spans the cell.
//   WriteExtendedXyz  extended XYZ (Ovito): id, position, velocity, radius,
//                   omega per grain; the cell in Lattice, with the Lees-
//                   Edwards offset, strain and time as frame attributes.
//                   AppendExtendedXyz adds a frame to a trajectory file
//                   (frames one after another, as Ovito reads them).
//   WriteContactsCsv  the contact network as a CSV table (pandas, gnuplot):
//                   grain ids i, j, the segment from grain i's centre to
//                   its partner's image nearest to it (x1, y1, x2, y2), and
//                   force_normal, force_magnitude; a header line, no comment.
//
// Files are written to a temp file and renamed; they throw std::runtime_error
// naming the file.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dem/engine.hpp"

namespace H5 { class Group; }

namespace granrheo::dem::io {

struct SnapshotFrame {
  double strain = 0, time = 0;
  double L = 1, h = 1, offset = 0;  // the cell and its Lees-Edwards offset
  // Grains, wrapped into [0, L) x [0, h) (vx with the image shift).
  std::vector<std::int32_t> id;
  std::vector<double> x, y, vx, vy, omega, radius;
  // Contacts: indices i, j into the grain arrays; (xj, yj) is j's image that
  // touches i (outside the cell when the contact crosses a boundary).
  std::vector<std::int32_t> ci, cj;
  std::vector<double> xj, yj, force_normal, force_magnitude;

  std::size_t grains() const { return x.size(); }
  std::size_t contacts() const { return ci.size(); }
};

SnapshotFrame CaptureFrame(const Engine& engine, double strain, double time);

// HDF5: one group per frame, a 1-D dataset per array above (h5py reads them
// as numpy arrays) and the scalars as attributes. ReadFrame checks lengths
// and indices and throws std::runtime_error naming the group.
void WriteFrame(H5::Group& group, const SnapshotFrame& frame);
SnapshotFrame ReadFrame(const H5::Group& group, const std::string& where);
// A sequence: subgroups "000000", "000001", ... in order, attribute "count".
void WriteFrames(H5::Group& group, const std::vector<SnapshotFrame>& frames);
std::vector<SnapshotFrame> ReadFrames(const H5::Group& group, const std::string& where);

void WriteVtp(const std::filesystem::path& path, const SnapshotFrame& frame);
void WriteExtendedXyz(const std::filesystem::path& path, const SnapshotFrame& frame);
std::string ExtendedXyzText(const SnapshotFrame& frame);  // one frame, for trajectories
void WriteContactsCsv(const std::filesystem::path& path, const SnapshotFrame& frame);

}  // namespace granrheo::dem::io
