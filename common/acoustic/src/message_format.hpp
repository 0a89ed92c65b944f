#pragma once
// printf-style formatting of the decoders' reasons (field, value, rule).

#include <cstdarg>
#include <cstdio>
#include <string>

namespace auvmap::acoustic {

__attribute__((format(printf, 1, 2))) inline std::string Format(const char* fmt, ...) {
  char buf[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, args);
  va_end(args);
  return buf;
}

}  // namespace auvmap::acoustic
