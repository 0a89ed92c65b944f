// The local frame against the closed forms of the WGS84 ellipsoid's radii
// of curvature: near the origin a small step in latitude is M dphi metres
// north and one in longitude N cos(phi) dlambda east, with
// M = a (1 - e^2) / (1 - e^2 sin^2 phi)^1.5 and N = a / sqrt(1 - e^2 sin^2 phi).
#include "auvmap/common/local_frame.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "auvmap/common/demand.hpp"

namespace auvmap {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kA = 6378137.0;
constexpr double kF = 1.0 / 298.257223563;

TEST(LocalFrame, SmallStepsMatchTheEllipsoidsRadiiOfCurvature) {
  for (double lat0 : {0.0, 41.5, -33.9, 70.0}) {
    SCOPED_TRACE("origin latitude " + std::to_string(lat0));
    const LocalFrame frame(GeodeticOrigin{lat0, -70.67});
    const double e2 = kF * (2 - kF), s = std::sin(lat0 * kPi / 180);
    const double m = kA * (1 - e2) / std::pow(1 - e2 * s * s, 1.5);
    const double n = kA / std::sqrt(1 - e2 * s * s);
    const double dphi = 1e-4, dlam = 1e-4;  // about 11 m
    const Vector3 north = frame.ToNed(lat0 + dphi, -70.67, 2.0);
    EXPECT_NEAR(north.x(), m * dphi * kPi / 180, 1e-3);
    EXPECT_NEAR(north.y(), 0.0, 1e-6);
    EXPECT_EQ(north.z(), 2.0);
    const Vector3 east = frame.ToNed(lat0, -70.67 + dlam, 0.0);
    EXPECT_NEAR(east.y(), n * std::cos(lat0 * kPi / 180) * dlam * kPi / 180, 1e-3);
    EXPECT_NEAR(east.x(), 0.0, 1e-3);
  }
}

TEST(LocalFrame, ToGeodeticUndoesToNed) {
  const LocalFrame frame(GeodeticOrigin{41.525, -70.672});
  for (const Vector3& p : {Vector3(0, 0, 0), Vector3(120.5, -30.25, 3), Vector3(-5000, 8000, 10),
                           Vector3(40000, -60000, 0)}) {
    const auto [lat, lon] = frame.ToGeodetic(p);
    const Vector3 back = frame.ToNed(lat, lon, p.z());
    EXPECT_NEAR(back.x(), p.x(), 1e-6) << p.transpose();
    EXPECT_NEAR(back.y(), p.y(), 1e-6) << p.transpose();
  }
  const auto [lat0, lon0] = frame.ToGeodetic(Vector3::Zero());
  EXPECT_NEAR(lat0, 41.525, 1e-12);
  EXPECT_NEAR(lon0, -70.672, 1e-12);
}

TEST(LocalFrame, TheOriginsRules) {
  auto message = [](GeodeticOrigin o) {
    try {
      o.ValidateOrThrow();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message({41.5, -70.7}), "accepted");
  EXPECT_EQ(message({90.0, 0.0}), "geodetic_origin.lat_deg = 90: must be in [-89, 89]");
  EXPECT_EQ(message({0.0, std::nan("")}), "geodetic_origin.lon_deg = nan: must be in [-180, 180]");
}

}  // namespace
}  // namespace auvmap
