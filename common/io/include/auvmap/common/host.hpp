#pragma once
/// \file
/// What the pure libraries need to know about the machine they run on,
/// read here so that they read nothing themselves.
#include <cstddef>

#include "auvmap/common/field_map.hpp"

namespace auvmap {

/// This core's L2 cache in bytes as the C library reports it; the
/// TransportTuning default where it reports none.
std::size_t HostL2CacheBytes();

/// The field map's transport tuning for this machine: the wide kernels
/// where the CPU has them, slabs sized from its L2 cache.
TransportTuning HostTransportTuning();

}  // namespace auvmap
