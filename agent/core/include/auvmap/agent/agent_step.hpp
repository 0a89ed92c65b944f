#pragma once
/// \file
/// AgentStep: everything one vehicle's agent decides, as a pure core. The
/// process (agent/app) and the one-process mission benchmark feed it what
/// arrived since the last call (Arrivals) and carry out what it returns
/// (StepActions); it reads no clock, file or network itself.
///
/// One call of Step, in this order:
/// 1. the clock: the highest step seen so far is the mission's step k;
/// 2. navigation: the vehicle's latest estimate, every number finite
///    (else rejected, naming the field);
/// 3. own samples: each new one (sample seq above the last one taken,
///    across restarts) becomes the next own measurement (seq without
///    gaps), checked first (CheckMeasurement), signed by the hook when one
///    is set, applied to the map, and returned for the journal and then
///    the fleet, in that order;
/// 4. the fleet's measurements, live and repair batches, are checked and
///    applied once each; the new ones are returned for the journal (a
///    batch in one transaction);
/// 4a. with acoustic modems, what the modem heard (acoustic_path.hpp):
///    its measurements are held quantised (and not journaled: the exact
///    ones come at the next full link, and are journaled then), its plan
///    summaries count as peers' plans until their last waypoint's time; the
///    exact version of a measurement
///    held quantised replaces it, checked against the quantisation's bounds;
/// 5. peers' plans and statuses: a peer is live while its latest plan is
///    younger than lease_s (wall time), gone once it said it left or was
///    not heard for gone_s after it had been; the planner is told both;
/// 6. the operator's weights, newer revisions only, go to the planner at
///    the next plan, or are rejected with their reason;
/// 7. the map is advanced to step k; once the navigation of step k is
///    there and k is before the mission's last step, the planner plans
///    from it and the command and the plan for step k are returned; until
///    the clock moves the command is repeated every command_repeat_s (a
///    write before the simulator's reader matches is lost); in setpoint
///    mode the command is heading, depth and speed along the plan's path
///    (SetpointsAlongPath); while the command guard holds (vehicle_link.hpp)
///    no command goes, and the change is an event;
/// 7a. with acoustic modems, the frame for the modem when one of the
///    agent's slots begins within the clock's step;
/// 8. every status_period_s a status; every progress_every_s of mission
///    time the map's progress as an event (its share of the best attainable
///    information, what it holds); at the mission's last step an event,
///    and after linger_s more of gossip `finished`; with leave_at_s, at the
///    first clock step past it the state "left" and `finished` at once.
///
/// In lockstep (AgentStepConfig::lockstep; not with a comms model or
/// acoustic modems, which lose messages by design) the plan of step k
/// depends on the mission's seed alone, not on when messages arrive:
/// - peers' measurements of step k or later, and their plans of step k or
///   later, are held back until this agent's plan of that step is made;
/// - the plan of step k waits until every other vehicle of the scenario
///   that has not left has its plan of step k - 1 here and every one of
///   its own measurements that plan says were taken (its
///   measured_through); one that sends nothing for lease_s of wall time
///   is planned without (an event; it is awaited again from its next
///   plan);
/// - a peer is live while its latest plan is of step k - 1 or later (and
///   it is not planned without), and gone after gone_s of mission time
///   without a plan;
/// - at the mission's last step everything held back is taken.
///
/// Times: `now_s` is the process's monotonic wall time in seconds (the
/// benchmark passes mission time); mission times are those of the clock.
///
/// Thread safety: none.

#include <algorithm>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "auvmap/agent/acoustic_path.hpp"
#include "auvmap/agent/planner.hpp"
#include "auvmap/agent/vehicle_link.hpp"
#include "auvmap/common/knowledge.hpp"

