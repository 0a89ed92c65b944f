// AgentStep without DDS: what arrives becomes what to do. Own samples
// become measurements with the next seq, bad navigation is rejected with
// its field, peers lapse after the lease and are gone after gone_s, a
// leaving peer's lanes are re-split, weights reach the planner at the next
// plan, and a planner's fallback is counted.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "auvmap/common/config_files.hpp"
#include "auvmap/agent/agent_step.hpp"
#include "auvmap/agent/lawnmower.hpp"
#include "auvmap/common/demand.hpp"
#include "auvmap/common/source_dir.hpp"

namespace auvmap::agent {
namespace {

Scenario Small() {
  return ParseScenario(R"(
name: small
duration_s: 60
grid: {cells: [30, 30, 2], origin_m: [0, 0, 2]}
map: {prior_mean: 10, prior_variance: 1, process_noise: 1.0e-4}
flow: {kind: uniform, velocity_m_s: [0.1, 0.05, 0]}
planner: {kind: lawnmower, lane_spacing_m: 4}
vehicles:
  - {id: 1, start_m: [5, 5, 2.5]}
  - {id: 2, start_m: [5, 15, 2.5]}
  - {id: 3, start_m: [5, 25, 2.5]}
)");
}

/// A planner that records what it was asked and answers as told.
class RecordingPlanner : public Planner {
 public:
  struct Log {
    std::vector<PlanRequest> requests;
    std::vector<double> information;  ///< the map's total information at each plan
    std::vector<mission::MissionWeights> weights;
    bool fallback = false;
    std::optional<std::string> refuse_weights;
  };
  explicit RecordingPlanner(Log& log) : log_(log) {}
  PlannerKind kind() const override { return PlannerKind::kNmpc; }
  PlanDecision Decide(const PlanRequest& r, const FieldMap& map) override {
    log_.requests.push_back(r);
    log_.information.push_back(map.RegionInformation(1e-12));
    PlanDecision d;
    d.command = ActuatorState{0.1, -0.05, 900.0};
    d.path = {r.p_W + Vector3(1, 0, 0), r.p_W + Vector3(2, 0, 0)};
    d.state = log_.fallback ? "fallback" : "planning";
    d.solved = true;
    d.solve_ms = 5.0;
    d.fallback = log_.fallback;
    d.status = log_.fallback ? "no convergence" : "";
    return d;
  }
  std::optional<std::string> SetWeights(const mission::MissionWeights& w) override {
    if (log_.refuse_weights) return log_.refuse_weights;
    log_.weights.push_back(w);
    return std::nullopt;
  }
  std::string Describe() const override { return "recording"; }

