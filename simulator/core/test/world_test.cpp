// The simulated world: determinism, launch delays, staying in the water,
// domain events, sensor samples; the command inbox's rules and lockstep.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "auvmap/common/config_files.hpp"
#include "auvmap/common/scenario.hpp"
#include "auvmap/simulator/command_board.hpp"
#include "auvmap/simulator/world.hpp"
#include "auvmap/common/source_dir.hpp"

namespace auvmap::simulator {
namespace {

Scenario Basin(const std::string& extra = "", std::uint64_t seed = 1) {
  return ParseScenario(R"(
name: basin
seed: )" + std::to_string(seed) + R"(
duration_s: 120
time_step_s: 1
grid: {cells: [40, 40, 4], spacing_m: [1, 1, 1], origin_m: [0, 0, 1]}
flow: {kind: lid_driven_cavity, lid_speed_m_s: 0.5, reynolds: 100, solver_nodes: 51}
field: {background: 10, gradient_per_m: [0.01, 0, -0.05], blobs: [{center_m: [20, 20, 3], sigma_m: [5, 5, 2], amplitude: 1}]}
terrain: {seabed_depth_m: 8}
vehicles:
  - {id: 1, start_m: [5, 5, 3], heading_deg: 45}
  - {id: 7, start_m: [5, 6, 3], heading_deg: 45, start_delay_s: 4}
)" + extra);
}

struct Trace {
  std::vector<VehicleState> states;
  std::vector<SampleRecord> samples;
  std::vector<WorldEvent> events;
};

Trace Simulate(const Scenario& s, int steps, const ActuatorState& cmd) {
  const auto flow = MakeFlow(s);
  World w(s, std::vector<VehicleParams>(s.vehicles.size(), ReferenceVehicle()), *flow);
  Trace r;
  for (int k = 0; k < steps; ++k) {
    StepReport rep = w.Step(std::vector<ActuatorState>(w.size(), cmd));
    r.samples.insert(r.samples.end(), rep.samples.begin(), rep.samples.end());
    r.events.insert(r.events.end(), rep.events.begin(), rep.events.end());
  }
  for (std::size_t i = 0; i < w.size(); ++i) r.states.push_back(w.truth(i));
  return r;
}

TEST(World, SameSeedAndCommandsGiveTheSameWorldBitForBit) {
  const ActuatorState cmd{0.1, 0.0, 1200};
  const Trace a = Simulate(Basin(), 20, cmd), b = Simulate(Basin(), 20, cmd);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t i = 0; i < a.states.size(); ++i) {
    EXPECT_EQ(a.states[i].eta, b.states[i].eta);
    EXPECT_EQ(a.states[i].nu, b.states[i].nu);
  }
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    EXPECT_EQ(a.samples[i].value, b.samples[i].value);
    EXPECT_EQ(a.samples[i].nav.p_W, b.samples[i].nav.p_W);
  }
  // Another seed: other noise, the same physics.
  const Trace c = Simulate(Basin("", 2), 20, cmd);
  EXPECT_EQ(a.states[0].eta, c.states[0].eta);
  EXPECT_NE(a.samples[3].value, c.samples[3].value);
  EXPECT_NE(a.samples[3].nav.p_W, c.samples[3].nav.p_W);
}

TEST(World, VehiclesWaitForTheirLaunchAndSampleAtTheRate) {
  const Trace r = Simulate(Basin(), 10, ActuatorState{0.0, 0.0, 1000});
  ASSERT_GE(r.events.size(), 2u);
  EXPECT_EQ(r.events[0].kind, EventKind::kLaunched);
  EXPECT_EQ(r.events[0].vehicle_id, 1);
  const auto late = std::find_if(r.events.begin(), r.events.end(), [](const WorldEvent& e) { return e.vehicle_id == 7; });
  ASSERT_NE(late, r.events.end());
  EXPECT_NEAR(late->t_s, 4.0, 1e-9);
  int n1 = 0, n7 = 0;
  for (const SampleRecord& s : r.samples) {
    (s.vehicle_id == 1 ? n1 : n7) += 1;
    EXPECT_NEAR(s.value, 10.5, 1.5);
    EXPECT_GT(s.nav.p_cov(0, 0), 0.0);
    if (s.vehicle_id == 7) {
      EXPECT_GE(s.t_s, 4.0 - 1e-9);
    }
  }
  EXPECT_EQ(n1, 11);  // due at t = 0, 1, ..., 10 (the first taken at 0.02 s)
  EXPECT_EQ(n7, 7);   // due at t = 4, ..., 10 (from the delay on)
  EXPECT_GT(r.states[0].eta[0], 5.0 + 4.0);                 // moved north-east
  EXPECT_LT(r.states[1].eta[0] - 5.0, r.states[0].eta[0] - 5.0 - 2.0);  // the late one had 6 s
}

