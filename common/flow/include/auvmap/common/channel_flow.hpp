#pragma once
/// \file
/// The open 3D channel (PAPER.md, Section V, the turbulent case): a mean flow
/// entering the box at its south face (x = x0) and leaving at the north face,
/// plus seeded synthetic turbulence that is divergence-free by construction.
///
///     u_W(p, t) = U e_north + curl( D(y, z) A(p - U e_north t_c) ),
///     A(q) = sum_n a_n sin(k_n . q + phi_n),
///
/// with random wave vectors k_n (wavelengths around `length_scale_m`),
/// random amplitudes a_n, and a damping D(y, z) = sin(pi (y - y0) / W)
/// sin(pi (z - z0) / H) that vanishes on the side walls, the surface and the
/// bottom, so no water crosses them. The divergence of a curl is zero, so the
/// field is exactly incompressible; the rms of each fluctuation component is
/// about `turbulence_intensity` * U at the channel's core. With
/// `time_varying` the turbulence is frozen and carried with the mean flow
/// (t_c = t, Taylor's hypothesis); otherwise t_c = 0 and the flow is steady.
/// Immutable and thread safe.

#include <cstdint>
#include <vector>

#include "auvmap/common/flow_field.hpp"

namespace auvmap {

struct ChannelFlowConfig {
  double mean_speed_m_s = 0.5;
  double turbulence_intensity = 0.15;  ///< rms fluctuation / mean speed
  double length_scale_m = 12.0;        ///< typical eddy wavelength
  int modes = 48;
  bool time_varying = false;
  std::uint64_t seed = 1;
  Vector3 box_min_W = Vector3::Zero();       ///< channel corner (south, west, surface)
  Vector3 box_size_m = Vector3(84, 128, 32);  ///< length (north), width (east), depth

  void ValidateOrThrow(const std::string& prefix = "flow") const;
};

class ChannelFlow final : public FlowField {
 public:
  explicit ChannelFlow(const ChannelFlowConfig& config);
  Vector3 Velocity(const Vector3& p_W, double t_s) const override;
  bool IsTimeInvariant() const override { return !config_.time_varying; }
  std::string Describe() const override;

 private:
  struct Mode {
    Vector3 k, a;
    double phase;
  };
  ChannelFlowConfig config_;
  std::vector<Mode> modes_;
};

}  // namespace auvmap
