#include "auvmap/common/flow_stepper.hpp"

#include <cmath>

#include "auvmap/common/demand.hpp"

namespace auvmap {

FlowStepper::FlowStepper(const FlowField& flow, const Grid3& grid, double dt_s, const FieldMapConfig& config)
    : flow_(flow), dt_(dt_s) {
  AUVMAP_DEMAND(dt_s > 0.0 && std::isfinite(dt_s));
  if (flow_.IsTimeInvariant()) steady_.emplace(flow_.OnFaces(grid, 0.0), dt_, config);
}

PredictResult FlowStepper::Advance(FieldMap& map, double t_start_s) const {
  if (steady_) return map.Predict(*steady_);
  return map.Predict(flow_.OnFaces(map.grid(), t_start_s), dt_);
}

}  // namespace auvmap
