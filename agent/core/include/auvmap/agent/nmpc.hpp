#pragma once
/// \file
/// The NMPC planner (PAPER.md eq. 12-17), solved with Ceres.
///
/// Prediction model. A reduced model of the same vehicle, identified from
/// the full 6-DOF model (VehicleModel) when the planner is built: at the
/// cruise rpm the speed through the water is U, the yaw rate follows the
/// rudder as a first-order (Nomoto) response r' = (K_r delta_r - r) / T_r,
/// the vertical speed follows the stern planes as w' = (K_z delta_s - w) /
/// T_z, and the vehicle moves with the water:
///
///     x' = U cos(psi) + u_c(p),  y' = U sin(psi) + v_c(p),  z' = w,
///
/// with the scenario's flow at the predicted position (sampled at the cell
/// centres, read trilinearly; integrated by the midpoint rule at Ts / 4). K_r, T_r, K_z and T_z come from step responses of the full
/// model; the tests check the reduced path against the full model's.
///
/// In setpoint mode (closed_loop) the model is the vehicle's closed loop:
/// the blocks are heading and depth setpoints, the rudder is the
/// autopilot's heading law on them, clamped to its limit (the vehicle
/// file's gains: delta_r = kp (psi_sp - psi) - kd r, the error wrapped),
/// driving the same Nomoto yaw (its steady rate at most the full model's
/// turn at full rudder, U / R), and the vertical speed follows the depth
/// law's pitch reference as a first-order response, w' = (W sin(clamp(kz
/// (z_sp - z), max_pitch)) / sin(max_pitch) - w) / T_w, W and T_w
/// identified from the full model flying its autopilot. The heading
/// setpoints lie within pi of the present heading, the depth setpoints
/// within the autopilot's depth limits; the command is the first block's
/// setpoints at the cruise speed.
///
/// Decision variables: rudder and stern-plane angles held over Nc = min(Hp,
/// 15) blocks of the horizon (move blocking; with Hp = 15 one block per
/// step), the propeller at the cruise rpm. Bounds are Ceres parameter
/// bounds: every angle within its hard limit (eq. 9), and the first block,
/// the command that is applied, also within the rate limit of the last
/// applied command (eq. 10). Later blocks' rate limits are soft.
///
/// Cost (eq. 15), as squared residuals (Ceres' least-squares form):
/// - information (eq. 12-13): per step sqrt(alpha_info) (1 - g(p_k)), g
///   what a sample would bring over what it brings to an unknown cell,
///   read at the point the water at p_k came from (so the map moves with
///   the flow) by bicubic interpolation of the map layers. By default
///   (planner.gain: information) the region information it adds, each cell
///   counted up to the sensor's accuracy: min(1/B + 1/R, 1/R) - min(1/B,
///   1/R), i.e. 1/R - 1/B above B = R and nothing below, the mission's own
///   measure; a cell half known is worth half an unknown one. With
///   planner.gain: variance, the variance removed, B^2 / (B + R), which
///   values a cell at twice the sensor's variance at a twentieth of an
///   unknown one, so the fleet explores first and leaves cells short of
///   the sensor's accuracy. Either way cells known to the sensor's
///   accuracy give nothing; the uncapped sum of 1/B would reward lingering
///   (PAPER.md, Pitfalls);
/// - diminishing returns: g at p_k is multiplied by 1 - alpha_self
///   exp(-d^2 / 2 f^2) for each own point three or more steps earlier and
///   by 1 - alpha_peer exp(...) for each point of the live peers' latest
///   plans (f: the sensor footprint, a cell and the position sigma), so a
///   revisit or a peer's cell is worth less;
/// - repulsion (eq. 14): sqrt(alpha_coll) / d to each peer at the same time,
///   so the squares sum to alpha_coll / d^2;
/// - soft constraints (eq. 17c-d): sqrt(rho) times the slack of staying in
///   the region, above the seabed, below the surface margin, and apart from
///   the peers by the safety distance; and a terminal one: the point a
///   turning radius ahead of the horizon's end must be in the region too,
///   so the vehicle keeps room to turn (its turning circle is wider than a
///   horizon's travel near a wall);
/// - communication range (off by default): per step sqrt(alpha_comms)
///   times how far p_k lies beyond comms_range_m of its nearest contact,
///   each live peer where its plan has it at that time (the plan's point
///   nearest in time): without a surface gateway every live peer; with one
///   (the comms model's shore station) the gateway and the peers that
///   reach it without this vehicle (within range of it, or of such a peer),
///   so each vehicle keeps a chain of acoustic links to the shore;
/// - control effort: changes between blocks.
/// Operator zones (MissionWeights): an area of high interest multiplies the
/// gain of its cells by 1 + alpha_zone weight (the layers are then scaled
/// back to at most 1), and while it still holds gain the vehicle nearest to
/// it draws its horizon's end to it (the gain's gradient reaches only a
/// footprint from the path, so an area a few metres off would go unseen);
/// a forbidden zone is a soft constraint, sqrt(rho)
/// times how far a predicted point is inside it. alpha_info, alpha_coll and
/// alpha_comms from the latest weights replace the scenario's.
/// When the predicted gain is flat (the mean g of the warm start below
/// flat_gain for flat_for_steps solves in a row; a shorter dip, crossing
/// a track already measured, passes by itself) the horizon's end is drawn
/// toward the remaining unknown: the cell with g > 0.5 this vehicle
/// reaches by the shortest turn and run (TurnThenStraightLength, from its
/// heading), among those it reaches
/// sooner than any peer from its planned end and heading, or rather the
/// gain-weighted centre of the cells with g > 0.3 within two turning radii
/// of it; and the horizon grows to flat_horizon_steps (the paper's fix for
/// the final stage: a longer horizon and an attraction toward the remaining
/// high-variance water). Nearest by straight distance would often pick
/// water behind the vehicle, which costs it a loop of its turning circle.
///
/// Water that stays: an open flow carries what is measured out of the
/// grid, and a vehicle that moves every way through the water alike drifts
/// with it to the outflow, where what it measures leaves at once. So each
/// cell's residence (how long its water stays in the grid, traced forward
/// with the flow, at most the mission's duration) is known to the planner, and when the
/// water around the vehicle stays less than stay_below of the longest stay
/// of any water, the horizon's end is drawn to water that stays: among the
/// cells whose water stays at least 0.85 of the longest and that will
/// still hold gain when the vehicle gets there (read where that water is
/// now, upstream by the current times the travel), the one it reaches by
/// the shortest turn and run, unless a peer whose planned end lies within
/// four turning radii of it reaches it sooner (so the vehicles spread along
/// the inflow); then the gain-weighted centre of such cells within two
/// turning radii of it. The pull, sqrt(alpha_stay) times the end's
/// distance per horizon's travel, holds until the vehicle is in water that
/// stays 0.85 of the longest. In a closed basin all water stays (every
/// residence the mission's duration), so it never acts there.
///
/// Solving: Levenberg-Marquardt on the dense Jacobian (automatic
/// differentiation), warm-started from the previous solution shifted one
/// step, for at most max_iterations and, in real time, within
/// time_budget_s: when the time runs out the best solution so far is used
/// (in lockstep, SolveLimit::kIterations, the time does not end a solve, so
/// the plan depends on its inputs alone). A failed or non-finite solve falls back to holding course
/// and depth (zero fins, cruise rpm, within the rate limits), reported in
/// the result.
///
/// Thread safety: none; one planner per agent.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "auvmap/agent/planner.hpp"
#include "auvmap/common/mission_weights.hpp"
#include "auvmap/common/field_map.hpp"
#include "auvmap/common/flow_field.hpp"
#include "auvmap/common/scenario.hpp"
#include "auvmap/common/vehicle_model.hpp"