TEST(World, SeaSurfaceHoldsAClimbingVehicleAndGivesGnss) {
  Scenario s = Basin();
  s.vehicles.resize(1);
  s.vehicles[0].start_m = Vector3(5, 5, 1.5);
  const auto flow = MakeFlow(s);
  World w(s, {ReferenceVehicle()}, *flow);
  double min_z = 1e9;
  bool surfaced = false;
  for (int k = 0; k < 30; ++k) {
    w.Step({ActuatorState{0.0, -0.3, 1500}});  // bow up
    min_z = std::min(min_z, w.truth(0).eta[2]);
    surfaced = surfaced || w.Navigation(0).at_surface;
  }
  EXPECT_GE(min_z, 0.0);
  EXPECT_TRUE(surfaced);
}

// In setpoint mode the frontseat's autopilot flies the vehicle: it turns to
// the heading and goes to the depth whatever command Step is given, and a
// vehicle handed back holds the commands again.
TEST(World, AVehicleOnSetpointsIsFlownByItsAutopilot) {
  Scenario s = Basin("", 3);
  s.duration_s = 200;
  s.terrain.seabed_depth_m = 40;
  s.vehicles.resize(1);
  s.vehicles[0].start_m = Vector3(20, 20, 3);
  s.vehicles[0].heading_deg = 0;
  const auto flow = MakeFlow(s);
  World w(s, {ReferenceVehicle()}, *flow);
  w.SetSetpoints(0, Setpoints{M_PI / 2, 6.0, 1.5});
  const ActuatorState ignored{0.5, 0.5, 0.0};
  for (int k = 0; k < 80; ++k) w.Step({ignored});
  EXPECT_LT(std::abs(std::remainder(w.truth(0).eta[5] - M_PI / 2, 2 * M_PI)), 3 * M_PI / 180);
  EXPECT_NEAR(w.truth(0).eta[2], 6.0, 0.4);
  const VehicleState& st = w.truth(0);
  const Vector3 through_water = RotationZyx(st.eta[3], st.eta[4], st.eta[5]) * st.nu.head<3>() -
                                flow->Velocity(st.eta.head<3>(), w.t());
  EXPECT_NEAR(through_water.norm(), 1.5, 0.15);
  ASSERT_TRUE(w.setpoints(0));
  w.SetSetpoints(0, std::nullopt);
  for (int k = 0; k < 20; ++k) w.Step({ActuatorState{0.0, 0.0, 0.0}});
  EXPECT_LT(w.truth(0).nu[0], 1.0);  // the propeller stopped: the vehicle slows
}

TEST(World, SeabedStopsADivingVehicleAndReportsTheContactOnce) {
  Scenario s = Basin();
  s.vehicles.resize(1);
  const auto flow = MakeFlow(s);
  World w(s, {ReferenceVehicle()}, *flow);
  double max_z = 0.0;
  int contacts = 0;
  for (int k = 0; k < 40; ++k) {
    const StepReport r = w.Step({ActuatorState{0.0, 0.3, 1500}});  // bow down
    max_z = std::max(max_z, w.truth(0).eta[2]);
    for (const WorldEvent& e : r.events) contacts += e.kind == EventKind::kTerrainContact ? 1 : 0;
  }
  EXPECT_LE(max_z, 8.0);
  EXPECT_EQ(contacts, 1);
}

// Still water with land north of 20 m (a coast), as a flow read from an
// ocean-model file has it.
class Coast final : public FlowField {
 public:
  Vector3 Velocity(const Vector3&, double) const override { return Vector3::Zero(); }
  bool IsWater(const Vector3& p) const override { return p.x() < 20.0; }
  std::string Describe() const override { return "still water, land north of 20 m"; }
};

