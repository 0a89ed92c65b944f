#pragma once
/// \file
/// Seeded random numbers that are the same on every machine.
///
/// The standard library's distributions are implementation-defined, so a
/// simulation built on them would not replay bit for bit with another
/// library. Rng draws from std::mt19937_64 (whose sequence the standard fixes)
/// and makes its own uniform and normal variates (Box-Muller).
///
/// Thread safety: none; one generator per thread.

#include <cmath>
#include <cstdint>
#include <random>

namespace auvmap {

/// SplitMix64 finaliser: mixes a 64-bit value into a well-spread one.
inline std::uint64_t MixSeed(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

/// A seed for one stream (e.g. "navigation of vehicle 3") of one run, so
/// streams are independent and adding a vehicle does not shift the others.
inline std::uint64_t StreamSeed(std::uint64_t run_seed, std::uint64_t stream, std::uint64_t index) {
  return MixSeed(MixSeed(MixSeed(run_seed) ^ stream) ^ index);
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  /// Uniform on the open interval (0, 1), 53 random bits.
  double Uniform() { return (static_cast<double>(engine_() >> 11) + 0.5) * 0x1.0p-53; }

  /// Standard normal N(0, 1).
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double r = std::sqrt(-2.0 * std::log(Uniform()));
    const double a = 6.283185307179586 * Uniform();
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace auvmap