namespace auvmap::agent {

/// The reduced prediction model, identified from the full one.
struct ReducedModel {
  double speed_m_s = 1.0;
  double rpm = 0.0;
  double yaw_gain = 0.1;      ///< steady yaw rate per rudder angle, 1/s
  double yaw_tau_s = 1.0;
  double heave_gain = 1.0;    ///< steady vertical speed per stern angle, m/s per rad (positive down)
  double heave_tau_s = 1.0;
  double turn_radius_m = 20.0;  ///< the full model's steady turn at full rudder
  /// The closed depth loop: the vertical speed with the pitch reference
  /// at its limit, and its time constant.
  double dive_speed_m_s = 0.3;
  double dive_tau_s = 2.0;
  AutopilotParams autopilot;  ///< the vehicle's autopilot (gains and limits)
  /// \pre cruise_speed_m_s reachable by the vehicle.
  static ReducedModel Identify(const VehicleModel& model, double cruise_speed_m_s);
};

/// The length of the shortest path from p0, heading psi (rad, from north
/// toward east), to `target` for a vehicle that turns on circles of
/// `radius` (m) and runs straight: a turn toward the target, then a straight
/// run (Dubins's path to a point with a free final heading), horizontally,
/// plus the depth difference. A target inside both turning circles (just
/// beside the vehicle) cannot be reached that way; it is given a full
/// circle plus the straight distance. \pre radius > 0.
double TurnThenStraightLength(const Vector3& p0, double psi, double radius, const Vector3& target);

struct NmpcConfig {
  int horizon_steps = 15;      ///< Hp
  double sample_time_s = 1.0;  ///< Ts
  double alpha_info = 1.0;
  double alpha_coll = 10.0;
  double alpha_self = 0.8;  ///< in [0, 1]: the share of a revisited cell's gain lost
  double alpha_peer = 0.9;  ///< in [0, 1]: the share of a peer's planned cell's gain lost
  double alpha_attract = 0.2;
  double rho = 100.0;
  double effort = 0.05;
  double safety_distance_m = 4.0;
  /// The communication-range layer (PlannerConfig::alpha_comms): 0 is off.
  double alpha_comms = 0.0;
  /// Its range; 0 takes the scenario's comms.range_m when the comms model
  /// is on (else the layer stays off).
  double comms_range_m = 0.0;
  /// The surface gateway, a contact at every step (planner.comms_gateway_m);
  /// the planner takes the comms model's shore station when this is unset.
  std::optional<Vector3> comms_gateway;
  double min_depth_m = 0.5;        ///< keep this far below the surface
  double seabed_margin_m = 1.0;    ///< and this far above the seabed
  double region_margin_m = 1.0;    ///< and this far inside the grid's sides
  /// And this far inside the grid's top and bottom faces: a sample taken
  /// outside the grid is lost, and a vehicle holds depth only to a few
  /// tenths of a metre while it turns.
  double depth_margin_m = 0.25;
  double flat_gain = 0.1;
  /// While the gain is flat, the horizon grows to this many steps (the
  /// same blocks, each held longer), so the gain term sees water a turning
  /// circle away; 0 or <= horizon_steps keeps Hp.
  int flat_horizon_steps = 30;
  /// The gain must have been flat for this many solves in a row (>= 1).
  int flat_for_steps = 5;
  /// Water that stays (see the file comment): the pull's weight (0 is
  /// off) and the share of the longest stay below which it starts.
  double alpha_stay = 3.0;
  double stay_below = 0.6;
  double time_budget_s = 0.05;
  int max_iterations = 30;
  /// kIterations: the wall budget does not end a solve (see SolveLimit).
  SolveLimit solve_limit = SolveLimit::kWallTime;
  /// The gain layer: the region information a sample adds (capped at the
  /// sensor's accuracy) or the variance it removes; see the file comment.
  enum class Gain { kInformation, kVariance };
  Gain gain = Gain::kInformation;
  /// Setpoint mode: plan heading and depth setpoints over the vehicle's
  /// closed loop (see the file comment).
  bool closed_loop = false;
  /// From the scenario's planner section.
  static NmpcConfig From(const PlannerConfig& p);
};

struct NmpcInput {
  double t_s = 0.0;
  Vector3 p_W = Vector3::Zero();  ///< estimated position
  double psi = 0.0;                ///< heading, rad
  double yaw_rate = 0.0;           ///< r, rad/s
  double heave_rate = 0.0;         ///< vertical speed, m/s, positive down
  double position_sigma_m = 0.5;   ///< for the footprint
  ActuatorState last_command;
  std::vector<PeerPath> peers;     ///< live peers only

