#include "fitting/gsl_errors.hpp"

#include <mutex>

#include <gsl/gsl_errno.h>

namespace granrheo::fitting {

void DisableGslAbort() {
  static std::once_flag once;
  std::call_once(once, [] { gsl_set_error_handler_off(); });
}

}  // namespace granrheo::fitting