TEST(World, TheCoastStopsAVehicleAsAWallAndReportsTheContactOnce) {
  Scenario s = Basin();
  s.vehicles.resize(1);
  s.vehicles[0].heading_deg = 0.0;  // north, toward the coast
  const Coast coast;
  World w(s, {ReferenceVehicle()}, coast);
  double max_north = 0.0;
  int contacts = 0;
  for (int k = 0; k < 40; ++k) {
    const StepReport r = w.Step({ActuatorState{0.0, 0.0, 1500}});
    max_north = std::max(max_north, w.truth(0).eta[0]);
    for (const WorldEvent& e : r.events) contacts += e.kind == EventKind::kCoastContact ? 1 : 0;
  }
  EXPECT_LT(max_north, 20.0);
  EXPECT_GT(max_north, 19.0);  // it got there, and no further
  EXPECT_EQ(contacts, 1);
  EXPECT_STREQ(ToString(EventKind::kCoastContact), "coast_contact");
}

TEST(World, MoundsRaiseTheSeabed) {
  Scenario s = Basin();
  s.terrain.mounds.push_back(Mound{20.0, 20.0, 5.0, 4.0});
  EXPECT_NEAR(s.terrain.Depth(20, 20), 3.0, 1e-12);
  EXPECT_NEAR(s.terrain.Depth(0, 0), 8.0, 1e-3);
}

TEST(World, LeavingTheDomainIsAnEvent) {
  Scenario s = Basin();
  s.vehicles.resize(1);
  s.vehicles[0].heading_deg = 180.0;  // south, out of the basin
  const Trace r = Simulate(s, 20, ActuatorState{0.0, 0.0, 1500});
  const auto left = std::find_if(r.events.begin(), r.events.end(),
                                 [](const WorldEvent& e) { return e.kind == EventKind::kLeftDomain; });
  ASSERT_NE(left, r.events.end());
  EXPECT_LT(left->p_W.x(), 0.0);
}

TEST(World, PassiveVehicleDriftsWithTheCurrent) {
  const Scenario s = ParseScenario(R"(
name: drift
duration_s: 200
grid: {cells: [60, 60, 4], origin_m: [0, 0, 1]}
flow: {kind: uniform, velocity_m_s: [0.2, 0.1, 0]}
vehicles: [{id: 1, start_m: [5, 5, 3]}]
)");
  // From rest the hull takes up the water's speed (damping and added
  // mass); after 150 s it moves with the water.
  const Trace r = Simulate(s, 150, ActuatorState{});
  const Vector6& eta = r.states[0].eta;
  const Vector3 v_W = RotationZyx(eta[3], eta[4], eta[5]) * r.states[0].nu.head<3>();
  EXPECT_NEAR(v_W.x(), 0.2, 0.01);
  EXPECT_NEAR(v_W.y(), 0.1, 0.01);
  EXPECT_NEAR(v_W.z(), 0.0, 0.005);
}

class Board : public ::testing::Test {
 protected:
  VehicleModel model{ReferenceVehicle()};
  CommandBoard board{{1, 7}, {&model, &model}, true, 2};
};

TEST_F(Board, RejectsUnknownNotFiniteStaleAndFutureWithMessages) {
  auto r = board.Offer({9, 3, 0, 0, 1000}, 3);
  EXPECT_EQ(r.verdict, Verdict::kUnknownVehicle);
  EXPECT_EQ(r.message, "actuators[vehicle 9, step 3].vehicle_id = 9: must be a vehicle of the scenario");
  r = board.Offer({1, 3, std::nan(""), 0, 1000}, 3);
  EXPECT_EQ(r.verdict, Verdict::kNotFinite);
  EXPECT_EQ(r.message, "actuators[vehicle 1, step 3].rudder_rad = nan: must be a finite number");
  r = board.Offer({1, 3, 0, 0, INFINITY}, 3);
  EXPECT_EQ(r.verdict, Verdict::kNotFinite);
  r = board.Offer({1, 2, 0, 0, 1000}, 3);
  EXPECT_EQ(r.verdict, Verdict::kStale);
  EXPECT_EQ(r.message, "actuators[vehicle 1, step 2].step = 2: stale, the world is at step 3");
  r = board.Offer({1, 4, 0, 0, 1000}, 3);
  EXPECT_EQ(r.verdict, Verdict::kFuture);
  EXPECT_EQ(board.counts().rejected(), 5u);
  EXPECT_FALSE(board.Complete(3));
}

