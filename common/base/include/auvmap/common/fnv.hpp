#pragma once
/// \file
/// FNV-1a, 64 bits: a fast non-cryptographic hash for integrity checks of
/// stored bytes (journal rows, cache files). Continue a hash by passing it
/// back as `h`.

#include <cstddef>
#include <cstdint>

namespace auvmap {

inline constexpr std::uint64_t kFnv1aBasis = 1469598103934665603ull;

inline std::uint64_t Fnv1a(const void* data, std::size_t n, std::uint64_t h = kFnv1aBasis) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace auvmap
