#include "auvmap/dds/convert.hpp"

namespace auvmap::dds {

std::array<double, 6> PackCovariance(const Matrix3& c) {
  return {c(0, 0), c(0, 1), c(0, 2), c(1, 1), c(1, 2), c(2, 2)};
}

Matrix3 UnpackCovariance(const std::array<double, 6>& u) {
  Matrix3 c;
  c << u[0], u[1], u[2], u[1], u[3], u[4], u[2], u[4], u[5];
  return c;
}

}  // namespace auvmap::dds
