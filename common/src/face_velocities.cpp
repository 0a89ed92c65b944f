#include "auvmap/common/face_velocities.hpp"

#include <algorithm>
#include <cmath>

namespace auvmap {

FaceVelocities::FaceVelocities(const Grid3& g)
    : grid(g),
      ux(static_cast<std::size_t>(g.nx() + 1) * static_cast<std::size_t>(g.ny()) * static_cast<std::size_t>(g.nz()), 0.0),
      uy(static_cast<std::size_t>(g.nx()) * static_cast<std::size_t>(g.ny() + 1) * static_cast<std::size_t>(g.nz()), 0.0),
      uz(static_cast<std::size_t>(g.nx()) * static_cast<std::size_t>(g.ny()) * static_cast<std::size_t>(g.nz() + 1), 0.0) {}

double FaceVelocities::Divergence(int i, int j, int k) const {
  const Vector3& h = grid.spacing();
  return (ux[IndexX(i + 1, j, k)] - ux[IndexX(i, j, k)]) / h[0] +
         (uy[IndexY(i, j + 1, k)] - uy[IndexY(i, j, k)]) / h[1] +
         (uz[IndexZ(i, j, k + 1)] - uz[IndexZ(i, j, k)]) / h[2];
}

double FaceVelocities::RelativeMaxDivergence() const {
  double max_div = 0.0, max_u = 0.0;
  for (double v : ux) max_u = std::max(max_u, std::abs(v));
  for (double v : uy) max_u = std::max(max_u, std::abs(v));
  for (double v : uz) max_u = std::max(max_u, std::abs(v));
  for (int k = 0; k < grid.nz(); ++k)
    for (int j = 0; j < grid.ny(); ++j)
      for (int i = 0; i < grid.nx(); ++i) max_div = std::max(max_div, std::abs(Divergence(i, j, k)));
  if (max_u == 0.0) return 0.0;
  return max_div * grid.spacing().minCoeff() / max_u;
}

double FaceVelocities::MaxCourant(double dt_s) const {
  const Vector3& h = grid.spacing();
  double best = 0.0;
  for (int k = 0; k < grid.nz(); ++k)
    for (int j = 0; j < grid.ny(); ++j)
      for (int i = 0; i < grid.nx(); ++i) {
        const double c = std::max(std::abs(ux[IndexX(i, j, k)]), std::abs(ux[IndexX(i + 1, j, k)])) / h[0] +
                         std::max(std::abs(uy[IndexY(i, j, k)]), std::abs(uy[IndexY(i, j + 1, k)])) / h[1] +
                         std::max(std::abs(uz[IndexZ(i, j, k)]), std::abs(uz[IndexZ(i, j, k + 1)])) / h[2];
        best = std::max(best, c);
      }
  return best * dt_s;
}

}  // namespace auvmap
