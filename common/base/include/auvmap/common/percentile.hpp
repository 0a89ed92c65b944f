#pragma once
/// \file
/// Percentiles of a sample, by linear interpolation between order
/// statistics (the "type 7" rule of most statistics packages): q = 0 is the
/// minimum, q = 1 the maximum, q = 0.5 the median. Header-only.

#include <algorithm>
#include <cmath>
#include <vector>

namespace auvmap {

/// \pre v not empty, 0 <= q <= 1.
inline double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(at));
  const std::size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (at - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace auvmap
