#pragma once
/// \file
/// FlowField: a known ocean current u_W(p_W, t) (PAPER.md, Section III: the
/// flow is known; time-invariant in the paper).
///
/// Implementations are immutable after construction and thread safe for
/// concurrent queries. Outside their domain they return the value at the
/// nearest point of the domain unless they say otherwise.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "auvmap/common/face_velocities.hpp"
#include "auvmap/common/frames.hpp"
#include "auvmap/common/grid3.hpp"

namespace auvmap {

class FlowField {
 public:
  virtual ~FlowField() = default;
  /// Velocity in W (north, east, down), m/s, at p_W and time t_s.
  virtual Vector3 Velocity(const Vector3& p_W, double t_s) const = 0;
  /// True when Velocity does not depend on t_s.
  virtual bool IsTimeInvariant() const { return true; }
  /// Whether p_W is in water (false on land, where a flow read from an
  /// ocean-model file has none). Everywhere, unless a flow says otherwise.
  virtual bool IsWater(const Vector3& p_W) const {
    (void)p_W;
    return true;
  }
  /// The mean normal velocity through every face of `grid` at t_s. The
  /// default samples Velocity at the face centres (second-order accurate);
  /// flows with a stream function override it to return fluxes whose
  /// discrete divergence is exactly zero.
  virtual FaceVelocities OnFaces(const Grid3& grid, double t_s) const;
  /// One line for logs, e.g. "lid-driven cavity, Re 100, lid 1 m/s".
  virtual std::string Describe() const = 0;
};

/// The land among a grid's cells (1 = land, by the flow's IsWater at the
/// cell centre, in the grid's order); empty when every cell is water.
std::vector<std::uint8_t> LandOf(const FlowField& flow, const Grid3& grid);

/// A 2D incompressible flow in the horizontal plane given by a stream
/// function psi(x, y) (m^2/s), extruded in depth: u_north = d psi / d y,
/// u_east = -d psi / d x, u_down = 0. Its face velocities are differences of
/// psi at face corners, so their discrete divergence vanishes exactly.
class StreamFunctionFlow2D : public FlowField {
 public:
  /// psi at a horizontal point (z is ignored).
  virtual double StreamFunction(double x_north, double y_east) const = 0;
  FaceVelocities OnFaces(const Grid3& grid, double t_s) const override;
};

/// Uniform flow: the same velocity everywhere and always.
class UniformFlow final : public FlowField {
 public:
  /// \throws InputError when a component is not finite.
  explicit UniformFlow(const Vector3& u_W);
  Vector3 Velocity(const Vector3&, double) const override { return u_; }
  std::string Describe() const override;

 private:
  Vector3 u_;
};

/// Solid-body rotation about a vertical axis through (x_c, y_c) at rate
/// omega (rad/s, positive turning north toward east). A closed-form test
/// flow with a stream function.
class SolidBodyRotation final : public StreamFunctionFlow2D {
 public:
  SolidBodyRotation(double x_center, double y_center, double omega_rad_s);
  Vector3 Velocity(const Vector3& p_W, double t_s) const override;
  double StreamFunction(double x, double y) const override;
  std::string Describe() const override;

 private:
  double xc_, yc_, omega_;
};

}  // namespace auvmap