 private:
  Log& log_;
};

struct Fixture {
  Scenario s = Small();
  std::unique_ptr<FlowField> flow = MakeFlow(s);
  RecordingPlanner::Log log;
  AgentStepConfig config;
  std::unique_ptr<AgentStep> core;
  explicit Fixture(int id = 1, bool lockstep = false) {
    config.id = id;
    config.lockstep = lockstep;
    core = std::make_unique<AgentStep>(s, *flow, config, std::make_unique<RecordingPlanner>(log));
  }
};

NavMessage Nav(std::uint64_t step, int id = 1) {
  NavMessage n;
  n.vehicle_id = id;
  n.step = step;
  n.t_s = static_cast<double>(step);
  n.p_W = Vector3(5.0 + 0.5 * static_cast<double>(step), 5.0, 2.5);
  n.p_cov = Matrix3::Identity() * 0.25;
  return n;
}

OwnSample Sample(std::uint64_t seq, int id = 1) {
  OwnSample o;
  o.vehicle_id = id;
  o.seq = seq;
  o.t_s = static_cast<double>(seq) - 0.5;
  o.p_W = Vector3(5.0 + 0.5 * static_cast<double>(seq), 5.0, 2.5);
  o.p_cov = Matrix3::Identity() * 0.25;
  o.value = 10.2;
  o.noise_variance = 0.01;
  return o;
}

/// The arrivals of mission step k at wall time now: the clock and the nav.
Arrivals StepOf(std::uint64_t k, double now) {
  Arrivals in;
  in.now_s = now;
  in.clock_steps = {k};
  in.navs = {Nav(k)};
  return in;
}

PeerPlanMessage PlanOf(std::uint16_t id, std::uint64_t step) {
  return PeerPlanMessage{id, step, static_cast<double>(step) + 1.0, 1.0, {Vector3(5, 15, 2.5), Vector3(6, 15, 2.5)}};
}

TEST(AgentStep, ASampleBecomesTheNextSeqMeasurementForJournalAndFleet) {
  Fixture f;
  Arrivals in = StepOf(0, 0.0);
  in.samples = {Sample(1), Sample(2), Sample(2, 2)};  // the last is another vehicle's
  const StepActions a = f.core->Step(in);
  ASSERT_EQ(a.own.size(), 2u);
  EXPECT_EQ(a.own[0].measurement.origin, 1);
  EXPECT_EQ(a.own[0].measurement.seq, 1u);
  EXPECT_EQ(a.own[1].measurement.seq, 2u);
  EXPECT_EQ(a.own[1].sample_seq, 2u);
  EXPECT_EQ(a.own[1].measurement.value, 10.2);
  EXPECT_EQ(f.core->knowledge().log().size(), 2u);  // held at once
  // A sample taken already is not made again; a bad one takes no seq.
  Arrivals again = StepOf(0, 0.1);
  OwnSample bad = Sample(4);
  bad.noise_variance = -1.0;
  again.samples = {Sample(2), Sample(3), bad, Sample(5)};
  const StepActions b = f.core->Step(again);
  ASSERT_EQ(b.own.size(), 2u);
  EXPECT_EQ(b.own[0].measurement.seq, 3u);
  EXPECT_EQ(b.own[1].measurement.seq, 4u);  // no gap for the rejected sample
  EXPECT_EQ(b.own[1].sample_seq, 5u);
  ASSERT_EQ(b.rejects.size(), 1u);
  EXPECT_NE(b.rejects[0].find("noise_variance = -1"), std::string::npos) << b.rejects[0];
}

TEST(AgentStep, AfterARestartOwnSeqsAndSamplesContinue) {
  Fixture f;
  PointMeasurement held;
  held.origin = 1;
  held.seq = 7;
  held.t_s = 6.5;
  held.p_W = Vector3(8, 5, 2.5);
  held.p_cov = Matrix3::Identity() * 0.25;
  held.value = 10.0;
  held.noise_variance = 0.01;
  f.core->Restore({held}, 9);
  Arrivals in = StepOf(9, 0.0);
  in.samples = {Sample(9), Sample(10)};
  const StepActions a = f.core->Step(in);
  ASSERT_EQ(a.own.size(), 1u);
  EXPECT_EQ(a.own[0].measurement.seq, 8u);
  EXPECT_EQ(a.own[0].sample_seq, 10u);
}

TEST(AgentStep, OwnMeasurementsAreSignedBeforeTheyAreHeld) {
  Fixture f;
  AgentStep core(f.s, *f.flow, f.config, std::make_unique<RecordingPlanner>(f.log),
                 [](PointMeasurement& m) { m.signature.fill(0x5a); });
  Arrivals in = StepOf(0, 0.0);
  in.samples = {Sample(1)};
  const StepActions a = core.Step(in);
  ASSERT_EQ(a.own.size(), 1u);
  EXPECT_TRUE(IsSigned(a.own[0].measurement));
  ASSERT_NE(core.knowledge().log().Find(1, 1), nullptr);
  EXPECT_EQ(core.knowledge().log().Find(1, 1)->signature[63], 0x5a);
}

TEST(AgentStep, NonFiniteNavigationIsRejectedNamingItsField) {
  Fixture f;
  Arrivals in = StepOf(3, 0.0);
  in.navs[0].p_W.y() = std::numeric_limits<double>::quiet_NaN();
  StepActions a = f.core->Step(in);
  ASSERT_EQ(a.rejects.size(), 1u);
  EXPECT_EQ(a.rejects[0], "nav[vehicle 1, step 3].p_W[1] = nan: must be finite");
  EXPECT_FALSE(a.command);  // no navigation of the step: no command
  in.navs[0] = Nav(3);
  in.navs[0].nu_B[5] = std::numeric_limits<double>::infinity();
  a = f.core->Step(in);
  ASSERT_EQ(a.rejects.size(), 1u);
  EXPECT_EQ(a.rejects[0], "nav[vehicle 1, step 3].nu_B[5] = inf: must be finite");
  in.navs[0] = Nav(3);
  in.navs[0].p_cov(2, 0) = std::numeric_limits<double>::quiet_NaN();
  a = f.core->Step(in);
  ASSERT_EQ(a.rejects.size(), 1u);
  EXPECT_EQ(a.rejects[0], "nav[vehicle 1, step 3].p_cov[2][0] = nan: must be finite");
  EXPECT_EQ(f.core->counters().rejected, 3u);
  in.navs[0] = Nav(3);
  a = f.core->Step(in);
  EXPECT_TRUE(a.rejects.empty());
  ASSERT_TRUE(a.command);
  EXPECT_EQ(a.command->step, 3u);
}

TEST(AgentStep, OneCommandAndPlanPerStepRepeatedUntilTheClockMoves) {
  Fixture f;
  Arrivals clock_only;
  clock_only.now_s = 0.0;
  clock_only.clock_steps = {4};
  EXPECT_FALSE(f.core->Step(clock_only).command);
  EXPECT_TRUE(f.core->NavDue());
  StepActions a = f.core->Step(StepOf(4, 0.05));
  ASSERT_TRUE(a.command);
  EXPECT_FALSE(a.command->repeat);
  EXPECT_EQ(a.command->command.rpm, 900.0);
  ASSERT_TRUE(a.plan);
  EXPECT_EQ(a.plan->step, 4u);
  EXPECT_EQ(a.plan->t0_s, 5.0);  // the path starts a sample time after the navigation
  EXPECT_EQ(a.plan->path.size(), 2u);
  EXPECT_FALSE(f.core->NavDue());
  Arrivals quiet;
  quiet.now_s = 0.1;
  EXPECT_FALSE(f.core->Step(quiet).command);  // within command_repeat_s
  quiet.now_s = 0.3;
  a = f.core->Step(quiet);
  ASSERT_TRUE(a.command);
  EXPECT_TRUE(a.command->repeat);
  EXPECT_FALSE(a.plan);
  EXPECT_EQ(f.log.requests.size(), 1u);
}

TEST(AgentStep, APeerLapsesAfterTheLeaseAndIsGoneAfterGoneS) {
  Fixture f;  // lease 3 s, gone 60 s
  Arrivals in = StepOf(1, 0.0);
  in.plans = {PlanOf(2, 1), PlanOf(3, 1), PlanOf(1, 1)};  // its own plan is ignored
  f.core->Step(in);
  ASSERT_EQ(f.log.requests.back().live_peers.size(), 2u);
  EXPECT_EQ(f.log.requests.back().live_peers[0].id, 2);
  EXPECT_EQ(f.log.requests.back().live_peers[0].t0_s, 2.0);
  Arrivals later = StepOf(2, 2.9);
  later.plans = {PlanOf(3, 2)};
  f.core->Step(later);
  EXPECT_EQ(f.log.requests.back().live_peers.size(), 2u);  // 2 is 2.9 s old: within the lease
  f.core->Step(StepOf(3, 3.5));
  ASSERT_EQ(f.log.requests.back().live_peers.size(), 1u);  // 2 lapsed, 3 is 0.6 s old
  EXPECT_EQ(f.log.requests.back().live_peers[0].id, 3);
  EXPECT_TRUE(f.log.requests.back().gone.empty());
  EXPECT_NE(f.core->Status(3.5).state.find("1 peers live"), std::string::npos);
  f.core->Step(StepOf(4, 59.9));
  EXPECT_TRUE(f.log.requests.back().gone.empty());  // 2 is 59.9 s old, within gone_s...
  f.core->Step(StepOf(5, 60.5));
  EXPECT_EQ(f.log.requests.back().gone, std::vector<int>{2});  // ... now it is not, and 3 (57.6 s) still is
  Arrivals back = StepOf(6, 61.0);
  back.plans = {PlanOf(2, 6)};
  f.core->Step(back);
  EXPECT_TRUE(f.log.requests.back().gone.empty());  // heard again
}

// A peer's measurement of vehicle `origin`, seq, taken at t.
PointMeasurement PeerMeasurement(std::uint16_t origin, std::uint64_t seq, double t) {
  PointMeasurement m;
  m.origin = origin;
  m.seq = seq;
  m.t_s = t;
  m.p_W = Vector3(10.0, 15.0, 2.5);
  m.p_cov = Matrix3::Identity() * 0.25;
  m.value = 10.5;
  m.noise_variance = 0.01;
  return m;
}

// In lockstep the plan of step k waits for every other vehicle's plan of
// step k - 1 and the measurements it says were taken by then; what is of
// step k or later waits for this agent's plan of step k; a vehicle silent
// for the lease is planned without, and awaited again from its next plan.
TEST(AgentStep, InLockstepEachPlanWaitsForTheFleetsStepBefore) {
  Fixture f(1, true);
  f.core->Step(StepOf(0, 0.0));
  ASSERT_EQ(f.log.requests.size(), 1u);  // step 0 waits for nothing
  // Step 1: vehicle 2's plan of step 0 says its measurement 1 was taken by
  // then, which is not here yet; vehicle 3 has sent nothing.
  Arrivals one = StepOf(1, 1.0);
  PeerPlanMessage two_at_0 = PlanOf(2, 0);
  two_at_0.measured_through = 1;
  one.plans = {two_at_0, PlanOf(2, 1)};                          // the second is of step 1: ahead
  one.live = {PeerMeasurement(2, 2, 0.5), PeerMeasurement(3, 1, 1.0)};  // both of step 1: ahead
  StepActions a = f.core->Step(one);
  EXPECT_FALSE(a.command);
  EXPECT_EQ(f.log.requests.size(), 1u);
  EXPECT_EQ(f.core->knowledge().log().size(), 0u);  // held back
  Arrivals more = StepOf(1, 1.5);
  more.live = {PeerMeasurement(2, 1, 0.0)};
  PeerPlanMessage three_at_0 = PlanOf(3, 0);
  three_at_0.measured_through = 0;
  more.plans = {three_at_0};
  a = f.core->Step(more);
  ASSERT_TRUE(a.command);
  ASSERT_EQ(f.log.requests.size(), 2u);
  // Planned on the step before: both peers' plans of step 0, vehicle 2's
  // measurement of step 0; then what was ahead is taken.
  ASSERT_EQ(f.log.requests.back().live_peers.size(), 2u);
  EXPECT_EQ(f.log.requests.back().live_peers[0].t0_s, 1.0);
  const double prior = static_cast<double>(f.s.grid.ToGrid().size());  // 1 / B = 1 in every cell
  EXPECT_GT(f.log.information.back(), prior + 1.0);
  EXPECT_EQ(f.core->knowledge().log().size(), 3u);
  EXPECT_GT(f.core->knowledge().map().RegionInformation(1e-12), f.log.information.back() + 1.0);
  // Step 2: vehicle 2's plan of step 1 is here (it came ahead), vehicle 3
  // stays silent: after the 3 s lease it is planned without.
  f.core->Step(StepOf(2, 2.0));
  EXPECT_EQ(f.log.requests.size(), 2u);
  a = f.core->Step(StepOf(2, 5.1));
  ASSERT_TRUE(a.command);
  EXPECT_TRUE(std::any_of(a.events.begin(), a.events.end(), [](const LogEvent& e) {
    return e.text.find("step 2: planning without vehicle 3") != std::string::npos;
  }));
  ASSERT_EQ(f.log.requests.back().live_peers.size(), 1u);
  EXPECT_EQ(f.log.requests.back().live_peers[0].id, 2);
  // Vehicle 3 is awaited again from its next plan.
  Arrivals three = StepOf(3, 5.2);
  PeerPlanMessage two_at_2 = PlanOf(2, 2), three_at_2 = PlanOf(3, 2);
  two_at_2.measured_through = 2;
  three_at_2.measured_through = 1;
  three.plans = {two_at_2, three_at_2};
  f.core->Step(three);
  ASSERT_EQ(f.log.requests.size(), 4u);
  EXPECT_EQ(f.log.requests.back().live_peers.size(), 2u);
}

TEST(AgentStep, APeerThatSaysItLeftIsGoneUntilHeardAgain) {
  Fixture f;
  Arrivals in = StepOf(1, 0.0);
  in.statuses = {{3, "left, 2 peers live"}};
  StepActions a = f.core->Step(in);
  EXPECT_EQ(f.log.requests.back().gone, std::vector<int>{3});
  ASSERT_EQ(a.events.size(), 1u);
  EXPECT_EQ(a.events[0].text, "vehicle 3 left the mission");
  in = StepOf(2, 1.0);
  in.statuses = {{3, "planning, 2 peers live"}};
  f.core->Step(in);
  EXPECT_TRUE(f.log.requests.back().gone.empty());
}

TEST(AgentStep, ALeavingPeersLanesAreResplit) {
  // Vehicles 1 and 2 share a layer of the lawnmower; when 2 leaves, 1 flies
  // the whole layer.
  Scenario s = ParseScenario(R"(
name: lanes
duration_s: 600
grid: {cells: [40, 20, 2], spacing_m: [5, 5, 5], origin_m: [0, 0, 5]}
flow: {kind: uniform, velocity_m_s: [0, 0, 0]}
planner: {kind: lawnmower, lane_spacing_m: 25, cruise_speed_m_s: 1.5}
vehicles:
  - {id: 1, start_m: [2, 2, 7]}
  - {id: 2, start_m: [2, 60, 7]}
)");
  const auto flow = MakeFlow(s);
  const VehicleModel model(ReferenceVehicle());
  auto lawnmower = std::make_unique<Lawnmower>(s, 1, model);
  const Lawnmower& lanes = *lawnmower;
  AgentStepConfig c;
  AgentStep core(s, *flow, c, std::move(lawnmower));
  Arrivals in;
  in.now_s = 0.0;
  in.clock_steps = {1};
  NavMessage n = Nav(1);
  n.p_W = Vector3(100, 30, 7);
  in.navs = {n};
  core.Step(in);
  EXPECT_EQ(lanes.live(), (std::vector<int>{1, 2}));
  for (const Vector3& w : lanes.route()) EXPECT_LT(w.y(), 50.0);
  in.clock_steps = {2};
  n.step = 2;
  n.t_s = 2.0;
  in.navs = {n};
  in.statuses = {{2, "left"}};
  in.now_s = 1.0;
  const StepActions a = core.Step(in);
  EXPECT_EQ(lanes.live(), std::vector<int>{1});
  bool beyond = false;
  for (const Vector3& w : lanes.route()) beyond = beyond || w.y() > 50.0;
  EXPECT_TRUE(beyond);  // vehicle 2's half is now vehicle 1's
  bool resplit = false;
  for (const auto& e : a.events) resplit = resplit || e.text == "lanes re-split among vehicles 1 at t = 2 s";
  EXPECT_TRUE(resplit);
}

TEST(AgentStep, WeightsAreAppliedAtTheNextPlanNewerRevisionsOnly) {
  Fixture f;
  mission::MissionWeights w;
  w.alpha_info = 2.0;
  w.alpha_coll = 5.0;
  Arrivals in = StepOf(1, 0.0);
  in.weights = {WeightsMessage{3, w, ""}};
  StepActions a = f.core->Step(in);
  ASSERT_EQ(f.log.weights.size(), 1u);
  EXPECT_EQ(f.log.weights[0].alpha_info, 2.0);
  EXPECT_EQ(f.core->weights_revision(), 3u);
  ASSERT_FALSE(a.events.empty());
  EXPECT_EQ(a.events[0].text.rfind("weights revision 3 applied: alpha_info 2, alpha_coll 5", 0), 0u) << a.events[0].text;
  // An older revision is not taken again; a broken one is rejected.
  in = StepOf(2, 1.0);
  in.weights = {WeightsMessage{2, w, ""}, WeightsMessage{4, std::nullopt, "weights.zones: too many"}};
  a = f.core->Step(in);
  EXPECT_EQ(f.log.weights.size(), 1u);
  ASSERT_EQ(a.rejects.size(), 1u);
  EXPECT_EQ(a.rejects[0], "weights.zones: too many");
  // What the planner refuses is rejected with its reason.
  f.log.refuse_weights = "alpha_coll: the planner's own rule";
  in = StepOf(3, 2.0);
  in.weights = {WeightsMessage{5, w, ""}};
  a = f.core->Step(in);
  ASSERT_EQ(a.rejects.size(), 1u);
  EXPECT_EQ(a.rejects[0], "alpha_coll: the planner's own rule");
  EXPECT_EQ(f.core->weights_revision(), 3u);
}

TEST(AgentStep, APlannerFallbackIsCountedAndLogged) {
  Fixture f;
  f.core->Step(StepOf(1, 0.0));
  EXPECT_EQ(f.core->counters().fallbacks, 0u);
  f.log.fallback = true;
  const StepActions a = f.core->Step(StepOf(2, 1.0));
  EXPECT_EQ(f.core->counters().fallbacks, 1u);
  bool warned = false;
  for (const auto& e : a.events) warned = warned || (e.level == LogEvent::Level::kWarn && e.text == "step 2: planner no convergence");
  EXPECT_TRUE(warned);
  const StatusReport st = f.core->Status(1.0);
  EXPECT_EQ(st.solves, 2u);
  EXPECT_EQ(st.solve_ms_median, 5.0);
  EXPECT_EQ(st.state.rfind("fallback", 0), 0u);
}

TEST(AgentStep, TheFleetsNewMeasurementsAreJournaledABatchInOneTransaction) {
  Fixture f;
  Fixture peer(2);
  Arrivals own = StepOf(0, 0.0);
  own.samples = {Sample(1, 2), Sample(2, 2), Sample(3, 2)};
  // Peer 2's measurements, made by its own core.
  own.navs.clear();
  const StepActions made = peer.core->Step(own);
  ASSERT_EQ(made.own.size(), 3u);
  Arrivals in = StepOf(0, 0.0);
  in.live = {made.own[0].measurement, made.own[0].measurement};  // a duplicate is not new
  in.batches = {{made.own[0].measurement, made.own[1].measurement, made.own[2].measurement}};
  const StepActions a = f.core->Step(in);
  ASSERT_EQ(a.journal.size(), 2u);
  EXPECT_EQ(a.journal[0].size(), 1u);
  EXPECT_EQ(a.journal[1].size(), 2u);  // the batch's new ones, together
  EXPECT_EQ(f.core->knowledge().counters().peer, 3u);
}

TEST(AgentStep, TheMissionEndsAtItsLastStepAndStopsAfterTheLinger) {
  Fixture f;  // 60 s at 1 s: the last step is 60; linger 5 s
  StepActions a = f.core->Step(StepOf(59, 100.0));
  EXPECT_TRUE(a.command);
  a = f.core->Step(StepOf(60, 101.0));
  EXPECT_FALSE(a.command);  // no command at the last step
  ASSERT_FALSE(a.events.empty());
  EXPECT_EQ(a.events.back().text, "mission end at step 60: gossiping 5 s more");
  EXPECT_FALSE(a.finished);
  Arrivals quiet;
  quiet.now_s = 105.5;
  EXPECT_FALSE(f.core->Step(quiet).finished);
  quiet.now_s = 106.0;
  EXPECT_TRUE(f.core->Step(quiet).finished);
  f.core->StopRequested();  // after the end the agent did not leave early
  EXPECT_EQ(f.core->Status(106.0).state.rfind("left", 0), std::string::npos);
}

TEST(AgentStep, StoppedBeforeTheEndItSaysItLeft) {
  Fixture f;
  f.core->Step(StepOf(5, 0.0));
  f.core->StopRequested();
  EXPECT_EQ(f.core->Status(0.0).state.rfind("left", 0), 0u);
}

TEST(AgentStep, WithLeaveAtItTakesNoLaterSampleAndLeavesAtTheFirstStepPastIt) {
  Fixture f;
  AgentStepConfig c = f.config;
  c.leave_at_s = 10.0;
  AgentStep core(f.s, *f.flow, c, std::make_unique<RecordingPlanner>(f.log));
  Arrivals in = StepOf(10, 0.0);
  in.samples = {Sample(10), Sample(11)};  // taken at 9.5 s and 10.5 s
  StepActions a = core.Step(in);
  ASSERT_EQ(a.own.size(), 1u);
  EXPECT_EQ(a.own[0].measurement.t_s, 9.5);
  EXPECT_FALSE(a.finished);  // at 10 s, not past it
  ASSERT_TRUE(a.command);
  a = core.Step(StepOf(11, 1.0));
  EXPECT_TRUE(a.finished);
  EXPECT_FALSE(a.command);
  ASSERT_EQ(a.events.size(), 1u);
  EXPECT_EQ(a.events[0].text, "leaving the mission at step 11 (--leave-at-s 10)");
  EXPECT_EQ(core.Status(1.0).state.rfind("left", 0), 0u);
}

TEST(AgentStepConfig, EveryRuleNamesTheOptionTheValueAndTheRule) {
  const Scenario s = Small();
  auto message = [&](auto edit) {
    AgentStepConfig c;
    edit(c);
    try {
      c.ValidateOrThrow(s);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message([](AgentStepConfig&) {}), "accepted");
  EXPECT_EQ(message([](AgentStepConfig& c) { c.id = 0; }), "--id = 0: must be in [1, 65534]");
  EXPECT_EQ(message([](AgentStepConfig& c) { c.id = 65535; }), "--id = 65535: must be in [1, 65534]");
  EXPECT_EQ(message([](AgentStepConfig& c) { c.id = 9; }), "--id = 9: not a vehicle of scenario small");
  EXPECT_EQ(message([](AgentStepConfig& c) { c.lease_s = 0; }), "--lease-s = 0: must be > 0");
  EXPECT_EQ(message([](AgentStepConfig& c) { c.gone_s = NAN; }), "--gone-s = nan: must be > 0");
  EXPECT_EQ(message([](AgentStepConfig& c) { c.linger_s = -1; }), "--linger-s = -1: must be >= 0");
  EXPECT_EQ(message([](AgentStepConfig& c) { c.leave_at_s = INFINITY; }),
            "--leave-at-s = inf: must be a mission time >= 0 (< 0: never)");
  // The same rules hold for a core built in code.
  const auto flow = MakeFlow(s);
  RecordingPlanner::Log log;
  AgentStepConfig bad;
  bad.lease_s = -2;
  EXPECT_THROW(AgentStep(s, *flow, bad, std::make_unique<RecordingPlanner>(log)), InputError);
}

TEST(PlannerSetup, TheTimeBudgetRuleNamesTheOption) {
  PlannerSetup p;
  p.time_budget_s = 0.0;
  try {
    p.ValidateOrThrow();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "--time-budget-ms = 0: must be in (0, 10000]");
  }
  EXPECT_EQ(ParsePlannerKind("--planner", "lawnmower"), PlannerKind::kLawnmower);
  EXPECT_THROW(ParsePlannerKind("--planner", "greedy"), InputError);
}

FrontseatStatus Frontseat(bool control, double heard_s) {
  FrontseatStatus fs;
  fs.connected = true;
  fs.backseat_control = control;
  fs.mission_running = true;
  fs.heard_s = heard_s;
  return fs;
}

bool HasEvent(const StepActions& a, const std::string& text) {
  for (const auto& e : a.events)
    if (e.text == text) return true;
  return false;
}

TEST(AgentStep, SetpointModeFliesThePlansPathAsHeadingDepthAndSpeed) {
  Fixture f;
  f.config.command_mode = CommandMode::kSetpoints;
  f.config.lookahead_m = 1.5;
  f.core = std::make_unique<AgentStep>(f.s, *f.flow, f.config, std::make_unique<RecordingPlanner>(f.log));
  Arrivals in = StepOf(0, 0.0);
  in.frontseat = Frontseat(true, 0.0);
  const StepActions a = f.core->Step(in);
  ASSERT_TRUE(a.command);
  ASSERT_TRUE(a.command->setpoints);
  // The planner's path runs north from the vehicle: the point 2 m ahead.
  EXPECT_NEAR(a.command->setpoints->heading_rad, 0.0, 1e-12);
  EXPECT_EQ(a.command->setpoints->depth_m, 2.5);
  EXPECT_EQ(a.command->setpoints->speed_m_s, f.s.planner.cruise_speed_m_s);
}

TEST(AgentStep, TheGuardHoldsCommandsWhileTheFrontseatHoldsControlAndSaysSo) {
  Fixture f;
  f.config.command_mode = CommandMode::kSetpoints;
  f.core = std::make_unique<AgentStep>(f.s, *f.flow, f.config, std::make_unique<RecordingPlanner>(f.log));
  Arrivals in = StepOf(0, 0.0);
  in.frontseat = Frontseat(false, 0.0);
  StepActions a = f.core->Step(in);
  EXPECT_FALSE(a.command);
  EXPECT_TRUE(HasEvent(a, "commands stopped: control held by the frontseat"));
  EXPECT_EQ(f.core->Status(0.0).state, "holding: control held by the frontseat, 0 peers live");
  EXPECT_EQ(f.core->counters().held, 1u);
  in = StepOf(1, 1.0);
  in.frontseat = Frontseat(true, 1.0);
  a = f.core->Step(in);
  ASSERT_TRUE(a.command);
  EXPECT_TRUE(HasEvent(a, "commands resumed (was: control held by the frontseat)"));
}

TEST(AgentStep, TheGuardHoldsOnASilentOrDownLinkAFaultOrStaleNavigation) {
  Fixture f;
  f.config.command_mode = CommandMode::kSetpoints;
  f.core = std::make_unique<AgentStep>(f.s, *f.flow, f.config, std::make_unique<RecordingPlanner>(f.log));
  Arrivals in = StepOf(0, 0.0);
  in.frontseat = Frontseat(true, 0.0);
  ASSERT_TRUE(f.core->Step(in).command);
  // The frontseat heard last at 0 s; at 4 s the link is silent.
  in = StepOf(1, 4.0);
  in.frontseat = Frontseat(true, 0.0);
  StepActions a = f.core->Step(in);
  EXPECT_FALSE(a.command);
  EXPECT_TRUE(HasEvent(a, "commands stopped: frontseat silent for 4 s (limit 3 s)"));
  in = StepOf(2, 5.0);
  in.frontseat = Frontseat(true, 5.0);
  in.frontseat->connected = false;
  EXPECT_FALSE(f.core->Step(in).command);
  EXPECT_EQ(f.core->Status(5.0).state, "holding: frontseat link down, 0 peers live");
  in = StepOf(3, 6.0);
  in.frontseat = Frontseat(true, 6.0);
  in.frontseat->fault = "the frontseat shuts the payload down";
  EXPECT_FALSE(f.core->Step(in).command);
  EXPECT_EQ(f.core->Status(6.0).state.rfind("holding: frontseat fault: the frontseat shuts the payload down", 0), 0u);
  // All well again, then the navigation stops: the repeats are held.
  in = StepOf(4, 7.0);
  in.frontseat = Frontseat(true, 7.0);
  a = f.core->Step(in);
  ASSERT_TRUE(a.command);
  Arrivals late;
  late.now_s = 11.0;
  late.frontseat = Frontseat(true, 11.0);
  a = f.core->Step(late);
  EXPECT_FALSE(a.command);
  EXPECT_TRUE(HasEvent(a, "commands stopped: no navigation for 4 s (limit 3 s)"));
}

TEST(AgentStep, TheSimulatorsVehiclesAreNotGuarded) {
  Fixture f;  // actuator mode, no frontseat
  ASSERT_TRUE(f.core->Step(StepOf(0, 0.0)).command);
  Arrivals late;
  late.now_s = 10.0;
  const StepActions a = f.core->Step(late);
  ASSERT_TRUE(a.command);  // the repeat of step 0's command
  EXPECT_TRUE(a.command->repeat);
  EXPECT_FALSE(a.command->setpoints);
}

}  // namespace
}  // namespace auvmap::agent