  /// The input for a step's request: heading and yaw rate from the
  /// attitude and nu_B, the vertical speed in NED, the footprint's sigma
  /// from the horizontal position variances.
  static NmpcInput From(const PlanRequest& r);
};

struct NmpcResult {
  ActuatorState command;
  std::optional<Setpoints> setpoints;  ///< closed loop: what the autopilot is to fly
  std::vector<Vector3> path;   ///< predicted positions at t + Ts, ..., t + Hp Ts
  int iterations = 0;
  double solve_ms = 0.0;
  double cost = 0.0;
  double predicted_gain = 0.0;  ///< mean g along the path, in [0, 1]
  bool fallback = false;
  bool attracted = false;       ///< an attraction (flat gain, area of interest, water that stays) was on
  std::string status;
};

class NmpcPlanner : public Planner {
 public:
  /// \pre the flow outlives the planner. \throws InputError for an invalid
  /// configuration (horizon, weights).
  NmpcPlanner(const Scenario& s, const VehicleModel& model, const FlowField& flow, NmpcConfig config);
  ~NmpcPlanner() override;

  PlannerKind kind() const override { return PlannerKind::kNmpc; }
  /// Plan() on NmpcInput::From(request).
  PlanDecision Decide(const PlanRequest& request, const FieldMap& map) override;
  /// The reduced model it identified.
  std::string Describe() const override;

