#pragma once
// Shared by the fuzz targets: the input as a file, for the loaders that
// read paths (one file per process, rewritten for each input).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

namespace auvmap::fuzz {

inline std::string AsFile(const std::uint8_t* data, std::size_t size, const char* suffix) {
  static const std::string path = "/tmp/auvmap-fuzz-" + std::to_string(::getpid()) + suffix;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f) {
    if (size > 0) std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  return path;
}

}  // namespace auvmap::fuzz
