// The frontseat host over real loopback TCP: a backseat connects to a
// vehicle's port, hears its navigation, gets control with its heartbeat,
// has its setpoints flown by the world, and is dropped by a drop fault;
// the options' rules.
#include "auvmap/simulator/frontseat/frontseat_host.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <thread>

#include "auvmap/backseat/huxley.hpp"
#include "auvmap/common/config_files.hpp"
#include "auvmap/common/demand.hpp"
#include "auvmap/common/scenario.hpp"
#include "auvmap/common/source_dir.hpp"

namespace auvmap::simulator::frontseat {
namespace {

namespace hx = backseat::huxley;
using ::testing::HasSubstr;

Scenario Basin(const std::string& extra = "geodetic_origin: {lat_deg: 41.52, lon_deg: -70.67}\n") {
  return ParseScenario(R"(
name: basin
duration_s: 60
time_step_s: 1
grid: {cells: [40, 40, 4], spacing_m: [1, 1, 1], origin_m: [0, 0, 1]}
flow: {kind: uniform, velocity_m_s: [0.05, 0, 0]}
vehicles:
  - {id: 1, start_m: [5, 5, 3], heading_deg: 45}
  - {id: 4, start_m: [9, 5, 3], heading_deg: 90}
)" + extra, "test");
}

std::string InputErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

/// Lines from the host until `address` has come (at most 2 s).
std::vector<std::string> ReadUntil(LineConnection& c, const std::string& address) {
  std::vector<std::string> got;
  for (int i = 0; i < 200; ++i) {
    for (auto& l : c.ReadLines()) got.push_back(l);
    for (const auto& l : got)
      if (l.find(address) != std::string::npos) return got;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return got;
}

TEST(FrontseatHost, PlaysEachVehicleOnItsOwnPortAndFliesTheBackseatsSetpoints) {
  const Scenario s = Basin();
  const auto flow = MakeFlow(s);
  World w(s, std::vector<VehicleParams>(2, ReferenceVehicle()), *flow);
  FrontseatListen listen;
  listen.base_port = 0;
  FrontseatHost host(s, w, listen, {{4, ParseFrontseatFaults("drop@5", "--frontseat-faults")}});
  ASSERT_NE(host.port(0), host.port(1));
  std::string why;
  auto c = LineConnection::Connect("127.0.0.1", host.port(1), 2.0, &why);
  ASSERT_TRUE(c) << why;
  auto step = [&] {
    host.Wait(0.05);
    host.Poll(w.t());
    std::vector<NavFix> navs;
    host.Fly(w);
    const StepReport rep = w.Step(std::vector<ActuatorState>(2));
    for (std::size_t i = 0; i < w.size(); ++i) navs.push_back(w.Navigation(i));
    host.AfterStep(w, navs, rep);
    return navs;
  };
  for (int i = 0; i < 20 && !host.emulator(1).connected(); ++i) step();
  ASSERT_TRUE(host.emulator(1).connected());
  EXPECT_FALSE(host.emulator(0).connected());
  step();
  // The navigation is vehicle 4's, at its estimated position on the origin.
  std::vector<std::string> got = ReadUntil(*c, "BFNVG");
  bool nvg = false;
  for (const auto& l : got) {
    const auto p = backseat::ParseSentence(l);
    ASSERT_TRUE(p.value) << l << ": " << p.error;
    if (p.value->address() != "BFNVG") continue;
    const auto n = hx::ParseNvg(*p.value);
    ASSERT_TRUE(n.value) << n.error;
    const Vector3 ned = LocalFrame(*s.geodetic_origin).ToNed(n.value->lat_deg, n.value->lon_deg, n.value->depth_m);
    EXPECT_NEAR(ned.x(), w.truth(1).eta[0], 0.5);
    EXPECT_NEAR(ned.y(), w.truth(1).eta[1], 0.5);
    nvg = true;
  }
  EXPECT_TRUE(nvg);
  // A heartbeat hands control over; the setpoints are then the world's.
  ASSERT_TRUE(c->Write(hx::Format(hx::Sts{w.t(), true, "ok"})));
  step();
  EXPECT_TRUE(host.emulator(1).backseat_control());
  hx::Rmb r;
  r.time_s = w.t();
  r.heading_rad = 3.0;
  r.vertical = 2.5;
  r.speed = 1.2;
  ASSERT_TRUE(c->Write(hx::Format(r)));
  step();
  ASSERT_TRUE(w.setpoints(1).has_value());
  EXPECT_NEAR(w.setpoints(1)->heading_rad, 3.0, 1e-4);  // degrees on the wire
  EXPECT_DOUBLE_EQ(w.setpoints(1)->depth_m, 2.5);
  // Vehicle 1 has no backseat: it flies its launch heading and depth.
  ASSERT_TRUE(w.setpoints(0).has_value());
  EXPECT_NEAR(w.setpoints(0)->heading_rad, 45.0 * 3.14159265358979 / 180.0, 1e-9);
  EXPECT_DOUBLE_EQ(w.setpoints(0)->depth_m, 3.0);
  // The drop fault at t = 5 closes the link; the backseat sees it closed.
  while (w.t() < 6.0) step();
  EXPECT_FALSE(host.emulator(1).connected());
  for (int i = 0; i < 100 && c->open(); ++i) {
    c->ReadLines();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_FALSE(c->open());
  EXPECT_THAT(host.Figures()[1], HasSubstr("frontseat of vehicle 4: connections 1"));
}

TEST(FrontseatHost, OptionsAndScenarioRules) {
  EXPECT_EQ(ParseFrontseatListen("--frontseat", "huxley:29600").base_port, 29600);
  EXPECT_EQ(ParseFrontseatListen("--frontseat", "huxley").base_port, 29500);
  EXPECT_EQ(InputErrorOf([] { ParseFrontseatListen("--frontseat", "ecort:1"); }),
            "--frontseat = ecort:1: the protocol must be huxley (Bluefin's payload interface)");
  EXPECT_EQ(InputErrorOf([] { ParseFrontseatListen("--frontseat", "huxley:99999"); }),
            "--frontseat = huxley:99999: the port must be an integer in [0, 65535] (0: any free ports)");
  EXPECT_EQ(ParseVehicleFaults("--frontseat-faults", "3:drop@60").first, 3);
  EXPECT_THAT(InputErrorOf([] { ParseVehicleFaults("--frontseat-faults", "drop@60"); }),
              HasSubstr("--frontseat-faults = drop@60: must be VEHICLE_ID:FAULTS"));
  EXPECT_THAT(InputErrorOf([] { ParseVehicleFaults("--frontseat-faults", "3:explode@60"); }),
              HasSubstr("the kind must be refuse, takeback, drop, malformed or stale"));
  const Scenario s = Basin();
  const auto flow = MakeFlow(s);
  World w(s, std::vector<VehicleParams>(2, ReferenceVehicle()), *flow);
  FrontseatListen any;
  any.base_port = 0;
  EXPECT_EQ(InputErrorOf([&] { FrontseatHost(s, w, any, {{9, {}}}); }),
            "--frontseat-faults = 9:...: vehicle 9 is not a vehicle of the scenario");
  const Scenario flat = Basin("");
  EXPECT_THAT(InputErrorOf([&] { FrontseatHost(flat, w, any, {}); }), HasSubstr("geodetic_origin = (missing)"));
}

}  // namespace
}  // namespace auvmap::simulator::frontseat