  const ReducedModel& reduced() const { return reduced_; }
  /// How long the water at the cell nearest to p_W stays in the grid (s,
  /// at most the mission's duration, or an hour), as the water-that-stays
  /// pull sees it; 0 on land or before the first plan of an unsteady flow.
  double ResidenceAt(const Vector3& p_W) const;
  const NmpcConfig& config() const { return c_; }

  /// Replaces the weights and zones (checked by CheckWeights; an
  /// unacceptable set is refused and its reason returned).
  std::optional<std::string> SetWeights(const mission::MissionWeights& w) override;
  const mission::MissionWeights& weights() const { return weights_; }

  /// Plans from the current state over the map; never throws for a bad
  /// solve (see the file comment).
  NmpcResult Plan(const NmpcInput& in, const FieldMap& map);

  /// Positions of the reduced model under a block sequence
  /// [dr_0, ds_0, dr_1, ds_1, ...], or in closed loop [psi_sp_0, z_sp_0,
  /// ...] (tests, warm starts).
  std::vector<Vector3> Rollout(const NmpcInput& in, const std::vector<double>& blocks, int horizon_steps = 0);

  /// What a path would bring, with diminishing returns: sequential
  /// measurement updates (eq. 5) of the map's variances at the path's
  /// points with a Gaussian footprint, summing the variance removed. (The
  /// information 1/B gained would reward revisits, PAPER.md, Pitfalls.)
  static double PathVarianceReduction(const FieldMap& map, const std::vector<Vector3>& path, double noise_variance,
                                double footprint_sigma_m);

  /// The same updates, summing the region information they add (each
  /// cell counted up to 1 / noise_variance, eq. 12): the measure of the
  /// default gain.
  static double PathInformationGain(const FieldMap& map, const std::vector<Vector3>& path, double noise_variance,
                                    double footprint_sigma_m);

  int blocks() const { return blocks_; }

  struct Impl;  // the map's gain layers and the vehicle's limits (private to nmpc.cpp)

 private:
  std::unique_ptr<Impl> impl_;
  NmpcConfig c_;
  ReducedModel reduced_;
  int blocks_ = 15;
  std::vector<double> warm_;  // last solution's blocks
  int flat_count_ = 0;  // solves in a row with a flat gain
  bool seeking_ = false;  // drawn to water that stays
  mission::MissionWeights weights_;
};

}  // namespace auvmap::agent
