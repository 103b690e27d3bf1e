#pragma once
// The figures of the reproduce report: the paper's figures redrawn from our
// measurements, one row of a table per figure (ReportFigures), each written
// as figures/figID.{dat,gp} and rendered to figID.png with gnuplot.
//
// Some figures draw quantities the measurements do not hold, computed per run
// from measured columns and fitted constants (g = mu / mu_d(I), mu^s, mu^i):
// one row per quantity in DerivedColumns().

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "fitting/dataset.hpp"
#include "fitting/fit.hpp"

namespace granrheo::workflow {

// Which runs a figure draws.
enum class FigureRows {
  kAtFigureK,         // the runs at the figure K
  kLowestIAtFigureK,  // ... at the lowest I only (quasi-static limits)
  kStiffnessSeries,   // every K, for the (I, C) pairs run at two K or more
};
// How the points are grouped into curves (gnuplot data blocks).
enum class FigureCurves { kOne, kPerC, kPerIC };
enum class FigureStyle {
  kErrorBars,  // y with its SE bars
  kRegimeMap,  // markers coloured by `colour` over the model's colour in (x, y)
  kForceChains,  // contact networks of a few runs (FigureInput::snapshot_dir)
};

// The law a figure draws over its points: the functor the fit used
// (fitting/laws.hpp, through fitting::LawModel), evaluated here, once at the
// fitted constants (solid) and once at the paper's (dashed). No formula is
// written a second time for the plot.
struct FigureLaw {
  fitting::Law law;
  // The law's inputs at figure point x (y: a regime map's second axis) on
  // the curve of C = c and I = i (NaN where the curve has none), figure K.
  fitting::ModelPoint (*at)(double x, double y, double c, double i, double K);
  // Parameters held at a value instead of a constant: g is the cohesive
  // law with mu_d = 1 (mu0 = mu2 = 1).
  std::vector<std::pair<std::string, double>> held = {};
  const char* title = "";  // the key's name of the law, e.g. "mu_d g"
};

struct FigureSpec {
  const char* id;  // "2a": figures/fig2a.{dat,gp,png}
  const char* title;
  const char* x;   // a measured or derived column
  const char* y;   // its SE, when drawn, is y + "_se"
  const char* xlabel;
  const char* ylabel;
  FigureRows rows = FigureRows::kAtFigureK;
  FigureCurves curves = FigureCurves::kPerC;
  bool logx = false, logy = false;
  std::optional<FigureLaw> law = std::nullopt;  // drawn over the points (figID.law.dat)
  FigureStyle style = FigureStyle::kErrorBars;
  const char* colour = "";  // kRegimeMap: column of the markers' colour
  const char* extra = "";   // gnuplot lines added before `plot` (reference lines)
  const char* extra_plot = "";  // an extra plot element, e.g. "x title 'y = x'"
  const char* caption = "";     // what the caption adds (reference lines, panels), a sentence or two
};
const std::vector<FigureSpec>& ReportFigures();

// The paper's figures the report does not draw, each with the reason (the
// report lists them: no figure is skipped silently).
const std::vector<std::pair<std::string, std::string>>& NotDrawnFigures();

// A column computed per run from measured columns and fitted constants.
// A constant named "kappa_C" stands for the per-C constant kappa_C<C> of the
// run's own C (the fit names them kappa_C0, kappa_C2, ...).
struct DerivedColumn {
  using Get = std::function<double(const std::string&)>;
  const char* name;
  const char* meaning;
  std::vector<std::string> columns;    // measured columns it reads
  std::vector<std::string> constants;  // fitted constants it reads
  double (*value)(const Get& column, const Get& constant);
};
const std::vector<DerivedColumn>& DerivedColumns();

// "" when `column` (measured or derived) can be computed from `ds` and
// `fitted`, else what is missing ("no fitted value for alphac (F0: why)").
std::string MissingFor(const fitting::Dataset& ds, const std::string& column,
                       const std::map<std::string, double>& fitted, const std::map<std::string, std::string>& unfitted);
// "mu0, mu2 (mu_d: why), alphac (F0: why)": the names, each group with the
// reason `unfitted` gives (none when it gives none).
std::string UnfittedNames(const std::vector<std::string>& names, const std::map<std::string, std::string>& unfitted);
// The value of a measured or derived column at row r (NaN when a per-C
// constant is missing for that row's C). Call MissingFor first.
double ColumnValue(const fitting::Dataset& ds, std::size_t r, const std::string& column,
                   const std::map<std::string, double>& fitted);

// What became of one figure.
struct FigureResult {
  std::string id, title;
  bool rendered = false;
  std::string png;                 // path, when rendered
  std::vector<std::string> notes;  // missing data, model not drawn, render error
  // "**Fig. 2a.** Markers: ...": what is plotted, which runs and K, what the
  // markers and the lines actually drawn are (solid: our fit, dashed: the paper's).
  std::string caption;
};

struct FigureInput {
  const fitting::Dataset* data = nullptr;  // may be null or empty
  std::optional<double> K;                 // the figure K
  std::map<std::string, double> fitted;    // fitted constants by name
  std::map<std::string, double> paper;     // the paper's constants by name (data/paper/constants.csv)
  // Why a constant has no fitted value, by name: its law's fit and what it
  // lacked, e.g. "mu_d: too few points to identify the law (n = 1 <= p = 3 ...)".
  std::map<std::string, std::string> unfitted;
  std::string gnuplot;                     // executable, "" when none
  std::string no_gnuplot;                  // why there is none
  // Where the runs' final configurations are (sweep --snapshots): one
  // <case>.contacts.csv per run, <case> as the run file's name without .h5.
  std::filesystem::path snapshot_dir;
};

// Writes fig_dir/figID.{dat,gp} and renders figID.png. Throws
// std::runtime_error when a file cannot be written.
FigureResult MakeFigure(const FigureSpec& f, const FigureInput& in, const std::filesystem::path& fig_dir);

// A file's whole content ("" when it cannot be read), for the figures and
// the report.
std::string ReadFileOrEmpty(const std::filesystem::path& p);

// GRANRHEO_GNUPLOT, else `gnuplot` in PATH; "" when none is executable, and
// `looked` says where it looked.
std::string FindGnuplot(std::string* looked);

}  // namespace granrheo::workflow