namespace auvmap::agent {

/// The agent's own rules, with the defaults of `auvmap-agent`.
struct AgentStepConfig {
  int id = 1;                      ///< this vehicle's id, [1, 65534], a vehicle of the scenario
  double lease_s = 3.0;            ///< a peer without a plan for this long is not live (wall s)
  double gone_s = 60.0;            ///< a peer not heard for this long is gone: its lanes are taken over
  double linger_s = 5.0;           ///< gossip this long after the mission's last step
  double status_period_s = 1.0;    ///< one status this often
  double command_repeat_s = 0.2;   ///< repeat the step's command this often until the clock moves
  double progress_every_s = 60.0;  ///< mission seconds between the map's progress lines (0: none)
  /// Fault injection on the simulated clock (>= 0): the vehicle leaves the
  /// mission at this mission time, as if stopped there. Samples after it
  /// are not taken; at the first clock step past it the agent says it left
  /// and finishes (its peers take over its lanes). < 0: never.
  double leave_at_s = -1.0;
  /// What the vehicle takes: fin angles and rpm, or heading, depth and
  /// speed for its autopilot.
  CommandMode command_mode = CommandMode::kActuators;
  GuardConfig guard;
  AutopilotParams limits;     ///< the vehicle's setpoint limits (its vehicle file)
  double lookahead_m = 8.0;   ///< setpoint mode: the heading aims this far along the path
  /// Plan on a settled knowledge of the fleet (see the file comment).
  bool lockstep = false;
  /// \throws InputError naming the option, the value and the rule.
  void ValidateOrThrow() const;
  /// The same, and the id must be a vehicle of the scenario.
  void ValidateOrThrow(const Scenario& s) const;
};

/// The vehicle's navigation estimate for one step.
struct NavMessage {
  int vehicle_id = 0;
  std::uint64_t step = 0;
  double t_s = 0.0;
  Vector3 p_W = Vector3::Zero();
  Matrix3 p_cov = Matrix3::Identity();
  Vector3 euler_rad = Vector3::Zero();
  Vector6 nu_B = Vector6::Zero();
};

/// A sensor sample of the vehicle at its estimated position.
struct OwnSample {
  int vehicle_id = 0;
  std::uint64_t seq = 0;  ///< the sensor's, per vehicle from 1
  double t_s = 0.0;
  Vector3 p_W = Vector3::Zero();
  Matrix3 p_cov = Matrix3::Identity();
  double value = 0.0;
  double noise_variance = 0.0;
};

/// A peer's latest plan (from the fleet link, bounds already checked).
struct PeerPlanMessage {
  std::uint16_t agent_id = 0;
  std::uint64_t step = 0;
  double t0_s = 0.0, ts_s = 1.0;
  std::vector<Vector3> path;
  std::uint64_t measured_through = 0;  ///< its own measurements up to this seq were taken by `step`
};

/// A peer's status: only whether it said it left matters here.
struct PeerStatusMessage {
  std::uint16_t agent_id = 0;
  std::string state;
};

/// The operator's weights: the parsed set, or why it could not be parsed.
struct WeightsMessage {
  std::uint64_t revision = 0;
  std::optional<mission::MissionWeights> weights;
  std::string error;
};

/// What arrived since the last Step.
struct Arrivals {
  double now_s = 0.0;
  std::vector<std::uint64_t> clock_steps;
  std::vector<NavMessage> navs;
  std::vector<OwnSample> samples;
  std::vector<PointMeasurement> live;                  ///< the fleet's live measurements
  std::vector<std::vector<PointMeasurement>> batches;  ///< repair answers
  std::vector<PeerPlanMessage> plans;
  std::vector<PeerStatusMessage> statuses;
  std::vector<WeightsMessage> weights;
  /// The fleet authority's withdrawals, verified by the adapter (its
  /// signature, a newer revision): the withdrawn keys' measurements from
  /// their times on leave the map.
  std::vector<WithdrawalList> withdrawals;
  /// What the adapters refused before it reached the core (a message out
  /// of bounds, a forged signature): counted as rejects here.
  std::vector<std::string> rejects;
  /// The frontseat's latest state (drivers that talk to one).
  std::optional<FrontseatStatus> frontseat;
  /// What this vehicle's acoustic modem heard.
  std::vector<ModemHeard> acoustic;
};

/// An own measurement for the journal (with the sample it came from) and
/// then the fleet.
struct OwnMeasurement {
  PointMeasurement measurement;
  std::uint64_t sample_seq = 0;
};

struct CommandAction {
  std::uint64_t step = 0;
  ActuatorState command;
  bool repeat = false;  ///< the same command again
  std::optional<Setpoints> setpoints{};  ///< setpoint mode: what the vehicle's autopilot is to fly
};

struct PlanAction {
  std::uint64_t step = 0;
  double t0_s = 0.0, ts_s = 1.0;  ///< path[k] is where the vehicle will be at t0 + k ts
  std::vector<Vector3> path;
  PlannerKind planner = PlannerKind::kNmpc;
  PlanDecision decision;          ///< what the planner reported (solve time, fallback)
  std::uint64_t measured_through = 0;  ///< own measurements up to this seq taken by this step
};

/// The agent's status, as the fleet and the field server see it.
struct StatusReport {
  std::uint16_t agent_id = 0;
  std::uint64_t step = 0;
  double t_s = 0.0;
  std::uint64_t measurements_own = 0, measurements_peer = 0, rejected = 0;
  double last_solve_ms = 0.0;
  std::uint64_t solves = 0;
  std::optional<double> solve_ms_median, solve_ms_p99, solve_ms_max;
  std::string state;  ///< e.g. "planning, 4 peers live", at most 64 characters
};

struct LogEvent {
  enum class Level { kInfo, kWarn };
  Level level = Level::kInfo;
  std::string text;
};

/// What to do, in order: journal then publish `own`, journal `journal`,
/// write the command and the plan, send the status.
struct StepActions {
  std::vector<OwnMeasurement> own;
  std::vector<std::vector<PointMeasurement>> journal;  ///< the fleet's new ones, a transaction each
  /// The withdrawal list honoured this pass (its measurements stay in the
  /// journal; the journal keeps the list, so a replay leaves them out too).
  std::optional<WithdrawalList> withdrawals;
  std::optional<CommandAction> command;
  std::optional<PlanAction> plan;
  std::optional<StatusReport> status;
  std::vector<std::string> rejects;  ///< each counted; for the (rate-limited) log
  std::vector<LogEvent> events;
  std::optional<ModemSend> modem;  ///< a frame for the acoustic modem
  bool finished = false;  ///< the mission ended and the linger is over: stop
};

struct AgentCounters {
  std::uint64_t published = 0;  ///< own measurements made
  std::uint64_t rejected = 0;
  std::uint64_t fallbacks = 0;  ///< planner solves that fell back
  std::uint64_t clamped = 0;    ///< setpoints held within the vehicle's limits
  std::uint64_t held = 0;       ///< commands the guard held back
};

class AgentStep {
 public:
  /// Signs an own measurement before it is held (security on).
  using SignHook = std::function<void(PointMeasurement&)>;

