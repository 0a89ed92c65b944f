#pragma once
/// \file
/// The one interface the agent's step plans through, implemented by both
/// planners: the lawnmower baseline (lawnmower.hpp) and the NMPC
/// (nmpc.hpp). The step hands a planner what it knows of its own vehicle
/// and of its peers (PlanRequest) and the map; the planner returns the
/// command for this step, its predicted path and what it did, as data
/// (PlanDecision). Neither reads a clock, a file or the network.
///
/// Frames and units: positions in the world NED frame (m), attitude as zyx
/// Euler angles (rad), body velocities nu_B = [u v w p q r] (m/s, rad/s),
/// times in mission seconds.
///
/// Thread safety: none; one planner per agent.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "auvmap/agent/vehicle_link.hpp"
#include "auvmap/common/field_map.hpp"
#include "auvmap/common/flow_field.hpp"
#include "auvmap/common/mission_weights.hpp"
#include "auvmap/common/scenario.hpp"
#include "auvmap/common/vehicle_model.hpp"

namespace auvmap::agent {

/// A peer's latest plan: where it will be at t0 + k ts, k = 0, 1, ...
struct PeerPath {
  std::uint16_t id = 0;
  double t0_s = 0.0, ts_s = 1.0;
  std::vector<Vector3> points;
};

/// What the step knows when it plans.
struct PlanRequest {
  std::uint64_t step = 0;
  double t_s = 0.0;                    ///< the navigation estimate's time
  Vector3 p_W = Vector3::Zero();       ///< estimated position, NED, m
  Matrix3 p_cov = Matrix3::Identity(); ///< its covariance, m^2
  Vector3 euler = Vector3::Zero();     ///< roll, pitch, yaw, rad
  Vector6 nu_B = Vector6::Zero();      ///< body velocities
  ActuatorState last_command;          ///< the command applied last
  std::vector<PeerPath> live_peers;    ///< plans of the peers within their lease
  /// Peers gone from the mission: those that said they left, and those not
  /// heard for the agent's gone_s after they had been (sorted, no repeats).
  std::vector<int> gone;
};

/// What a planner decided for one step.
struct PlanDecision {
  ActuatorState command;
  /// Setpoint mode, from a planner that plans them (the NMPC over the
  /// closed loop, the lawnmower's own autopilot targets); else the agent
  /// flies the path (SetpointsAlongPath).
  std::optional<Setpoints> setpoints;
  std::vector<Vector3> path;  ///< predicted positions at t + Ts, ..., t + Hp Ts
  std::string state;          ///< for the status, e.g. "lane 3 of 12" or "planning"
  bool solved = false;        ///< an optimisation ran (its time is solve_ms)
  double solve_ms = 0.0;
  bool fallback = false;      ///< the solve failed; the command holds course and depth
  bool attracted = false;     ///< the NMPC's flat-gain attraction was on
  std::string status;         ///< the solver's word, when it fell back
  std::vector<std::string> events;  ///< what changed, for the log (lanes re-split)
};

class Planner {
 public:
  virtual ~Planner() = default;
  virtual PlannerKind kind() const = 0;
  /// The command for this step over the map. Never throws for a bad solve.
  virtual PlanDecision Decide(const PlanRequest& request, const FieldMap& map) = 0;
  /// Takes the operator's weights and zones from the next plan on, or
  /// returns why they cannot be taken (nothing changes then).
  virtual std::optional<std::string> SetWeights(const mission::MissionWeights& w) = 0;
  /// One line for the start-up log: what the planner identified or built.
  virtual std::string Describe() const = 0;
};

/// What ends an NMPC solve besides convergence and its iteration count:
/// its wall-time budget (real time: a plan must be ready in time), or
/// nothing (lockstep: a plan then depends on its inputs alone, not on how
/// busy the machine is, so a mission's outcome depends on its seed alone).
enum class SolveLimit { kWallTime, kIterations };
/// "wall" or "iterations". \throws InputError naming `field` otherwise.
SolveLimit ParseSolveLimit(const std::string& field, const std::string& value);
const char* ToString(SolveLimit l);

/// What MakePlanner builds a planner from.
struct PlannerSetup {
  PlannerKind kind = PlannerKind::kNmpc;
  std::uint16_t vehicle_id = 1;
  double time_budget_s = 0.05;  ///< nmpc: wall time per solve, in (0, 10]
  SolveLimit solve_limit = SolveLimit::kWallTime;
  /// setpoints: the planner plans for the vehicle's autopilot.
  CommandMode command_mode = CommandMode::kActuators;
  /// \throws InputError naming the field when a rule is broken.
  void ValidateOrThrow() const;
};

/// The planner of the given kind for one vehicle of the scenario. \pre the
/// scenario, the model and the flow outlive the planner. \throws InputError
/// for an invalid setup or planner configuration.
std::unique_ptr<Planner> MakePlanner(const PlannerSetup& setup, const Scenario& s, const VehicleModel& model,
                                     const FlowField& flow);

}  // namespace auvmap::agent
