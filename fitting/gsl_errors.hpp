#pragma once
// GSL's default error handler calls abort(). granrheo turns it off once for
// the whole program (main() and every fitting entry point call
// DisableGslAbort()), so GSL reports failures through return values only,
// and every failure becomes a NumericalError naming the call.

#include <stdexcept>
#include <string>

namespace granrheo::fitting {

// A numerical routine (GSL, an inverse CDF, ...) failed; what() names it and
// its arguments. Finished work is kept by the caller.
class NumericalError : public std::runtime_error {
 public:
  explicit NumericalError(const std::string& what) : std::runtime_error(what) {}
};

// Idempotent and thread-safe: gsl_set_error_handler_off() once per process.
void DisableGslAbort();

}  // namespace granrheo::fitting
