#pragma once
/// \file
/// Grid3: a regular 3D grid of cells in the world NED frame.
///
/// Cell (i, j, k) spans [origin + (i, j, k) .* spacing, origin + (i+1, j+1,
/// k+1) .* spacing): i counts north, j east, k down. The linear index is
/// i + nx * (j + ny * k), so i is contiguous in memory. Immutable and cheap to
/// copy; thread safe.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "auvmap/common/frames.hpp"

namespace auvmap {

/// Integer cell coordinates.
struct CellIndex {
  int i = 0;
  int j = 0;
  int k = 0;
  bool operator==(const CellIndex& o) const { return i == o.i && j == o.j && k == o.k; }
};

class Grid3 {
 public:
  /// \throws InputError when a dimension is < 1, a spacing is not finite and
  /// > 0, or the origin is not finite.
  Grid3(std::array<int, 3> cells, Vector3 spacing_m, Vector3 origin_W);

  int nx() const { return cells_[0]; }
  int ny() const { return cells_[1]; }
  int nz() const { return cells_[2]; }
  const std::array<int, 3>& cells() const { return cells_; }
  const Vector3& spacing() const { return spacing_; }
  const Vector3& origin() const { return origin_; }
  /// Total number of cells.
  std::size_t size() const { return size_; }
  double cell_volume() const { return spacing_.prod(); }
  /// The far corner of the grid (origin + cells .* spacing).
  Vector3 max_corner() const;

  std::size_t Linear(const CellIndex& c) const {
    return static_cast<std::size_t>(c.i) +
           static_cast<std::size_t>(cells_[0]) *
               (static_cast<std::size_t>(c.j) + static_cast<std::size_t>(cells_[1]) * static_cast<std::size_t>(c.k));
  }
  CellIndex Unlinear(std::size_t index) const;
  bool InBounds(const CellIndex& c) const {
    return c.i >= 0 && c.j >= 0 && c.k >= 0 && c.i < cells_[0] && c.j < cells_[1] && c.k < cells_[2];
  }
  /// Centre of a cell in W.
  Vector3 CellCenter(const CellIndex& c) const;
  Vector3 CellCenter(std::size_t index) const { return CellCenter(Unlinear(index)); }
  /// Trilinear interpolation at p_W of values held at the cell centres (in
  /// cell order); beyond the outermost centres the edge values hold. T is a
  /// number or a vector (anything with + and scaling by double).
  template <typename T>
  T InterpolateCentres(const std::vector<T>& values, const Vector3& p_W) const {
    const Vector3 xi = (p_W - origin_).cwiseQuotient(spacing_) - Vector3::Constant(0.5);
    int i0[3], i1[3];
    double f[3];
    for (int a = 0; a < 3; ++a) {
      const double b = std::floor(xi[a]);
      f[a] = xi[a] - b;
      i0[a] = std::clamp(static_cast<int>(b), 0, cells_[static_cast<std::size_t>(a)] - 1);
      i1[a] = std::clamp(static_cast<int>(b) + 1, 0, cells_[static_cast<std::size_t>(a)] - 1);
      if (i0[a] == i1[a]) f[a] = 0.0;  // at an edge the edge value holds exactly
    }
    T v = (1.0 - f[0]) * (1.0 - f[1]) * (1.0 - f[2]) * values[Linear({i0[0], i0[1], i0[2]})];
    for (int c = 1; c < 8; ++c) {
      const double w = (c & 1 ? f[0] : 1.0 - f[0]) * (c & 2 ? f[1] : 1.0 - f[1]) * (c & 4 ? f[2] : 1.0 - f[2]);
      v += w * values[Linear({c & 1 ? i1[0] : i0[0], c & 2 ? i1[1] : i0[1], c & 4 ? i1[2] : i0[2]})];
    }
    return v;
  }
  /// True when p_W lies inside the grid's box (closed at the far faces).
  bool Contains(const Vector3& p_W) const;
  /// The cell holding p_W, or nullopt outside the grid. Points on the far
  /// faces belong to the last cell.
  std::optional<CellIndex> CellOf(const Vector3& p_W) const;

  /// Calls fn(CellIndex) for every in-grid cell within Chebyshev distance
  /// `radius` of `center` (the centre itself included), i fastest.
  template <typename Fn>
  void ForEachNeighbour(const CellIndex& center, int radius, Fn&& fn) const {
    for (int k = center.k - radius; k <= center.k + radius; ++k) {
      if (k < 0 || k >= cells_[2]) continue;
      for (int j = center.j - radius; j <= center.j + radius; ++j) {
        if (j < 0 || j >= cells_[1]) continue;
        for (int i = center.i - radius; i <= center.i + radius; ++i) {
          if (i < 0 || i >= cells_[0]) continue;
          fn(CellIndex{i, j, k});
        }
      }
    }
  }

  /// Calls fn(CellIndex) for the up to 6 face neighbours of `center`.
  template <typename Fn>
  void ForEachFaceNeighbour(const CellIndex& c, Fn&& fn) const {
    const CellIndex n[6] = {{c.i - 1, c.j, c.k}, {c.i + 1, c.j, c.k}, {c.i, c.j - 1, c.k},
                            {c.i, c.j + 1, c.k}, {c.i, c.j, c.k - 1}, {c.i, c.j, c.k + 1}};
    for (const CellIndex& x : n)
      if (InBounds(x)) fn(x);
  }

  bool operator==(const Grid3& o) const {
    return cells_ == o.cells_ && spacing_ == o.spacing_ && origin_ == o.origin_;
  }

 private:
  std::array<int, 3> cells_;
  Vector3 spacing_;
  Vector3 origin_;
  std::size_t size_;
};

}  // namespace auvmap
