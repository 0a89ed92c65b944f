#pragma once
/// \file
/// FlowStepper: carries a FieldMap with a flow in steps of dt. A steady
/// flow's step (FlowStep: Courant numbers, sub-steps) is prepared once; a
/// time-varying flow is sampled on the map's faces at each step's start.
///
/// Thread safety: const methods only; one map per call.

#include <optional>

#include "auvmap/common/field_map.hpp"
#include "auvmap/common/flow_field.hpp"

namespace auvmap {

class FlowStepper {
 public:
  /// \pre dt_s > 0; the flow outlives the stepper.
  FlowStepper(const FlowField& flow, const Grid3& grid, double dt_s, const FieldMapConfig& config);

  /// Predicts the map over (t_start_s, t_start_s + dt]. \pre the map's grid
  /// and configuration are the stepper's.
  PredictResult Advance(FieldMap& map, double t_start_s) const;

  double dt_s() const { return dt_; }

 private:
  const FlowField& flow_;
  double dt_;
  std::optional<FlowStep> steady_;
};

}  // namespace auvmap
