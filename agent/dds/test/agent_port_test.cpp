// The agent's converters carry every value of the IDL messages unchanged
// into the core's types (non-finite numbers too: the core names them), and
// a status goes out as the core reported it. Then the port itself over the
// real middleware, in one process (localhost only):
// the simulator's clock, navigation and samples arrive through the sim
// vehicle driver, a peer's measurement, plan and status cross from one
// port to the other, a plan out of bounds becomes a named reject, and the
// command, actuators or setpoints, reaches the simulator's reader.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <thread>

#include "auvmap/agent/dds/agent_port.hpp"
#include "auvmap/agent/dds/sim_vehicle.hpp"
#include "auvmap/common/scenario.hpp"
#include "auvmap/dds/convert.hpp"

namespace auvmap::agent::dds {
namespace {

TEST(AgentConvert, NavigationKeepsEveryNumberAndUnpacksTheCovariance) {
  ::auvmap::NavEstimate n;
  n.vehicle_id(4);
  n.step(17);
  n.t_s(17.0);
  n.p_W({1.5, -2.0, 3.25});
  n.p_cov({2.0, 0.5, 0.1, 1.0, 0.2, 0.01});
  n.euler_rad({0.1, -0.2, std::numeric_limits<double>::quiet_NaN()});
  n.nu_B({1.2, 0.01, -0.02, 0.001, 0.002, 0.03});
  const NavMessage m = FromIdl(n);
  EXPECT_EQ(m.vehicle_id, 4);
  EXPECT_EQ(m.step, 17u);
  EXPECT_EQ(m.p_W, Vector3(1.5, -2.0, 3.25));
  EXPECT_EQ(m.p_cov(0, 1), 0.5);
  EXPECT_EQ(m.p_cov(1, 0), 0.5);
  EXPECT_EQ(m.p_cov(0, 2), 0.1);
  EXPECT_EQ(m.p_cov(1, 2), 0.2);
  EXPECT_EQ(m.p_cov(2, 2), 0.01);
  EXPECT_TRUE(std::isnan(m.euler_rad[2]));
  EXPECT_EQ(m.nu_B[5], 0.03);
}

TEST(AgentConvert, SampleKeepsSeqValueAndPosition) {
  ::auvmap::SensorSample s;
  s.vehicle_id(2);
  s.seq(9);
  s.t_s(8.5);
  s.p_W({4, 5, 6});
  s.p_cov({0.25, 0, 0, 0.25, 0, 0.04});
  s.value(12.5);
  s.noise_variance(0.01);
  const OwnSample o = FromIdl(s);
  EXPECT_EQ(o.vehicle_id, 2);
  EXPECT_EQ(o.seq, 9u);
  EXPECT_EQ(o.t_s, 8.5);
  EXPECT_EQ(o.p_W, Vector3(4, 5, 6));
  EXPECT_EQ(o.p_cov(2, 2), 0.04);
  EXPECT_EQ(o.value, 12.5);
  EXPECT_EQ(o.noise_variance, 0.01);
}

TEST(AgentConvert, StatusCarriesCountsPercentilesAndAtMost64Characters) {
  StatusReport r;
  r.agent_id = 3;
  r.step = 120;
  r.t_s = 120.0;
  r.measurements_own = 100;
  r.measurements_peer = 300;
  r.rejected = 2;
  r.solves = 5;
  r.solve_ms_median = 12.0;
  r.solve_ms_p99 = 40.0;
  r.solve_ms_max = 45.0;
  r.state = std::string(80, 'x');
  const ::auvmap::AgentStatus st = ToIdl(r);
  EXPECT_EQ(st.agent_id(), 3);
  EXPECT_EQ(st.step(), 120u);
  EXPECT_EQ(st.measurements_own(), 100u);
  EXPECT_EQ(st.measurements_peer(), 300u);
  EXPECT_EQ(st.rejected(), 2u);
  EXPECT_EQ(st.solves(), 5u);
  EXPECT_EQ(st.solve_ms_median(), 12.0);
  EXPECT_EQ(st.solve_ms_p99(), 40.0);
  EXPECT_EQ(st.solve_ms_max(), 45.0);
  EXPECT_EQ(st.state().to_string().size(), 64u);
}

// Each test on a domain of its own, so that ctest may run them side by side.
constexpr int kClockDomain = 41, kPeerDomain = 42, kCommandDomain = 43, kSetpointDomain = 57;

Scenario TwoVehicles() {
  return ParseScenario(R"(
name: port
duration_s: 60
grid: {cells: [20, 20, 2], origin_m: [0, 0, 2]}
map: {prior_mean: 10, prior_variance: 1}
flow: {kind: uniform, velocity_m_s: [0.1, 0, 0]}
planner: {kind: lawnmower, lane_spacing_m: 4}
vehicles:
  - {id: 1, start_m: [5, 5, 2.5]}
  - {id: 2, start_m: [5, 15, 2.5]}
)");
}

PortOptions Local(int domain) {
  PortOptions o;
  o.domain = domain;
  o.transport = "localhost";
  return o;
}

// Collects until done(all so far) holds, for up to about 5 s.
Arrivals CollectUntil(AgentPort& port, const std::function<bool(const Arrivals&)>& done, SimVehicle* vehicle = nullptr) {
  Arrivals all;
  for (int i = 0; i < 250 && !done(all); ++i) {
    if (vehicle) vehicle->Wait(0.01, false);
    Arrivals in = port.Collect(0.0, -1);
    if (vehicle) Merge(vehicle->Collect(0.0), in);
    all.clock_steps.insert(all.clock_steps.end(), in.clock_steps.begin(), in.clock_steps.end());
    all.navs.insert(all.navs.end(), in.navs.begin(), in.navs.end());
    all.samples.insert(all.samples.end(), in.samples.begin(), in.samples.end());
    all.live.insert(all.live.end(), in.live.begin(), in.live.end());
    all.plans.insert(all.plans.end(), in.plans.begin(), in.plans.end());
    all.statuses.insert(all.statuses.end(), in.statuses.begin(), in.statuses.end());
    all.rejects.insert(all.rejects.end(), in.rejects.begin(), in.rejects.end());
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return all;
}

template <typename W>
void WaitMatched(const W& w) {
  for (int i = 0; i < 250 && w.matched() < 1; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_GE(w.matched(), 1);
}

TEST(AgentPort, TheSimulatorsClockNavigationAndSamplesArriveThroughTheSimDriver) {
  const Scenario s = TwoVehicles();
  AgentPort port(s, 1, Local(kClockDomain), nullptr);
  SimVehicle vehicle(port.participant(), 1);
  auvmap::dds::Participant sim(kClockDomain, "test-sim", auvmap::dds::TransportProfile::kLocalhost);
  auto clock_w = sim.MakeWriter<::auvmap::Clock>();
  auto nav_w = sim.MakeWriter<::auvmap::NavEstimate>(auvmap::dds::VehiclePartition(1));
  auto sample_w = sim.MakeWriter<::auvmap::SensorSample>(auvmap::dds::VehiclePartition(1));
  // Vehicle 2's own topics: never delivered to vehicle 1's driver.
  auto other_nav_w = sim.MakeWriter<::auvmap::NavEstimate>(auvmap::dds::VehiclePartition(2));
  auto other_sample_w = sim.MakeWriter<::auvmap::SensorSample>(auvmap::dds::VehiclePartition(2));
  WaitMatched(sample_w);
  WaitMatched(nav_w);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // time enough for a wrong match to form
  EXPECT_EQ(other_nav_w.matched(), 0);
  EXPECT_EQ(other_sample_w.matched(), 0);
  ::auvmap::Clock c;
  c.step(12);
  c.t_s(12.0);
  ASSERT_TRUE(clock_w.Write(c));
  ::auvmap::NavEstimate n;
  n.vehicle_id(1);
  n.step(12);
  n.t_s(12.0);
  n.p_W({6.0, 5.5, 2.5});
  n.p_cov({0.25, 0, 0, 0.25, 0, 0.01});
  ASSERT_TRUE(nav_w.Write(n));
  ::auvmap::SensorSample smp;
  smp.vehicle_id(1);
  smp.seq(3);
  smp.t_s(12.0);
  smp.p_W({6.0, 5.5, 2.5});
  smp.p_cov({0.25, 0, 0, 0.25, 0, 0.01});
  smp.value(11.25);
  smp.noise_variance(0.01);
  ASSERT_TRUE(sample_w.Write(smp));
  n.vehicle_id(2);
  smp.vehicle_id(2);
  ASSERT_TRUE(other_nav_w.Write(n));
  ASSERT_TRUE(other_sample_w.Write(smp));
  const Arrivals in = CollectUntil(
      port, [](const Arrivals& a) { return !a.clock_steps.empty() && !a.navs.empty() && !a.samples.empty(); },
      &vehicle);
  ASSERT_EQ(in.clock_steps.size(), 1u);
  EXPECT_EQ(in.clock_steps[0], 12u);
  ASSERT_EQ(in.navs.size(), 1u);
  EXPECT_EQ(in.navs[0].vehicle_id, 1u);
  EXPECT_EQ(in.navs[0].p_W, Vector3(6.0, 5.5, 2.5));
  ASSERT_EQ(in.samples.size(), 1u);
  EXPECT_EQ(in.samples[0].seq, 3u);
  EXPECT_EQ(in.samples[0].value, 11.25);
  EXPECT_TRUE(in.rejects.empty());
}

TEST(AgentPort, APeersMeasurementPlanAndStatusCrossAndABadPlanIsANamedReject) {
  const Scenario s = TwoVehicles();
  AgentPort one(s, 1, Local(kPeerDomain), nullptr);
  AgentPort two(s, 2, Local(kPeerDomain), nullptr);
  auvmap::dds::Participant peer(kPeerDomain, "test-peer", auvmap::dds::TransportProfile::kLocalhost);
  auto forged_w = peer.MakeWriter<::auvmap::PlannedPath>(auvmap::dds::VehiclePartition(2));
  auto elsewhere_w = peer.MakeWriter<::auvmap::PlannedPath>(auvmap::dds::VehiclePartition(3));
  WaitMatched(forged_w);
  WaitMatched(elsewhere_w);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the two ports discover each other

  StepActions a;
  OwnMeasurement own;
  own.measurement.origin = 2;
  own.measurement.seq = 1;
  own.measurement.t_s = 4.0;
  own.measurement.p_W = Vector3(5, 15, 2.5);
  own.measurement.p_cov = Matrix3::Identity() * 0.25;
  own.measurement.value = 9.5;
  own.measurement.noise_variance = 0.01;
  a.own.push_back(own);
  PlanAction plan;
  plan.step = 4;
  plan.t0_s = 5.0;
  plan.ts_s = 1.0;
  plan.path = {Vector3(6, 15, 2.5), Vector3(7, 15, 2.5), Vector3(8, 15.25, 2.5)};
  plan.planner = PlannerKind::kLawnmower;
  a.plan = plan;
  StatusReport st;
  st.agent_id = 2;
  st.step = 4;
  st.t_s = 4.0;
  st.state = "lawnmower, lane 2 of 2";
  a.status = st;
  two.Send(a);
  const Arrivals in = CollectUntil(one, [](const Arrivals& x) {
    return !x.live.empty() && !x.plans.empty() && !x.statuses.empty();
  });
  ASSERT_EQ(in.live.size(), 1u);
  EXPECT_EQ(in.live[0].origin, 2);
  EXPECT_EQ(in.live[0].seq, 1u);
  EXPECT_EQ(in.live[0].value, 9.5);
  EXPECT_EQ(in.live[0].p_W, Vector3(5, 15, 2.5));
  ASSERT_EQ(in.plans.size(), 1u);
  EXPECT_EQ(in.plans[0].agent_id, 2);
  EXPECT_EQ(in.plans[0].t0_s, 5.0);
  EXPECT_EQ(in.plans[0].path, plan.path);
  ASSERT_EQ(in.statuses.size(), 1u);
  EXPECT_EQ(in.statuses[0].agent_id, 2);
  EXPECT_EQ(in.statuses[0].state, "lawnmower, lane 2 of 2");
  EXPECT_TRUE(in.rejects.empty());

  // The next plan under agent 2's key (the reader keeps the last per key)
  // has a waypoint out of bounds.
  ::auvmap::PlannedPath forged = auvmap::dds::MakePlan(2, 5, 6.0, 1.0, "nmpc", {Vector3(1, 1, 1), Vector3(1, 1, 1)});
  forged.waypoints()[1].p_W({1.0, std::numeric_limits<double>::infinity(), 1.0});
  ASSERT_TRUE(forged_w.Write(forged));
  const Arrivals bad = CollectUntil(one, [](const Arrivals& x) { return !x.rejects.empty(); });
  EXPECT_TRUE(bad.plans.empty());
  ASSERT_EQ(bad.rejects.size(), 1u);
  EXPECT_EQ(bad.rejects[0], "plan[agent 2].waypoints[1].p_W[1] = inf: must be finite and within 100 km");

  // A good plan under agent 2's name, written in vehicle 3's partition.
  ASSERT_TRUE(elsewhere_w.Write(auvmap::dds::MakePlan(2, 6, 7.0, 1.0, "nmpc", {Vector3(1, 1, 1), Vector3(2, 1, 1)})));
  const Arrivals foreign = CollectUntil(one, [](const Arrivals& x) { return !x.rejects.empty(); });
  EXPECT_TRUE(foreign.plans.empty());
  ASSERT_EQ(foreign.rejects.size(), 1u);
  EXPECT_EQ(foreign.rejects[0],
            "plan refused: agent_id = 2, written in the partition vehicle-3: a vehicle's plan is taken only from its own "
            "partition (vehicle-2)");
}

TEST(AgentPort, TheCommandReachesTheSimulatorThroughTheSimDriver) {
  const Scenario s = TwoVehicles();
  AgentPort port(s, 1, Local(kCommandDomain), nullptr);
  SimVehicle vehicle(port.participant(), 1);
  auvmap::dds::Participant sim(kCommandDomain, "test-sim", auvmap::dds::TransportProfile::kLocalhost);
  auto cmd_r = sim.MakeReader<::auvmap::ActuatorCommand>(auvmap::dds::VehiclePartition(1));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  StepActions a;
  a.command = CommandAction{7, ActuatorState{0.125, -0.0625, 1100.0}, false};
  std::vector<::auvmap::ActuatorCommand> got;
  for (int i = 0; i < 100 && got.empty(); ++i) {
    vehicle.Send(a, 0.0, true, "");  // volatile: sent again until the reader has matched
    cmd_r.Wait(0.05);
    cmd_r.TakeAll(got);
  }
  ASSERT_FALSE(got.empty());
  EXPECT_EQ(got[0].vehicle_id(), 1);
  EXPECT_EQ(got[0].step(), 7u);
  EXPECT_EQ(got[0].rudder_rad(), 0.125);
  EXPECT_EQ(got[0].stern_rad(), -0.0625);
  EXPECT_EQ(got[0].rpm(), 1100.0);
}

TEST(AgentPort, SetpointsReachTheSimulatorInSetpointMode) {
  const Scenario s = TwoVehicles();
  AgentPort port(s, 2, Local(kSetpointDomain), nullptr);
  SimVehicle vehicle(port.participant(), 2);
  auvmap::dds::Participant sim(kSetpointDomain, "test-sim", auvmap::dds::TransportProfile::kLocalhost);
  auto sp_r = sim.MakeReader<::auvmap::SetpointCommand>(auvmap::dds::VehiclePartition(2));
  auto cmd_r = sim.MakeReader<::auvmap::ActuatorCommand>(auvmap::dds::VehiclePartition(2));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  StepActions a;
  a.command = CommandAction{9, ActuatorState{}, false, Setpoints{1.5, 3.25, 1.25}};
  std::vector<::auvmap::SetpointCommand> got;
  for (int i = 0; i < 100 && got.empty(); ++i) {
    vehicle.Send(a, 0.0, true, "");
    sp_r.Wait(0.05);
    sp_r.TakeAll(got);
  }
  ASSERT_FALSE(got.empty());
  EXPECT_EQ(got[0].vehicle_id(), 2);
  EXPECT_EQ(got[0].step(), 9u);
  EXPECT_EQ(got[0].heading_rad(), 1.5);
  EXPECT_EQ(got[0].depth_m(), 3.25);
  EXPECT_EQ(got[0].speed_m_s(), 1.25);
  std::vector<::auvmap::ActuatorCommand> none;
  cmd_r.TakeAll(none);
  EXPECT_TRUE(none.empty());  // not fins and rpm as well
}

}  // namespace
}  // namespace auvmap::agent::dds
