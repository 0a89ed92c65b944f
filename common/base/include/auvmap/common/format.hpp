#pragma once
/// \file
/// Formatting of values for error messages ("field = value: rule").

#include <sstream>
#include <string>

namespace auvmap::internal {

/// A number as a message shows it: shortest default stream form ("0.5", "nan").
inline std::string FormatNumber(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace auvmap::internal
