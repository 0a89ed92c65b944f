#pragma once
/// \file
/// The lawnmower baseline (the naive search the paper compares against) and
/// the guidance and autopilots that fly a route.
///
/// Lanes. The vehicles that start nearest one grid layer share that layer;
/// its horizontal extent is cut into equal east-west strips, one per vehicle
/// in id order, and each strip into north-south lanes planner.lane_spacing_m
/// apart, flown back and forth (boustrophedon) at the layer's centre depth,
/// then again from the start. When a vehicle of the layer leaves the
/// mission (SetLive), the vehicles left re-split the layer among themselves
/// and each flies its new strip from the lane nearest to it, so the lost
/// vehicle's area is covered (and the area of one that comes back is given
/// back the same way). A vehicle cannot U-turn into a lane closer
/// than its turning circle (about 40 m for a REMUS 100 at 1.5 m/s), so the
/// lanes are flown in skip order: next the nearest unflown lane at least a
/// turning diameter away, else the farthest unflown one.
///
/// Guidance (Fossen 2021, ch. 12): line-of-sight along the current leg,
/// chi_d = atan2(leg) - atan(e / lookahead) with e the cross-track error;
/// the next waypoint is taken within acceptance_m or once passed.
/// The vehicle's autopilot (common autopilot.hpp) steers to chi_d and the
/// leg's depth; the propeller runs at the rpm that gives
/// planner.cruise_speed_m_s in still water.
///
/// Thread safety: none.

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "auvmap/agent/planner.hpp"
#include "auvmap/common/autopilot.hpp"
#include "auvmap/common/scenario.hpp"
#include "auvmap/common/vehicle_model.hpp"

namespace auvmap::agent {

struct GuidanceConfig {
  double lookahead_m = 8.0;
  double acceptance_m = 3.0;
};

/// What a planner decides for one step.
struct PlanOutput {
  ActuatorState command;
  Setpoints setpoints;        ///< what the command asks of the autopilot (setpoint mode flies these)
  std::vector<Vector3> path;  ///< predicted positions at t + Ts, ..., t + Hp Ts
  std::string state;          ///< e.g. "lane 3 of 12"
};

class Lawnmower : public Planner {
 public:
  /// `flow` (the agents' forecast, when it has land): each lane is flown
  /// over its longest stretch of water, lanes without water are dropped.
  /// \pre flow, when given, outlives the planner.
  /// \throws InputError when the vehicle id is not in the scenario.
  Lawnmower(const Scenario& s, std::uint16_t id, const VehicleModel& model, GuidanceConfig g = {},
            const FlowField* flow = nullptr);

  PlannerKind kind() const override { return PlannerKind::kLawnmower; }
  /// SetLive(request.gone, p_W), then Step; a re-split is reported as an
  /// event.
  PlanDecision Decide(const PlanRequest& request, const FieldMap& map) override;
  /// The lanes do not depend on the weights: they are always taken.
  std::optional<std::string> SetWeights(const mission::MissionWeights&) override { return std::nullopt; }
  /// The lanes' spacing, the cruise rpm and the turning diameter.
  std::string Describe() const override;

  const std::vector<Vector3>& route() const { return route_; }
  double cruise_rpm() const { return rpm_; }
  double turn_diameter_m() const { return turn_diameter_; }

  /// The layer's vehicles that are gone (left the mission, or silent for
  /// long): when the set of the others changes, the lanes are cut again
  /// among those left, starting from p_W. True when the route changed.
  bool SetLive(const std::vector<int>& gone, const Vector3& p_W);
  /// The vehicles the layer is currently split among (ids, sorted).
  const std::vector<int>& live() const { return live_; }

  /// The command for the navigation estimate (position p_W, attitude
  /// euler, body velocities nu); moves along the route.
  PlanOutput Step(const Vector3& p_W, const Vector3& euler, const Vector6& nu);

 private:
  void Build(const std::vector<int>& live, const Vector3* from);

  Autopilot autopilot_;
  GuidanceConfig g_;
  int id_ = 0;
  std::vector<int> mates_, live_;  // the layer's vehicles, and those its lanes are split among
  Vector3 lo_ = Vector3::Zero(), hi_ = Vector3::Zero();
  double spacing_ = 1.0, depth_ = 0.0;
  // The lane's stretch of water between n0 and n1 (north), none when the
  // lane is dry; [n0, n1] without land.
  std::optional<std::pair<double, double>> WaterSpan(double east, double n0, double n1) const;
  std::vector<Vector3> route_;
  const FlowField* flow_ = nullptr;  // for its land
  double step_n_ = 1.0;              // the grid's north spacing: where lanes are tested for water
  std::size_t next_ = 1;  // the waypoint being flown to
  double rpm_ = 0.0, speed_ = 1.0, ts_ = 1.0, turn_diameter_ = 0.0;
  int horizon_ = 15;
};

}  // namespace auvmap::agent
