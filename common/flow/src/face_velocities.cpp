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
  const double ix = 1.0 / h[0], iy = 1.0 / h[1], iz = 1.0 / h[2];
  const int nx = grid.nx();
  double best = 0.0;
  for (int k = 0; k < grid.nz(); ++k)
    for (int j = 0; j < grid.ny(); ++j) {
      // One row at a time, so the loop over i vectorises.
      const double* x = &ux[IndexX(0, j, k)];
      const double* y0 = &uy[IndexY(0, j, k)];
      const double* y1 = &uy[IndexY(0, j + 1, k)];
      const double* z0 = &uz[IndexZ(0, j, k)];
      const double* z1 = &uz[IndexZ(0, j, k + 1)];
      for (int i = 0; i < nx; ++i) {
        const double c = std::max(std::abs(x[i]), std::abs(x[i + 1])) * ix +
                         std::max(std::abs(y0[i]), std::abs(y1[i])) * iy +
                         std::max(std::abs(z0[i]), std::abs(z1[i])) * iz;
        best = std::max(best, c);
      }
    }
  return best * dt_s;
}

}  // namespace auvmap
