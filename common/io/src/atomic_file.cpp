#include "auvmap/common/atomic_file.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace auvmap {

bool WriteFileAtomically(const std::string& path, const void* data, std::size_t size, std::string* why) {
  static std::atomic<unsigned> calls{0};
  const std::string tmp = path + ".tmp" + std::to_string(::getpid()) + "." + std::to_string(calls++);
  auto fail = [&](const std::string& what) {
    if (why) *why = what + ": " + std::strerror(errno);
    std::remove(tmp.c_str());
    return false;
  };
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) {
    if (why) *why = "cannot create " + tmp + ": " + std::strerror(errno);
    return false;
  }
  const bool written = size == 0 || std::fwrite(data, 1, size, f) == size;
  const bool closed = std::fclose(f) == 0;
  if (!written || !closed) return fail("cannot write " + tmp);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) return fail("cannot replace " + path);
  return true;
}

}  // namespace auvmap