namespace auvmap::agent {
namespace {

// Small's three vehicles on acoustic modems at 2000 bit/s with 256-byte
// frames and no guard: slots of 1.224 s, a cycle of 3.67 s.
Scenario OnModems() {
  Scenario s = Small();
  s.comms.enabled = true;
  s.comms.modem.enabled = true;
  s.comms.modem.bit_rate_bps = 2000.0;
  s.comms.modem.frame_bytes = 256;
  s.comms.modem.guard_s = 0.0;
  return s;
}

// Two agents on acoustic modems: agent 1's frames, handed over at its
// slots, reach agent 2 as quantised measurements; agent 1's plan reaches it
// as a peer's plan; the exact measurements that come later replace them,
// within the quantisation's bounds, and are journaled then (the quantised
// ones never are).
TEST(AgentStep, FramesOfTheAcousticPathBecomeQuantisedMeasurementsUntilTheExactOnesCome) {
  const Scenario s = OnModems();
  const auto flow = MakeFlow(s);
  RecordingPlanner::Log log1, log2;
  AgentStepConfig c1, c2;
  c1.id = 1;
  c2.id = 2;
  AgentStep a(s, *flow, c1, std::make_unique<RecordingPlanner>(log1));
  AgentStep b(s, *flow, c2, std::make_unique<RecordingPlanner>(log2));
  ASSERT_NE(a.acoustic(), nullptr);
  std::vector<PointMeasurement> sent;
  std::size_t frames = 0, journaled = 0;
  for (std::uint64_t k = 0; k < 30; ++k) {
    Arrivals in = StepOf(k, static_cast<double>(k));
    in.samples = {Sample(k + 1)};
    const StepActions out = a.Step(in);
    for (const auto& own : out.own) sent.push_back(own.measurement);
    Arrivals heard = StepOf(k, static_cast<double>(k));
    heard.navs = {Nav(k, 2)};
    if (out.modem) {
      ++frames;
      heard.acoustic.push_back(ModemHeard{out.modem->slot_s + 1.0, out.modem->frame});
    }
    const StepActions got = b.Step(heard);
    EXPECT_TRUE(got.rejects.empty()) << got.rejects.front();
    for (const auto& batch : got.journal) journaled += batch.size();
  }
  EXPECT_GE(frames, 7u);  // one every cycle
  const KnowledgeCounters& kc = b.knowledge().counters();
  EXPECT_GE(kc.quantised, 20u);
  EXPECT_EQ(kc.quantised, b.knowledge().log().quantised());
  EXPECT_EQ(journaled, 0u);
  // Agent 1's plan summary, live until its last waypoint's time.
  std::size_t with_peer = 0;
  for (const PlanRequest& r : log2.requests) with_peer += r.live_peers.empty() ? 0 : 1;
  EXPECT_GT(with_peer, 0u);
  EXPECT_LT(with_peer, log2.requests.size());
  // A surfacing: the exact ones arrive.
  Arrivals surfaced = StepOf(30, 30.0);
  surfaced.navs = {Nav(30, 2)};
  surfaced.live = sent;
  const StepActions after = b.Step(surfaced);
  EXPECT_TRUE(after.rejects.empty()) << after.rejects.front();
  EXPECT_EQ(b.knowledge().log().quantised(), 0u);
  EXPECT_EQ(b.knowledge().counters().upgraded, kc.quantised);
  EXPECT_EQ(b.acoustic()->counters().bound_checks, kc.quantised);
  EXPECT_EQ(b.acoustic()->counters().bound_misses, 0u);
  std::size_t now_journaled = 0;
  for (const auto& batch : after.journal) now_journaled += batch.size();
  EXPECT_EQ(now_journaled, sent.size());
}

// The modem falls quiet while every other vehicle is heard over IP (the
// full-rate path carries everything then) and speaks again once one of
// them has not been heard for kIpHeardS.
TEST(AgentStep, TheModemIsQuietWhileEveryVehicleIsHeardOverIp) {
  const Scenario s = OnModems();
  const auto flow = MakeFlow(s);
  RecordingPlanner::Log log;
  AgentStepConfig c;
  c.id = 1;
  AgentStep a(s, *flow, c, std::make_unique<RecordingPlanner>(log));
  std::uint64_t peer_seq = 0;
  auto frames_in = [&](std::uint64_t from, std::uint64_t to, std::vector<int> heard) {
    std::size_t frames = 0;
    for (std::uint64_t k = from; k < to; ++k) {
      Arrivals in = StepOf(k, static_cast<double>(k));
      in.samples = {Sample(k + 1)};
      ++peer_seq;
      for (int id : heard) {
        PointMeasurement m;
        m.origin = static_cast<std::uint16_t>(id);
        m.seq = peer_seq;
        m.t_s = static_cast<double>(k);
        m.p_W = Vector3(5.0, 5.0 * id, 2.5);
        m.p_cov = Matrix3::Identity() * 0.01;
        m.value = 10.0;
        m.noise_variance = 0.01;
        in.live.push_back(m);
      }
      frames += a.Step(in).modem ? 1 : 0;
    }
    return frames;
  };
  EXPECT_GE(frames_in(0, 15, {}), 3u);       // submerged: a frame every cycle
  EXPECT_GE(frames_in(15, 30, {2}), 3u);     // vehicle 3 is not on IP: still
  EXPECT_EQ(a.acoustic()->counters().slots_quiet, 0u);
  EXPECT_EQ(frames_in(30, 45, {2, 3}), 0u);  // both on IP: quiet
  const std::uint64_t quiet = a.acoustic()->counters().slots_quiet;
  EXPECT_GE(quiet, 3u);
  EXPECT_EQ(frames_in(45, 49, {}), 0u);      // within kIpHeardS of the last
  EXPECT_GE(frames_in(49, 64, {}), 3u);      // and then speaking again
  EXPECT_LE(a.acoustic()->counters().slots_quiet, quiet + 2);
}

}  // namespace
}  // namespace auvmap::agent
