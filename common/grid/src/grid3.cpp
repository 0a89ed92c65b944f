#include "auvmap/common/grid3.hpp"

#include <cmath>
#include <sstream>

#include "auvmap/common/demand.hpp"

namespace auvmap {

Grid3::Grid3(std::array<int, 3> cells, Vector3 spacing_m, Vector3 origin_W)
    : cells_(cells), spacing_(spacing_m), origin_(origin_W), size_(0) {
  const char* axis[3] = {"north", "east", "down"};
  for (int a = 0; a < 3; ++a) {
    const int n = cells_[static_cast<std::size_t>(a)];
    if (n < 1) {
      std::ostringstream os;
      os << "grid.cells[" << a << "] (" << axis[a] << ") = " << n << ": must be >= 1";
      throw InputError(os.str());
    }
    if (!std::isfinite(spacing_[a]) || spacing_[a] <= 0.0) {
      std::ostringstream os;
      os << "grid.spacing_m[" << a << "] (" << axis[a] << ") = " << spacing_[a] << ": must be finite and > 0";
      throw InputError(os.str());
    }
    if (!std::isfinite(origin_[a])) {
      std::ostringstream os;
      os << "grid.origin_m[" << a << "] = " << origin_[a] << ": must be finite";
      throw InputError(os.str());
    }
  }
  size_ = static_cast<std::size_t>(cells_[0]) * static_cast<std::size_t>(cells_[1]) *
          static_cast<std::size_t>(cells_[2]);
}

Vector3 Grid3::max_corner() const {
  return origin_ + Vector3(cells_[0] * spacing_[0], cells_[1] * spacing_[1], cells_[2] * spacing_[2]);
}

CellIndex Grid3::Unlinear(std::size_t index) const {
  AUVMAP_DEMAND(index < size_);
  const auto nx = static_cast<std::size_t>(cells_[0]);
  const auto ny = static_cast<std::size_t>(cells_[1]);
  return CellIndex{static_cast<int>(index % nx), static_cast<int>((index / nx) % ny),
                   static_cast<int>(index / (nx * ny))};
}

Vector3 Grid3::CellCenter(const CellIndex& c) const {
  return origin_ + Vector3((c.i + 0.5) * spacing_[0], (c.j + 0.5) * spacing_[1], (c.k + 0.5) * spacing_[2]);
}

bool Grid3::Contains(const Vector3& p_W) const {
  if (!p_W.allFinite()) return false;
  const Vector3 hi = max_corner();
  for (int a = 0; a < 3; ++a)
    if (p_W[a] < origin_[a] || p_W[a] > hi[a]) return false;
  return true;
}

std::optional<CellIndex> Grid3::CellOf(const Vector3& p_W) const {
  if (!Contains(p_W)) return std::nullopt;
  int idx[3];
  for (int a = 0; a < 3; ++a) {
    const int v = static_cast<int>(std::floor((p_W[a] - origin_[a]) / spacing_[a]));
    const int n = cells_[static_cast<std::size_t>(a)];
    idx[a] = v >= n ? n - 1 : (v < 0 ? 0 : v);
  }
  return CellIndex{idx[0], idx[1], idx[2]};
}

}  // namespace auvmap
