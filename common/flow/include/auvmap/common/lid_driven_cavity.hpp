#pragma once
/// \file
/// The lid-driven cavity (PAPER.md, Section V, the vortex case): the steady
/// incompressible Navier-Stokes flow in a square cavity whose lid moves at a
/// constant speed, extruded in depth.
///
/// Solved at construction in non-dimensional form (side 1, lid speed 1,
/// Reynolds number Re = U L / nu) in stream-function/vorticity form on its
/// own (n x n)-node grid, independent of the map grid:
///
///     d omega / dt + u . grad omega = (1 / Re) lap omega,  lap psi = -omega,
///     u = d psi / d eta, v = -d psi / d xi,
///
/// second-order central differences, Thom's wall vorticity, explicit
/// pseudo-time marching with SOR for psi until the steady residual is below
/// 1e-7. Solutions are kept per (Re, n) for the process's lifetime, so
/// later constructions are free; given a source (MakeFlow passes the disk
/// cache of cavity_cache.hpp) psi is taken from it instead of solved, and
/// the flow is the same bit for bit either way. Thread safe.
///
/// Placement in the world: the cavity covers [x0, x0 + L] (north) x
/// [y0, y0 + L] (east); its lid is the north edge and moves east. Depth plays
/// no role. Outside the square the flow is that of the nearest wall point.
/// Accuracy: at Re = 100 and n = 65 the centreline velocities agree with
/// Ghia, Ghia and Shin (1982) within 0.006 of the lid speed (tested); the
/// solve takes about 0.7 s on one core.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "auvmap/common/flow_field.hpp"

namespace auvmap {

struct LidDrivenCavityConfig {
  double lid_speed_m_s = 1.0;
  double side_m = 40.0;       ///< side length L of the square cavity
  double reynolds = 100.0;    ///< Re = U L / nu (nu is an eddy viscosity at sea)
  int solver_nodes = 65;      ///< nodes per side of the solver's own grid
  double origin_north_m = 0.0;
  double origin_east_m = 0.0;

  /// \throws InputError naming the field, value and rule.
  void ValidateOrThrow(const std::string& prefix = "flow") const;
};

/// Where a solved stream function comes from: given Re and the nodes per
/// side, the n x n values of psi (node (a, b) at a + n b). The disk cache
/// (cavity_cache.hpp, in the I/O library) is one; without one the flow is
/// solved in memory.
using CavityPsiSource = std::function<std::vector<double>(double reynolds, int n)>;

namespace internal {
/// The non-dimensional steady solution on an n x n node grid.
struct CavitySolution {
  int n = 0;
  std::vector<double> psi, u, v;  // node (a, b) at index a + n * b; a along xi, b along eta
};
/// The steady stream function on the n x n nodes, solved.
std::vector<double> SolveCavityPsi(double reynolds, int n);
/// The solution of (Re, n): psi from `source` or solved, u and v from it;
/// kept per (Re, n) for the process's lifetime.
std::shared_ptr<const CavitySolution> SolveCavity(double reynolds, int n, const CavityPsiSource& source = {});
}  // namespace internal

class LidDrivenCavity final : public StreamFunctionFlow2D {
 public:
  /// \throws InputError when the config is invalid.
  explicit LidDrivenCavity(const LidDrivenCavityConfig& config, const CavityPsiSource& source = {});

  Vector3 Velocity(const Vector3& p_W, double t_s) const override;
  double StreamFunction(double x_north, double y_east) const override;
  std::string Describe() const override;

  /// Non-dimensional velocity (u along the lid, v toward the lid) at
  /// cavity coordinates (xi, eta) in [0, 1]^2, for checks against tables.
  std::pair<double, double> NonDimensionalVelocity(double xi, double eta) const;

 private:
  double Bilinear(const std::vector<double>& f, double xi, double eta) const;

  LidDrivenCavityConfig config_;
  std::shared_ptr<const internal::CavitySolution> solution_;
};

}  // namespace auvmap
