#pragma once
// What every Ceres solve of the fitter shares (fitting/fit.cpp,
// fitting/staged_fit.cpp): the solver options a FitOptions implies, and when
// a solve's end counts as a minimum. Internal: includes Ceres.

#include <algorithm>
#include <string>

#include <ceres/ceres.h>

#include "fitting/fit.hpp"

namespace granrheo::fitting {

// LM, DENSE_QR, FitOptions' tolerances and iteration cap, silent, one thread.
inline ceres::Solver::Options SolverOptionsFor(const FitOptions& o) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = o.max_iterations;
  so.function_tolerance = o.function_tolerance;
  so.gradient_tolerance = o.gradient_tolerance;
  so.parameter_tolerance = o.parameter_tolerance;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.num_threads = 1;
  return so;
}

// A start that is already the minimum to rounding (warm-started refits)
// gives no model decrease, which Ceres counts as invalid steps and reports
// as FAILURE; with a zero gradient and no cost increase it is the minimum.
inline bool StalledAtMinimum(const ceres::Solver::Summary& s) {
  return s.termination_type == ceres::FAILURE && s.final_cost <= s.initial_cost &&
         s.message.find("invalid steps") != std::string::npos && !s.iterations.empty() &&
         s.iterations.back().gradient_max_norm <= 1e-8 * std::max(1.0, s.initial_cost);
}

}  // namespace granrheo::fitting
