#include "auvmap/common/local_frame.hpp"

#include <cmath>

#include <GeographicLib/LocalCartesian.hpp>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/format.hpp"

namespace auvmap {

void GeodeticOrigin::ValidateOrThrow(const std::string& prefix) const {
  if (!(std::abs(lat_deg) <= 89.0))
    throw InputError(prefix + ".lat_deg = " + internal::FormatNumber(lat_deg) + ": must be in [-89, 89]");
  if (!(std::abs(lon_deg) <= 180.0))
    throw InputError(prefix + ".lon_deg = " + internal::FormatNumber(lon_deg) + ": must be in [-180, 180]");
}

struct LocalFrame::Impl {
  GeographicLib::LocalCartesian enu;
};

LocalFrame::LocalFrame(const GeodeticOrigin& origin) : origin_(origin) {
  origin_.ValidateOrThrow();
  impl_ = std::make_unique<Impl>(Impl{GeographicLib::LocalCartesian(origin.lat_deg, origin.lon_deg, 0.0)});
}

LocalFrame::~LocalFrame() = default;

Vector3 LocalFrame::ToNed(double lat_deg, double lon_deg, double depth_m) const {
  double east = 0.0, north = 0.0, up = 0.0;
  impl_->enu.Forward(lat_deg, lon_deg, 0.0, east, north, up);
  return Vector3(north, east, depth_m);
}

std::pair<double, double> LocalFrame::ToGeodetic(const Vector3& p_ned) const {
  // The point on the ellipsoid whose ToNed is p's north and east: it lies
  // below the tangent plane (up about -d^2 / (2 R) at a distance d), so
  // the plane's up is found by iterating (twice is exact to well below a
  // micrometre within 100 km).
  double lat = 0.0, lon = 0.0, h = 0.0, up = 0.0;
  for (int i = 0; i < 3; ++i) {
    impl_->enu.Reverse(p_ned.y(), p_ned.x(), up, lat, lon, h);
    double e = 0.0, n = 0.0;
    impl_->enu.Forward(lat, lon, 0.0, e, n, up);
  }
  return {lat, lon};
}

}  // namespace auvmap
