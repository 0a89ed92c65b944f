#pragma once
/// \file
/// Storage aligned to the cache line: a std::vector whose first element
/// starts a 64-byte line. The transport's vector loads of 64 bytes then
/// split across two lines only where the grid's row length makes them
/// (glibc returns large blocks 16 bytes into a page, which made every one
/// of them split, and a split load costs a core about twice an aligned one).

#include <cstddef>
#include <new>
#include <vector>

namespace auvmap {

inline constexpr std::size_t kCacheLine = 64;

/// n doubles rounded up to whole cache lines: the stride of rows padded so
/// that each starts on a line.
constexpr std::size_t LinedDoubles(std::size_t n) {
  constexpr std::size_t kPerLine = kCacheLine / sizeof(double);
  return (n + kPerLine - 1) / kPerLine * kPerLine;
}

template <typename T>
struct CacheAligned {
  using value_type = T;
  CacheAligned() = default;
  // Implicit, as the standard allocators: containers rebind and convert.
  template <typename U>
  CacheAligned(const CacheAligned<U>&) noexcept {}
  T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t{kCacheLine}));
  }
  void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, std::align_val_t{kCacheLine}); }
  template <typename U>
  bool operator==(const CacheAligned<U>&) const noexcept {
    return true;
  }
};

template <typename T>
using AlignedVector = std::vector<T, CacheAligned<T>>;

}  // namespace auvmap
