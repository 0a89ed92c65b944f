#pragma once
/// \file
/// FaceVelocities: a flow sampled as the mean normal velocity through every
/// face of a Grid3 (a staggered "C grid"), the input of the map's prediction.
///
/// x-faces: (nx + 1) * ny * nz values, face (i, j, k) is the low-north face of
/// cell (i, j, k) for i < nx and the far face for i = nx; the same for y
/// (east) and z (down). Index of an x-face: i + (nx + 1) * (j + ny * k), of a
/// y-face: i + nx * (j + (ny + 1) * k), of a z-face: i + nx * (j + ny * k).
/// Velocities in m/s, positive toward +x, +y, +z (north, east, down).

#include <cstddef>
#include <vector>

#include "auvmap/common/grid3.hpp"

namespace auvmap {

struct FaceVelocities {
  explicit FaceVelocities(const Grid3& g);

  Grid3 grid;
  std::vector<double> ux;  ///< north faces
  std::vector<double> uy;  ///< east faces
  std::vector<double> uz;  ///< down faces

  std::size_t IndexX(int i, int j, int k) const {
    return static_cast<std::size_t>(i) + static_cast<std::size_t>(grid.nx() + 1) *
                                             (static_cast<std::size_t>(j) + static_cast<std::size_t>(grid.ny()) * static_cast<std::size_t>(k));
  }
  std::size_t IndexY(int i, int j, int k) const {
    return static_cast<std::size_t>(i) + static_cast<std::size_t>(grid.nx()) *
                                             (static_cast<std::size_t>(j) + static_cast<std::size_t>(grid.ny() + 1) * static_cast<std::size_t>(k));
  }
  std::size_t IndexZ(int i, int j, int k) const {
    return static_cast<std::size_t>(i) + static_cast<std::size_t>(grid.nx()) *
                                             (static_cast<std::size_t>(j) + static_cast<std::size_t>(grid.ny()) * static_cast<std::size_t>(k));
  }

  /// Discrete divergence of cell (i, j, k) in 1/s.
  double Divergence(int i, int j, int k) const;
  /// Largest |divergence| over the grid times the cell size over the largest
  /// face speed: 0 for an exactly divergence-free field.
  double RelativeMaxDivergence() const;
  /// Largest sum over the three axes of |u| dt / h among the cells, taking
  /// each cell's faster face per axis: the Courant number of a step dt.
  double MaxCourant(double dt_s) const;
};

}  // namespace auvmap
