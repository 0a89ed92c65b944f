#pragma once
/// \file
/// Frame and unit conventions used everywhere in auvmap.
///
/// - World frame W: local NED. x points north, y east, z down, metres. The
///   origin is the scenario's chosen reference point at the surface.
/// - Body frame B: x forward, y starboard, z down (Fossen's convention).
/// - Attitude: zyx Euler angles (roll phi, pitch theta, yaw psi), radians,
///   rotation R_WB = Rz(psi) Ry(theta) Rx(phi).
/// - Velocities: nu_B = [u v w p q r] in the body frame; a flow velocity
///   u_W = [north east down] in m/s.
/// - Names carry their frame and unit when not SI in the world frame:
///   p_W (position in W), nu_B, heading_deg.
/// - Time: seconds of simulated mission time since mission start.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace auvmap {
using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;
}  // namespace auvmap
