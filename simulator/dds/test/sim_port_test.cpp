// The simulator's port over the real middleware, in one process (localhost
// only), against plain readers and writers standing for the agents: the
// step's clock and every vehicle's navigation go out, commands come in to
// the board (an unknown vehicle's refused and counted), the samples carry
// their step, and the comms model's table reaches the topic and the file.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include "auvmap/common/config_files.hpp"
#include "auvmap/common/scenario.hpp"
#include "auvmap/common/source_dir.hpp"
#include "auvmap/dds/convert.hpp"
#include "auvmap/simulator/dds/sim_port.hpp"

namespace auvmap::simulator::dds {
namespace {

// Each test on a domain of its own, so that ctest may run them side by side.
constexpr int kStepDomain = 44, kCommandDomain = 45, kLinksDomain = 46, kSetpointDomain = 49;

Scenario TwoVehicles(bool comms) {
  Scenario s = ParseScenario(std::string(R"(
name: port
duration_s: 60
grid: {cells: [20, 20, 2], origin_m: [0, 0, 2]}
map: {prior_mean: 10, prior_variance: 1}
flow: {kind: uniform, velocity_m_s: [0.1, 0, 0]}
planner: {kind: lawnmower, lane_spacing_m: 4}
vehicles:
  - {id: 1, start_m: [5, 5, 2.5]}
  - {id: 2, start_m: [5, 15, 2.5]}
)") + (comms ? "comms: {enabled: true, range_m: 30, loss_at_range: 0.5}\n" : ""));
  return s;
}

struct Rig {
  explicit Rig(bool comms = false) : s(TwoVehicles(comms)), flow(MakeFlow(s)) {
    for (const auto& v : s.vehicles) models.push_back(FindVehicle(v.model, SourceDir() + "/vehicles"));
    world = std::make_unique<World>(s, models, *flow);
    std::vector<int> ids;
    std::vector<const VehicleModel*> limits;
    for (std::size_t i = 0; i < world->size(); ++i) {
      ids.push_back(world->id(i));
      limits.push_back(&world->model(i));
    }
    board = std::make_unique<CommandBoard>(ids, limits, true);
  }
  Scenario s;
  std::unique_ptr<FlowField> flow;
  std::vector<VehicleParams> models;
  std::unique_ptr<World> world;
  std::unique_ptr<CommandBoard> board;
};

template <typename W>
void WaitMatched(const W& w) {
  for (int i = 0; i < 250 && w.matched() < 1; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_GE(w.matched(), 1);
}

TEST(SimulatorPort, TheStepsClockAndEveryVehiclesNavigationGoOut) {
  Rig rig;
  auvmap::dds::Participant agent(kStepDomain, "test-agent", auvmap::dds::TransportProfile::kLocalhost);
  auto clock_r = agent.MakeReader<::auvmap::Clock>();
  auto nav_r = agent.MakeReader<::auvmap::NavEstimate>(auvmap::dds::kEveryVehicle);
  // What one vehicle's agent reads: its own navigation alone.
  auto own_nav_r = agent.MakeReader<::auvmap::NavEstimate>(auvmap::dds::VehiclePartition(2));
  SimulatorPort port(rig.s, kStepDomain, auvmap::dds::TransportProfile::kLocalhost, "", "");
  std::vector<NavFix> fixes;
  for (std::size_t i = 0; i < rig.world->size(); ++i) fixes.push_back(rig.world->Navigation(i));
  port.SetStep(*rig.world, fixes, true);
  // Announced again while the world waits, as the simulator does: the
  // same messages each time.
  std::vector<::auvmap::Clock> clocks;
  std::vector<::auvmap::NavEstimate> navs, own;
  for (int i = 0; i < 100 && (clocks.empty() || navs.size() < 2 || own.empty()); ++i) {
    port.Announce();
    nav_r.Wait(0.05);
    clock_r.TakeAll(clocks);
    nav_r.TakeAll(navs);
    own_nav_r.TakeAll(own);
  }
  ASSERT_FALSE(own.empty());
  for (const auto& n : own) EXPECT_EQ(n.vehicle_id(), 2u);
  ASSERT_FALSE(clocks.empty());
  EXPECT_EQ(clocks.back().step(), 0u);
  EXPECT_EQ(clocks.back().dt_s(), rig.s.time_step_s);
  ASSERT_GE(navs.size(), 2u);
  for (const auto& n : navs) {
    SCOPED_TRACE("vehicle " + std::to_string(n.vehicle_id()));
    const auto i = rig.world->IndexOf(n.vehicle_id());
    ASSERT_TRUE(i);
    const Vector3 start = rig.s.vehicles[*i].start_m;
    // The estimate at the start: the true position within the navigation
    // model's doubt.
    EXPECT_LT((Vector3(n.p_W()[0], n.p_W()[1], n.p_W()[2]) - start).norm(), 1.0);
    EXPECT_EQ(n.step(), 0u);
  }
}

TEST(SimulatorPort, EachVehicleTakesOnlyTheCommandsWrittenInItsOwnPartition) {
  Rig rig;
  SimulatorPort port(rig.s, kCommandDomain, auvmap::dds::TransportProfile::kLocalhost, "", "");
  auvmap::dds::Participant agent(kCommandDomain, "test-agent", auvmap::dds::TransportProfile::kLocalhost);
  auto cmd1_w = agent.MakeWriter<::auvmap::ActuatorCommand>(auvmap::dds::VehiclePartition(1));
  auto cmd2_w = agent.MakeWriter<::auvmap::ActuatorCommand>(auvmap::dds::VehiclePartition(2));
  auto anywhere_w = agent.MakeWriter<::auvmap::ActuatorCommand>();  // the default partition: no vehicle reads it
  WaitMatched(cmd1_w);
  WaitMatched(cmd2_w);
  ASSERT_TRUE(anywhere_w.Write(auvmap::dds::MakeCommand(1, 0, ActuatorState{0.3, 0.0, 1200.0})));
  // Vehicle 2's partition naming vehicle 1 first: refused, so vehicle 1
  // keeps its own command below.
  ASSERT_TRUE(cmd2_w.Write(auvmap::dds::MakeCommand(1, 0, ActuatorState{0.3, 0.0, 1200.0})));
  ASSERT_TRUE(cmd1_w.Write(auvmap::dds::MakeCommand(1, 0, ActuatorState{0.1, -0.05, 900.0})));
  ASSERT_TRUE(cmd2_w.Write(auvmap::dds::MakeCommand(2, 0, ActuatorState{-0.2, 0.0, 1000.0})));
  for (int i = 0; i < 100 && rig.board->counts().accepted + port.foreign_commands() < 3; ++i) {
    port.Wait(0.05);
    port.Drain(*rig.world, *rig.board);
  }
  EXPECT_EQ(rig.board->counts().accepted, 2u);
  EXPECT_EQ(port.foreign_commands(), 1u);
  EXPECT_EQ(rig.board->counts().rejected(), 0u);
  ASSERT_TRUE(rig.board->Complete(0));
  const std::vector<ActuatorState> applied = rig.board->Close(0);
  ASSERT_EQ(applied.size(), 2u);
  EXPECT_EQ(applied[0].rudder_rad, 0.1);
  EXPECT_EQ(applied[0].rpm, 900.0);
  EXPECT_EQ(applied[1].rudder_rad, -0.2);
}

TEST(SimulatorPort, SetpointsReachTheBoardAsTheVehiclesCommand) {
  Rig rig;
  SimulatorPort port(rig.s, kSetpointDomain, auvmap::dds::TransportProfile::kLocalhost, "", "");
  auvmap::dds::Participant agent(kSetpointDomain, "test-agent", auvmap::dds::TransportProfile::kLocalhost);
  auto sp_w = agent.MakeWriter<::auvmap::SetpointCommand>(auvmap::dds::VehiclePartition(1));
  auto cmd_w = agent.MakeWriter<::auvmap::ActuatorCommand>(auvmap::dds::VehiclePartition(2));
  WaitMatched(sp_w);
  WaitMatched(cmd_w);
  ::auvmap::SetpointCommand sp;
  sp.vehicle_id(1);
  sp.step(0);
  sp.heading_rad(2.0);
  sp.depth_m(4.0);
  sp.speed_m_s(1.25);
  ASSERT_TRUE(sp_w.Write(sp));
  ASSERT_TRUE(cmd_w.Write(auvmap::dds::MakeCommand(2, 0, ActuatorState{-0.2, 0.0, 1000.0})));
  for (int i = 0; i < 100 && rig.board->counts().accepted < 2; ++i) {
    port.Wait(0.05);
    port.Drain(*rig.world, *rig.board);
  }
  EXPECT_EQ(rig.board->counts().accepted, 2u);
  ASSERT_TRUE(rig.board->Complete(0));
  ASSERT_TRUE(rig.board->setpoints(0).has_value());
  EXPECT_EQ(rig.board->setpoints(0)->heading_rad, 2.0);
  EXPECT_EQ(rig.board->setpoints(0)->depth_m, 4.0);
  EXPECT_EQ(rig.board->setpoints(0)->speed_m_s, 1.25);
  EXPECT_FALSE(rig.board->setpoints(1).has_value());
}

TEST(SimulatorPort, TheLinkTableReachesTheTopicAndTheFile) {
  Rig rig(true);
  const std::string file = testing::TempDir() + "sim_port_links.json";
  std::remove(file.c_str());
  auvmap::dds::Participant agent(kLinksDomain, "test-agent", auvmap::dds::TransportProfile::kLocalhost);
  auto links_r = agent.MakeReader<::auvmap::CommsLinks>();
  SimulatorPort port(rig.s, kLinksDomain, auvmap::dds::TransportProfile::kLocalhost, "", file);
  std::vector<::auvmap::CommsLinks> got;
  for (int i = 0; i < 100 && got.empty(); ++i) {
    port.PublishLinks(*rig.world, rig.s.comms);
    links_r.Wait(0.05);
    links_r.TakeAll(got);
  }
  ASSERT_FALSE(got.empty());
  const LinkTable expected = LinkTable::Compute(
      {{1, rig.world->truth(0).eta.head<3>()}, {2, rig.world->truth(1).eta.head<3>()}}, rig.s.comms, 0, 0.0);
  ASSERT_EQ(got[0].links().size(), expected.loss.size());
  for (const auto& l : got[0].links())
    EXPECT_FLOAT_EQ(l.loss(), static_cast<float>(expected.Loss(l.from_id(), l.to_id())));
  std::ifstream in(file);
  ASSERT_TRUE(in) << file;
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("\"links\": [[1, 2, "), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("[2, 1, "), std::string::npos) << text.str();
}

}  // namespace
}  // namespace auvmap::simulator::dds
