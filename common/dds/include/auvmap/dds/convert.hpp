#pragma once
/// \file
/// Converters shared by every process: covariance packing and the checks a
/// received position covariance must pass.

#include <array>
#include <string>

#include "auvmap/common/frames.hpp"

namespace auvmap::dds {

/// The upper triangle [xx, xy, xz, yy, yz, zz] of a symmetric 3x3 matrix.
std::array<double, 6> PackCovariance(const Matrix3& c);
/// The symmetric matrix of an upper triangle.
Matrix3 UnpackCovariance(const std::array<double, 6>& u);

}  // namespace auvmap::dds