TEST_F(Board, ClampsOutOfRangeCommandsToTheLimits) {
  const auto r = board.Offer({1, 0, 2.0, -2.0, 99999}, 0);
  EXPECT_EQ(r.verdict, Verdict::kClamped);
  EXPECT_TRUE(r.ok());
  board.Offer({7, 0, 0, 0, 0}, 0);
  const auto cmds = board.Close(0);
  EXPECT_DOUBLE_EQ(cmds[0].rudder_rad, model.params().rudder.max_angle_rad);
  EXPECT_DOUBLE_EQ(cmds[0].stern_rad, -model.params().stern_plane.max_angle_rad);
  EXPECT_DOUBLE_EQ(cmds[0].rpm, model.params().propeller.max_rpm);
  EXPECT_EQ(board.counts().clamped, 1u);
}

TEST_F(Board, TakesSetpointsWithinTheAutopilotLimitsUntilActuatorsComeAgain) {
  ReceivedCommand sp{1, 0, 0, 0, 0, Setpoints{1.0, 140.0, 1.5}};
  auto r = board.Offer(sp, 0);
  EXPECT_EQ(r.verdict, Verdict::kClamped);
  EXPECT_THAT(r.message, ::testing::StartsWith("setpoints[vehicle 1, step 0]: held within the autopilot's limits (depth"));
  ASSERT_TRUE(board.setpoints(0).has_value());
  EXPECT_DOUBLE_EQ(board.setpoints(0)->depth_m, model.params().autopilot.max_depth_m);
  EXPECT_DOUBLE_EQ(board.setpoints(0)->heading_rad, 1.0);
  EXPECT_FALSE(board.setpoints(1).has_value());
  board.Offer({7, 0, 0, 0, 0}, 0);
  EXPECT_TRUE(board.Complete(0));  // setpoints count as the step's command
  board.Close(0);
  sp.step = 1;
  sp.setpoints->speed_m_s = std::nan("");
  r = board.Offer(sp, 1);
  EXPECT_EQ(r.verdict, Verdict::kNotFinite);
  EXPECT_EQ(r.message, "setpoints[vehicle 1, step 1].speed_m_s = nan: must be a finite number");
  EXPECT_DOUBLE_EQ(board.setpoints(0)->speed_m_s, 1.5);  // the last accepted ones still fly
  board.Offer({1, 1, 0.1, 0, 800}, 1);
  EXPECT_FALSE(board.setpoints(0).has_value());
}

TEST_F(Board, LockstepWaitsForLiveVehiclesHoldsCommandsAndGivesUpOnTheLost) {
  board.Offer({1, 0, 0.1, 0, 1000}, 0);
  EXPECT_FALSE(board.Complete(0));
  board.Offer({7, 0, -0.1, 0, 900}, 0);
  EXPECT_TRUE(board.Complete(0));
  board.Close(0);
  // Step 1 and 2: vehicle 7 is silent; its command is held.
  for (std::uint64_t k = 1; k <= 2; ++k) {
    board.Offer({1, k, 0.2, 0, 1000}, k);
    EXPECT_EQ(board.Complete(k), k == 2 ? false : false);
    std::vector<int> missed;
    const auto cmds = board.Close(k, &missed);
    EXPECT_EQ(missed, std::vector<int>{7});
    EXPECT_DOUBLE_EQ(cmds[1].rudder_rad, -0.1);
    EXPECT_DOUBLE_EQ(cmds[1].rpm, 900);
  }
  // After two misses vehicle 7 is lost: step 3 completes without it.
  EXPECT_FALSE(board.live(1));
  board.Offer({1, 3, 0.2, 0, 1000}, 3);
  EXPECT_TRUE(board.Complete(3));
  board.Close(3);
  // It comes back with its next command.
  board.Offer({7, 4, 0.0, 0, 800}, 4);
  EXPECT_TRUE(board.live(1));
  EXPECT_FALSE(board.Complete(4));
}

}  // namespace
}  // namespace auvmap::simulator
