#include "auvmap/common/host.hpp"

#include <unistd.h>

namespace auvmap {

std::size_t HostL2CacheBytes() {
#if defined(_SC_LEVEL2_CACHE_SIZE)
  const long bytes = sysconf(_SC_LEVEL2_CACHE_SIZE);
  if (bytes > 0) return static_cast<std::size_t>(bytes);
#endif
  return TransportTuning{}.l2_cache_bytes;
}

TransportTuning HostTransportTuning() {
  TransportTuning t;
  t.l2_cache_bytes = HostL2CacheBytes();
  return t;
}

}  // namespace auvmap