  /// \pre the scenario and the flow outlive the core. \throws InputError
  /// when the config breaks a rule.
  AgentStep(const Scenario& s, const FlowField& flow, AgentStepConfig config, std::unique_ptr<Planner> planner,
            SignHook sign = {});

  /// After a restart: the journal's measurements are held again, own seqs
  /// continue after the highest, samples up to last_sample_seq are not
  /// taken again.
  void Restore(const std::vector<PointMeasurement>& journal, std::uint64_t last_sample_seq);

  /// One pass over what arrived (see the file comment).
  StepActions Step(const Arrivals& in);

  /// With security on: the acoustic batches' signing and checking (the
  /// origin's Ed25519 key, as for each measurement on the full-rate path).
  void SetBatchSigning(acoustic::BatchSigner signer, acoustic::BatchVerifier verifier);
  /// The acoustic path, when the scenario has modems.
  const AcousticPath* acoustic() const { return acoustic_ ? &*acoustic_ : nullptr; }

  /// Counts inputs an adapter refused after the step (repair requests out
  /// of bounds); the adapter logs them.
  void CountRejected(std::size_t n) { counters_.rejected += n; }

  /// The process was asked to stop: before the mission's end the agent
  /// says it left, so the others take over its lanes.
  void StopRequested();
  /// The status now, whatever the period (the last word).
  StatusReport Status(double now_s) const;

  /// True while this step's command waits for the navigation of the step
  /// (the loop then waits on navigation rather than on the clock).
  bool NavDue() const;
  /// The status line now ("planning, 4 peers live", "holding: ...").
  const std::string& state() const { return state_; }
  /// The mission step of the latest clock, or -1 before the first.
  long long clock_step() const { return clock_step_; }
  /// The clock's mission time (0 before the first clock step).
  double clock_t_s() const { return static_cast<double>(std::max(clock_step_, 0LL)) * s_.time_step_s; }

