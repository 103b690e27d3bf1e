// granrheo export RUN.h5 --format xyz|vtp|csv --out PREFIX [--frames all|last|K]:
// the snapshot frames a run kept (`simulate --snapshots EVERY`, the run file's
// /frames group) in the formats people open with their defaults:
//   xyz  PREFIX.xyz, one extended-XYZ trajectory (Ovito reads the frames in order);
//   vtp  PREFIX_000000.vtp, ... one per frame, and PREFIX.pvd, the collection
//        with the strain as time (ParaView opens the .pvd as a time series);
//   csv  PREFIX_000000.contacts.csv, ... the contact network per frame (pandas).
// Every file is written whole or not at all. Exit: 0 written, 1 I/O failure,
// 2 bad input (no such file, no frames, a bad --frames).
#include <H5Cpp.h>

#include <boost/program_options.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/commands.hpp"
#include "dem/io/atomic_file.hpp"
#include "dem/io/measurements_csv.hpp"
#include "dem/io/snapshot.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;
namespace io = granrheo::dem::io;

namespace {

constexpr const char* kName = "granrheo export";

int BadInput(const std::string& message) { return granrheo::app::ReportBadInput(kName, message); }

std::string Numbered(const std::string& prefix, std::size_t k, const char* ext) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "_%06zu", k);
  return prefix + buf + ext;
}

// The frames to write, by index into the run's sequence.
std::vector<std::size_t> SelectFrames(const std::string& which, std::size_t count) {
  std::vector<std::size_t> out;
  if (which == "all") {
    for (std::size_t k = 0; k < count; ++k) out.push_back(k);
  } else if (which == "last") {
    out.push_back(count - 1);
  } else {
    std::size_t used = 0;
    long long k = -1;
    try {
      k = std::stoll(which, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != which.size() || k < 0)
      throw std::invalid_argument("--frames '" + which + "': expected all, last or a frame number 0.." +
                                  std::to_string(count - 1));
    if (static_cast<std::size_t>(k) >= count)
      throw std::invalid_argument("--frames " + which + ": the run kept " + std::to_string(count) +
                                  " frames (0.." + std::to_string(count - 1) + ")");
    out.push_back(static_cast<std::size_t>(k));
  }
  return out;
}

void WritePvd(const std::string& path, const std::vector<std::pair<double, std::string>>& steps) {
  std::ostringstream o;
  o << "<?xml version=\"1.0\"?>\n<!-- granrheo frames; timestep = shear strain -->\n"
    << "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";
  for (const auto& [strain, file] : steps)
    o << "    <DataSet timestep=\"" << io::FormatCsvNumber(strain, false) << "\" group=\"\" part=\"0\" file=\""
      << file << "\"/>\n";
  o << "  </Collection>\n</VTKFile>\n";
  io::WriteTextAtomically(path, o.str());
}

}  // namespace

int granrheo::app::RunExport(int argc, char** argv) {
  std::string run_path, format, prefix, which = "all";
  po::options_description opts("Export");
  opts.add_options()
      ("format", po::value(&format)->required(), "xyz (Ovito: one trajectory file), vtp (ParaView: one file per "
                                                  "frame and a .pvd collection) or csv (contact networks)")
      ("out", po::value(&prefix)->required(), "output prefix: PREFIX.xyz, PREFIX_000000.vtp + PREFIX.pvd, ...")
      ("frames", po::value(&which)->default_value(which), "all, last, or one frame number (0 = strain 0)")
      ("help,h", "show this help");
  po::options_description hidden;
  hidden.add_options()("run", po::value(&run_path));
  po::options_description all;
  all.add(opts).add(hidden);
  po::positional_options_description positional;
  positional.add("run", 1);
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(argc, argv).options(all).positional(positional).run(), vm);
    if (vm.count("help")) {
      std::cout << "usage: granrheo export RUN.h5 --format xyz|vtp|csv --out PREFIX [--frames all|last|K]\n\n"
                   "Writes the snapshot frames of a run file (made with 'granrheo simulate --snapshots\n"
                   "EVERY --out RUN.h5') for Ovito (extended XYZ with the cell and its Lees-Edwards\n"
                   "offset) and ParaView (VTP: grains as points with radius, contacts as lines with\n"
                   "the force; the .pvd collection has the strain as time).\n\n"
                << opts << "\n";
      return 0;
    }
    po::notify(vm);
  } catch (const po::error& e) {
    return BadInput(e.what());
  }
  if (run_path.empty()) return BadInput("no run file given (granrheo export RUN.h5 --format ... --out ...)");
  if (format != "xyz" && format != "vtp" && format != "csv")
    return BadInput("--format '" + format + "': expected xyz, vtp or csv");
  std::error_code ec;
  if (!fs::is_regular_file(run_path, ec)) return BadInput(run_path + ": no such file");

  std::vector<io::SnapshotFrame> frames;
  try {
    H5::Exception::dontPrint();
    H5::H5File file(run_path, H5F_ACC_RDONLY);
    if (!file.nameExists("/frames"))
      return BadInput(run_path + ": the run kept no frames (run 'granrheo simulate --snapshots EVERY --out " +
                      run_path + "')");
    frames = io::ReadFrames(file.openGroup("/frames"), run_path + ":/frames");
  } catch (const H5::Exception& e) {
    return BadInput(run_path + ": not a readable HDF5 run file (" + e.getDetailMsg() + ")");
  } catch (const std::exception& e) {
    return BadInput(e.what());
  }
  if (frames.empty()) return BadInput(run_path + ": /frames holds no frame");
  std::vector<std::size_t> chosen;
  try {
    chosen = SelectFrames(which, frames.size());
  } catch (const std::exception& e) {
    return BadInput(e.what());
  }
  try {
    if (format == "xyz") {
      std::string text;
      for (std::size_t k : chosen) text += io::ExtendedXyzText(frames[k]);
      io::WriteTextAtomically(prefix + ".xyz", text);
      std::cout << "wrote " << prefix << ".xyz (" << chosen.size() << " frames)\n";
    } else if (format == "vtp") {
      std::vector<std::pair<double, std::string>> steps;
      for (std::size_t k : chosen) {
        const std::string path = Numbered(prefix, k, ".vtp");
        io::WriteVtp(path, frames[k]);
        steps.emplace_back(frames[k].strain, fs::path(path).filename().string());
      }
      WritePvd(prefix + ".pvd", steps);
      std::cout << "wrote " << prefix << ".pvd and " << chosen.size() << " .vtp files\n";
    } else {
      for (std::size_t k : chosen) io::WriteContactsCsv(Numbered(prefix, k, ".contacts.csv"), frames[k]);
      std::cout << "wrote " << chosen.size() << " " << prefix << "_*.contacts.csv files\n";
    }
  } catch (const std::exception& e) {
    std::cerr << kName << ": " << e.what() << "\n";
    return 1;
  }
  return 0;
}
