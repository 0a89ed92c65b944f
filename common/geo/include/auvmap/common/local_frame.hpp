#pragma once
/// \file
/// The mission's local frame on the WGS84 ellipsoid: north and east metres
/// on the plane tangent at the scenario's geodetic origin, and depth below
/// the surface (NED). Latitudes and longitudes from a vehicle's navigation
/// or a GNSS fix come in here, and go out for the frontseat emulator.
/// GeographicLib's LocalCartesian does the geodesy. Pure: no I/O.

#include <memory>
#include <string>
#include <utility>

#include "auvmap/common/frames.hpp"

namespace auvmap {

/// Where the grid's NED origin lies on the Earth.
struct GeodeticOrigin {
  double lat_deg = 0.0;  ///< [-89, 89]: the tangent plane is not defined at a pole
  double lon_deg = 0.0;  ///< [-180, 180]
  /// \throws InputError naming the field, the value and the rule.
  void ValidateOrThrow(const std::string& prefix = "geodetic_origin") const;
};

class LocalFrame {
 public:
  /// \throws InputError for an invalid origin.
  explicit LocalFrame(const GeodeticOrigin& origin);
  ~LocalFrame();
  LocalFrame(const LocalFrame&) = delete;
  LocalFrame& operator=(const LocalFrame&) = delete;

  /// North, east (m, on the tangent plane) and the depth as given.
  Vector3 ToNed(double lat_deg, double lon_deg, double depth_m) const;
  /// Latitude and longitude (deg) of a point's north and east.
  std::pair<double, double> ToGeodetic(const Vector3& p_ned) const;
  const GeodeticOrigin& origin() const { return origin_; }

 private:
  struct Impl;
  GeodeticOrigin origin_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace auvmap