  const Knowledge& knowledge() const { return knowledge_; }
  const Planner& planner() const { return *planner_; }
  const AgentCounters& counters() const { return counters_; }
  std::uint64_t weights_revision() const { return weights_revision_; }
  /// Peers that said they left (until heard again).
  const std::set<int>& left() const { return left_; }

 private:
  struct Peer {
    PeerPlanMessage plan;
    double seen_s = 0.0;  // wall time of its latest plan
    // A plan summary heard over the acoustic path (seconds apart, not
    // within the wall-clock lease) counts until its last waypoint's time.
    double acoustic_until_s = -1.0;
  };

  void TakeClock(const std::vector<std::uint64_t>& steps);
  /// With leave_at_s: true once the clock is past it (the event once).
  bool LeaveIfDue(StepActions& out);
  void TakeNavigation(const std::vector<NavMessage>& navs, StepActions& out);
  void TakeOwnSamples(const std::vector<OwnSample>& samples, StepActions& out);
  void TakeFleetMeasurements(const Arrivals& in, StepActions& out);
  void TakeAcoustic(const Arrivals& in, StepActions& out);
  void ModemIfDue(StepActions& out);
  void ProgressIfDue(StepActions& out);
  void TakePeers(const Arrivals& in, StepActions& out);
  void TakeWeights(const std::vector<WeightsMessage>& weights, StepActions& out);
  void TakeWithdrawals(const std::vector<WithdrawalList>& lists, StepActions& out);
  void CommandIfDue(double now_s, StepActions& out);
  /// The command guard: drops the step's command while it holds.
  void Guard(double now_s, StepActions& out);
  void PlanStep(double now_s, StepActions& out);
  PlanRequest BuildRequest(double now_s) const;
  /// Lockstep: whether the fleet's step k - 1 is here (see the file
  /// comment); gives up on the missing ones after lease_s.
  bool Settled(double now_s, StepActions& out);
  /// Lockstep: whether a peer's message of `step` waits for this agent's
  /// plan of that step.
  bool HeldBack(std::uint64_t step) const;
  /// Lockstep: takes what was held back up to the step planned (all of it
  /// at the mission's end).
  void TakeHeldBack(double now_s, StepActions& out);
  bool Settling() const { return c_.lockstep && !acoustic_ && !s_.comms.enabled; }
  void TakePlan(const PeerPlanMessage& p, double now_s);
  void Reject(const std::string& why, StepActions& out);
  /// Accepts one measurement; true when the journal is to hold it (a new
  /// exact one, or the exact one that replaced a quantised one).
  bool Accept(const PointMeasurement& m, StepActions& out);
  int LivePeers(double now_s) const;
  bool Live(std::uint16_t peer_id, const Peer& peer, double now_s) const;

  const Scenario& s_;
  AgentStepConfig c_;
  std::uint16_t id_;
  Knowledge knowledge_;
  std::unique_ptr<Planner> planner_;
  SignHook sign_;
  std::uint64_t last_step_;  // the mission's last step: no command at or after it
  std::uint64_t last_sample_seq_ = 0;
  long long clock_step_ = -1, commanded_step_ = -1;
  std::optional<NavMessage> nav_;
  std::optional<double> nav_seen_s_;  // wall time the latest navigation came
  std::optional<FrontseatStatus> frontseat_;
  std::optional<std::string> holding_;  // why the guard holds commands
  ActuatorState applied_;
  std::optional<Setpoints> setpoints_;  // setpoint mode: the latest
  double last_command_s_ = 0.0, next_status_s_ = 0.0, finished_at_s_ = -1.0;
  std::map<std::uint16_t, Peer> peers_;
  // Lockstep: peers' measurements and plans of steps not yet planned, the
  // peers planned without until their next plan, and since when (wall s)
  // the plan waits.
  std::vector<PointMeasurement> held_back_;
  std::vector<PeerPlanMessage> plans_ahead_;
  std::set<std::uint16_t> silent_;
  double settling_since_s_ = -1.0;
  std::set<int> left_;
  std::uint64_t weights_revision_ = 0;
  std::vector<double> solve_ms_;
  double last_solve_ms_ = 0.0;
  std::string state_ = "waiting";
  bool left_mission_ = false;  // leave_at_s passed
  double next_progress_s_ = 0.0;  // mission time of the next progress line
  std::optional<AcousticPath> acoustic_;
  AgentCounters counters_;
};

}  // namespace auvmap::agent
