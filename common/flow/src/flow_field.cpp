#include "auvmap/common/flow_field.hpp"

#include <cmath>
#include <sstream>

#include "auvmap/common/demand.hpp"

namespace auvmap {

FaceVelocities FlowField::OnFaces(const Grid3& g, double t_s) const {
  FaceVelocities f(g);
  const Vector3& o = g.origin();
  const Vector3& h = g.spacing();
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i <= g.nx(); ++i)
        f.ux[f.IndexX(i, j, k)] = Velocity(o + Vector3(i * h[0], (j + 0.5) * h[1], (k + 0.5) * h[2]), t_s)[0];
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j <= g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i)
        f.uy[f.IndexY(i, j, k)] = Velocity(o + Vector3((i + 0.5) * h[0], j * h[1], (k + 0.5) * h[2]), t_s)[1];
  for (int k = 0; k <= g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i)
        f.uz[f.IndexZ(i, j, k)] = Velocity(o + Vector3((i + 0.5) * h[0], (j + 0.5) * h[1], k * h[2]), t_s)[2];
  return f;
}

FaceVelocities StreamFunctionFlow2D::OnFaces(const Grid3& g, double) const {
  FaceVelocities f(g);
  const Vector3& o = g.origin();
  const Vector3& h = g.spacing();
  // psi at the horizontal corner points, shared by every layer.
  const int cx = g.nx() + 1, cy = g.ny() + 1;
  std::vector<double> psi(static_cast<std::size_t>(cx) * static_cast<std::size_t>(cy));
  for (int j = 0; j < cy; ++j)
    for (int i = 0; i < cx; ++i)
      psi[static_cast<std::size_t>(i + cx * j)] = StreamFunction(o[0] + i * h[0], o[1] + j * h[1]);
  auto at = [&](int i, int j) { return psi[static_cast<std::size_t>(i + cx * j)]; };
  for (int k = 0; k < g.nz(); ++k) {
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i <= g.nx(); ++i) f.ux[f.IndexX(i, j, k)] = (at(i, j + 1) - at(i, j)) / h[1];
    for (int j = 0; j <= g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) f.uy[f.IndexY(i, j, k)] = -(at(i + 1, j) - at(i, j)) / h[0];
  }
  return f;
}

std::vector<std::uint8_t> LandOf(const FlowField& flow, const Grid3& grid) {
  std::vector<std::uint8_t> land(grid.size(), 0);
  bool any = false;
  for (std::size_t c = 0; c < grid.size(); ++c) {
    land[c] = flow.IsWater(grid.CellCenter(c)) ? 0 : 1;
    any = any || land[c] != 0;
  }
  if (!any) land.clear();
  return land;
}

UniformFlow::UniformFlow(const Vector3& u_W) : u_(u_W) {
  if (!u_.allFinite()) throw InputError("flow.velocity_m_s: must be finite");
}

std::string UniformFlow::Describe() const {
  std::ostringstream os;
  os << "uniform flow [" << u_[0] << ", " << u_[1] << ", " << u_[2] << "] m/s";
  return os.str();
}

SolidBodyRotation::SolidBodyRotation(double x_center, double y_center, double omega_rad_s)
    : xc_(x_center), yc_(y_center), omega_(omega_rad_s) {
  AUVMAP_DEMAND(std::isfinite(xc_) && std::isfinite(yc_) && std::isfinite(omega_));
}

Vector3 SolidBodyRotation::Velocity(const Vector3& p, double) const {
  return Vector3(-omega_ * (p[1] - yc_), omega_ * (p[0] - xc_), 0.0);
}

double SolidBodyRotation::StreamFunction(double x, double y) const {
  return -0.5 * omega_ * ((x - xc_) * (x - xc_) + (y - yc_) * (y - yc_));
}

std::string SolidBodyRotation::Describe() const {
  std::ostringstream os;
  os << "solid-body rotation at " << omega_ << " rad/s about (" << xc_ << ", " << yc_ << ")";
  return os.str();
}

}  // namespace auvmap
