// The field server's status converter keeps every value the agent sent.
// Then the port over the real middleware, in one process (localhost only),
// against an agent's participant: the clock, a measurement, a plan and a
// status reach the core; a truth of the wrong size and a plan out of
// bounds become named rejects; the port's weights reach the fleet.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <limits>
#include <thread>

#include "auvmap/common/config_files.hpp"
#include "auvmap/common/scenario.hpp"
#include "auvmap/dds/convert.hpp"
#include "auvmap/fieldserver/dds/field_port.hpp"

namespace auvmap::fieldserver::dds {
namespace {

TEST(FieldServerConvert, StatusBecomesTheAgentsRowWithoutAChecksum) {
  ::auvmap::AgentStatus st;
  st.agent_id(4);
  st.step(77);
  st.t_s(77.0);
  st.measurements_own(70);
  st.measurements_peer(210);
  st.rejected(3);
  st.solves(60);
  st.solve_ms_median(11.5);
  st.solve_ms_p99(30.25);
  st.solve_ms_max(41.0);
  st.state("planning, 3 peers live");
  const AgentRow a = FromIdl(st);
  EXPECT_EQ(a.agent, 4);
  EXPECT_EQ(a.step, 77u);
  EXPECT_EQ(a.t_s, 77.0);
  EXPECT_EQ(a.own, 70u);
  EXPECT_EQ(a.peer, 210u);
  EXPECT_EQ(a.rejected, 3u);
  EXPECT_EQ(a.solves, 60u);
  EXPECT_EQ(a.solve_ms_median, 11.5);
  EXPECT_EQ(a.solve_ms_p99, 30.25);
  EXPECT_EQ(a.solve_ms_max, 41.0);
  EXPECT_EQ(a.state, "planning, 3 peers live");
  EXPECT_FALSE(a.has_checksum);
}

// Each test on a domain of its own, so that ctest may run them side by side.
constexpr int kFleetDomain = 47, kWeightsDomain = 48;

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

template <typename W>
void WaitMatched(const W& w) {
  for (int i = 0; i < 250 && w.matched() < 1; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_GE(w.matched(), 1);
}

TEST(FieldServerPort, TheFleetsMessagesReachTheCoreAndBadOnesAreNamedRejects) {
  const Scenario s = TwoVehicles();
  const auto flow = MakeFlow(s);
  FieldServerCore core(s, *flow, FieldServerConfig{});
  FieldServerPort port(s, Local(kFleetDomain), nullptr);
  auvmap::dds::Participant agent(kFleetDomain, "test-agent", auvmap::dds::TransportProfile::kLocalhost);
  auvmap::dds::GossipPort gossip(agent, 1, auvmap::dds::AntiEntropyFor(s));
  auto clock_w = agent.MakeWriter<::auvmap::Clock>();
  auto plan_w = agent.MakeWriter<::auvmap::PlannedPath>(auvmap::dds::VehiclePartition(1));
  auto plan2_w = agent.MakeWriter<::auvmap::PlannedPath>(auvmap::dds::VehiclePartition(2));
  auto status_w = agent.MakeWriter<::auvmap::AgentStatus>(auvmap::dds::VehiclePartition(1));
  auto status2_w = agent.MakeWriter<::auvmap::AgentStatus>(auvmap::dds::VehiclePartition(2));
  auto truth_w = agent.MakeWriter<::auvmap::TruthSnapshot>();
  WaitMatched(plan_w);
  WaitMatched(plan2_w);
  WaitMatched(status2_w);
  WaitMatched(truth_w);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the gossip topics match too

  ::auvmap::Clock c;
  c.step(3);
  c.t_s(3.0);
  ASSERT_TRUE(clock_w.Write(c));
  PointMeasurement m;
  m.origin = 1;
  m.seq = 1;
  m.t_s = 2.0;
  m.p_W = Vector3(5, 5, 2.5);
  m.p_cov = Matrix3::Identity() * 0.25;
  m.value = 10.5;
  m.noise_variance = 0.01;
  gossip.Publish(m);
  const std::vector<Vector3> path = {Vector3(6, 5, 2.5), Vector3(7, 5, 2.5)};
  ASSERT_TRUE(plan_w.Write(auvmap::dds::MakePlan(1, 3, 4.0, 1.0, "lawnmower", path)));
  ::auvmap::PlannedPath bad = auvmap::dds::MakePlan(2, 3, 4.0, 1.0, "nmpc", path);
  bad.waypoints()[0].p_W({std::numeric_limits<double>::quiet_NaN(), 5.0, 2.5});
  ASSERT_TRUE(plan2_w.Write(bad));
  ::auvmap::AgentStatus st;
  st.agent_id(1);
  st.step(3);
  st.t_s(3.0);
  st.measurements_own(1);
  st.state("lawnmower, lane 1 of 2");
  ASSERT_TRUE(status_w.Write(st));
  st.agent_id(3);  // vehicle 3's status from vehicle 2's partition
  ASSERT_TRUE(status2_w.Write(st));
  ::auvmap::TruthSnapshot truth;
  truth.step(3);
  truth.nx(20);
  truth.ny(20);
  truth.nz(1);
  truth.values(std::vector<float>(400, 10.0f));
  ASSERT_TRUE(truth_w.Write(truth));

  Taken all;
  std::vector<std::string> rejects;
  for (int i = 0; i < 250 && (all.fresh.empty() || all.plans.empty() || all.statuses.empty() || rejects.size() < 3 ||
                              core.clock_step() < 3);
       ++i) {
    port.Wait();
    Taken t = port.Collect(core, 0.0);
    all.fresh.insert(all.fresh.end(), t.fresh.begin(), t.fresh.end());
    all.plans.insert(all.plans.end(), t.plans.begin(), t.plans.end());
    all.statuses.insert(all.statuses.end(), t.statuses.begin(), t.statuses.end());
    for (auto& why : core.DrainRejects()) rejects.push_back(why);
  }
  EXPECT_EQ(core.clock_step(), 3);
  ASSERT_EQ(all.fresh.size(), 1u);
  EXPECT_EQ(all.fresh[0].value, 10.5);
  EXPECT_EQ(core.knowledge().log().size(), 1u);
  ASSERT_EQ(all.plans.size(), 1u);
  EXPECT_EQ(all.plans[0].agent, 1);
  EXPECT_EQ(all.plans[0].planner, "lawnmower");
  EXPECT_EQ(all.plans[0].path, path);
  ASSERT_EQ(all.statuses.size(), 1u);
  EXPECT_EQ(all.statuses[0].state, "lawnmower, lane 1 of 2");
  EXPECT_EQ(core.agents().at(1).own, 1u);
  std::sort(rejects.begin(), rejects.end());
  ASSERT_EQ(rejects.size(), 3u);
  EXPECT_EQ(rejects[0], "plan[agent 2].waypoints[0].p_W[0] = nan: must be finite and within 100 km");
  EXPECT_EQ(rejects[1],
            "status refused: agent_id = 3, written in the partition vehicle-2: a vehicle's status is taken only from its "
            "own partition (vehicle-3)");
  EXPECT_EQ(rejects[2], "truth[step 3]: 20x20x1 with 400 values: must match the map grid 20x20x2");
  EXPECT_EQ(core.rejected(), 3u);
  EXPECT_TRUE(core.latest_truth().empty());
}

TEST(FieldServerPort, ThePortsWeightsReachTheFleet) {
  const Scenario s = TwoVehicles();
  FieldServerPort port(s, Local(kWeightsDomain), nullptr);
  auvmap::dds::Participant agent(kWeightsDomain, "test-agent", auvmap::dds::TransportProfile::kLocalhost);
  auto weights_r = agent.MakeReader<::auvmap::MissionWeights>();
  mission::MissionWeights w;
  w.revision = 4;
  w.alpha_coll = 25.0;
  std::vector<::auvmap::MissionWeights> got;
  for (int i = 0; i < 100 && got.empty(); ++i) {
    port.PublishWeights(w);
    weights_r.Wait(0.05);
    weights_r.TakeAll(got);
  }
  ASSERT_FALSE(got.empty());
  const auto parsed = auvmap::dds::FromIdl(got.back());
  ASSERT_TRUE(parsed.value) << parsed.error;
  EXPECT_EQ(parsed.value->revision, 4u);
  EXPECT_EQ(parsed.value->alpha_coll, 25.0);
}

}  // namespace
}  // namespace auvmap::fieldserver::dds
