#pragma once
/// \file
/// Converters between the cores and the IDL types, shared by every process.
/// FromIdl functions reject what the IDL cannot rule out (sizes beyond the
/// IDL bounds, which Fast CDR does not enforce; inverted or empty ranges;
/// non-finite numbers), with a message naming the field, the value and the
/// rule; the measurement checks themselves are the core's
/// (CheckMeasurement in knowledge.hpp).

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "auvmapPubSubTypes.h"
#include "auvmap/common/anti_entropy.hpp"
#include "auvmap/common/comms.hpp"
#include "auvmap/common/field_map.hpp"
#include "auvmap/common/frames.hpp"
#include "auvmap/common/measurement_log.hpp"
#include "auvmap/common/mission_weights.hpp"
#include "auvmap/common/vehicle_model.hpp"

namespace auvmap::dds {

/// The upper triangle [xx, xy, xz, yy, yz, zz] of a symmetric 3x3 matrix.
std::array<double, 6> PackCovariance(const Matrix3& c);
/// The symmetric matrix of an upper triangle.
Matrix3 UnpackCovariance(const std::array<double, 6>& u);


template <typename T>
struct Parsed {
  std::optional<T> value;
  std::string error;  ///< set when value is empty
};

::auvmap::Measurement ToIdl(const PointMeasurement& m);
PointMeasurement FromIdl(const ::auvmap::Measurement& m);

::auvmap::Digest MakeDigest(std::uint16_t agent, std::uint64_t step, std::uint64_t checksum,
                            const std::vector<OriginSeq>& progress);
Parsed<std::vector<OriginSeq>> FromIdl(const ::auvmap::Digest& d);

::auvmap::RepairRequest MakeRequest(std::uint16_t requester, const RepairAsk& ask);
Parsed<std::vector<SeqSpan>> FromIdl(const ::auvmap::RepairRequest& r);

::auvmap::MeasurementBatch MakeBatch(std::uint16_t requester, std::uint16_t responder,
                                     const std::vector<PointMeasurement>& batch);
/// The batch's measurements (each still to be checked by the core).
Parsed<std::vector<PointMeasurement>> FromIdl(const ::auvmap::MeasurementBatch& b);

/// A peer's plan: its positions over its horizon.
struct PeerPlan {
  std::uint16_t agent = 0;
  std::uint64_t step = 0;
  double t0_s = 0.0, ts_s = 1.0;
  std::vector<Vector3> path;
  std::uint64_t measured_through = 0;  ///< its own measurements up to this seq were taken by `step`
};
::auvmap::PlannedPath MakePlan(std::uint16_t agent, std::uint64_t step, double t0_s, double ts_s,
                               const std::string& planner, const std::vector<Vector3>& path,
                               std::uint64_t measured_through = 0);
Parsed<PeerPlan> FromIdl(const ::auvmap::PlannedPath& p);

/// The operator's weights and zones (checked later by CheckWeights; here
/// only the IDL bounds).
Parsed<mission::MissionWeights> FromIdl(const ::auvmap::MissionWeights& w);
::auvmap::MissionWeights ToIdl(const mission::MissionWeights& w);

/// The comms model's link table (loss shares in [0, 1], a budget >= 0).
::auvmap::CommsLinks ToIdl(const LinkTable& t);
Parsed<LinkTable> FromIdl(const ::auvmap::CommsLinks& l);

::auvmap::ActuatorCommand MakeCommand(std::uint16_t vehicle, std::uint64_t step, const ActuatorState& c);


}  // namespace auvmap::dds
