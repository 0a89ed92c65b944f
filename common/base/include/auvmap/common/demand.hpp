#pragma once
/// \file
/// AUVMAP_DEMAND(cond): an always-on invariant check. A failed demand is a
/// bug in auvmap, not bad input: it prints the condition with file and line
/// and aborts. Bad outside input is reported with auvmap::InputError instead.

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace auvmap::internal {
[[noreturn]] inline void DemandFailed(const char* cond, const char* file, int line) {
  std::fprintf(stderr, "auvmap: invariant violated: %s at %s:%d\n", cond, file, line);
  std::abort();
}
}  // namespace auvmap::internal

#define AUVMAP_DEMAND(cond)                                                   \
  do {                                                                        \
    if (!(cond)) ::auvmap::internal::DemandFailed(#cond, __FILE__, __LINE__); \
  } while (false)

namespace auvmap {
/// Thrown for bad outside input (configuration, files, command line). The
/// message names the field, the value and the rule, e.g.
/// `vehicles[2].sensor.noise_variance = -1: must be > 0`.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};
}  // namespace auvmap
