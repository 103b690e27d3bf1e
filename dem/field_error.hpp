#pragma once
// "field = value: reason", the one format of option validation messages, so
// the CLI can name the bad flag whichever struct refused it.

#include <sstream>
#include <string>

namespace granrheo::dem {

template <typename T>
std::string FieldError(const char* field, const T& value, const char* reason) {
  std::ostringstream out;
  out << field << " = " << value << ": " << reason;
  return out.str();
}

}  // namespace granrheo::dem
