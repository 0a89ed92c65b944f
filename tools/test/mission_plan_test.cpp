// The launcher's core without processes: every run option rule with its
// message, the processes' command lines, the fault schedule's timing on
// the simulated and the wall clock, and the summary's assembly.
#include <gtest/gtest.h>

#include <cmath>

#include "auvmap/common/demand.hpp"
#include "mission_plan.hpp"

namespace auvmap::tools {
namespace {

using nlohmann::json;

Scenario Fleet3() {
  return ParseScenario(R"(
name: three
duration_s: 120
grid: {cells: [10, 10, 1], origin_m: [0, 0, 2]}
flow: {kind: uniform, velocity_m_s: [0, 0, 0]}
vehicles:
  - {id: 1, start_m: [2, 2, 2.5]}
  - {id: 2, start_m: [2, 5, 2.5]}
  - {id: 3, start_m: [2, 8, 2.5]}
)");
}

std::string Message(const RunOptions& o, const Scenario& s) {
  try {
    CheckRunOptions(o, s);
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(RunOptions, EveryRuleNamesTheOptionTheValueAndTheRule) {
  const Scenario s = Fleet3();
  auto with = [&](auto edit) {
    RunOptions o;
    edit(o);
    return Message(o, s);
  };
  EXPECT_EQ(with([](RunOptions&) {}), "accepted");
  EXPECT_EQ(with([](RunOptions& o) { o.planner = "greedy"; }), "--planner = greedy: must be nmpc or lawnmower");
  EXPECT_EQ(with([](RunOptions& o) { o.realtime = -1; }), "--realtime = -1: must be in [0, 10000] (0: lockstep)");
  EXPECT_EQ(with([](RunOptions& o) { o.pace = 2e4; }), "--pace = 20000: must be in [0, 10000] (0: as fast as the agents)");
  EXPECT_EQ(with([](RunOptions& o) { o.pace = 4, o.realtime = 2; }),
            "--pace = 4: paces a lockstep run; it cannot go with --realtime");
  EXPECT_EQ(with([](RunOptions& o) { o.domain = 300; }), "--domain = 300: must be in [0, 232]");
  EXPECT_EQ(with([](RunOptions& o) { o.transport = "udp"; }), "--transport = udp: must be default or localhost");
  EXPECT_EQ(with([](RunOptions& o) { o.link_loss = 1.0; }), "--link-loss = 1: must be in [0, 1)");
  EXPECT_EQ(with([](RunOptions& o) { o.link_loss = 0.2, o.transport = "default"; }),
            "--link-loss = 0.2: needs --transport localhost (on several hosts, a fleet file's faults inject loss)");
  EXPECT_EQ(with([](RunOptions& o) { o.link_loss = 0.2, o.security = "certs"; }),
            "--link-loss = 0.2: needs security off (the loss gate reads the RTPS submessages, which security encrypts)");
  EXPECT_EQ(with([](RunOptions& o) { o.process_faults = {{"crash", "auvmap-agent-1", 10, -1}}; }),
            "process fault 1: kind = crash: must be kill, stop, pause or leave");
  EXPECT_EQ(with([](RunOptions& o) { o.process_faults = {{"leave", "auvmap-fieldserver", 10, -1}}; }),
            "process fault 1: process = auvmap-fieldserver: must be an agent of the fleet (a vehicle leaves)");
  EXPECT_EQ(with([](RunOptions& o) { o.process_faults = {{"kill", "auvmap-agent-1", 10, -1}, {"kill", "auvmap-agent-1", -5, -1}}; }),
            "process fault 2: at_s = -5: must be a simulated time >= 0");
  EXPECT_EQ(with([](RunOptions& o) { o.process_faults = {{"pause", "auvmap-agent-1", 10, 0}}; }),
            "process fault 1: after_wall_s = 0: a pause must end: must be > 0 wall seconds");
  EXPECT_EQ(with([](RunOptions& o) { o.process_faults = {{"kill", "auvmap-agent-9", 10, 1}}; }),
            "process fault 1: process = auvmap-agent-9: must be the field server or an agent of the fleet");
}

TEST(RunOptions, TheVehicleLinksRules) {
  const Scenario flat = Fleet3();
  Scenario s = Fleet3();
  s.geodetic_origin = GeodeticOrigin{41.5, -70.7};
  auto with = [&](const Scenario& sc, auto edit) {
    RunOptions o;
    o.realtime = 2;
    edit(o);
    return Message(o, sc);
  };
  EXPECT_EQ(with(s, [](RunOptions& o) { o.frontseat = "huxley"; }), "accepted");
  EXPECT_EQ(with(s, [](RunOptions& o) { o.frontseat = "huxley:29500", o.command_mode = "setpoints"; }), "accepted");
  EXPECT_EQ(with(s, [](RunOptions& o) { o.command_mode = "fins"; }), "--command-mode = fins: must be actuators or setpoints");
  EXPECT_EQ(with(s, [](RunOptions& o) { o.frontseat = "ecort"; }),
            "--frontseat = ecort: must be huxley or huxley:PORT (vehicle i on PORT + i, within 65535)");
  EXPECT_EQ(with(s, [](RunOptions& o) { o.frontseat = "huxley:65534"; }),
            "--frontseat = huxley:65534: must be huxley or huxley:PORT (vehicle i on PORT + i, within 65535)");
  EXPECT_EQ(with(s, [](RunOptions& o) { o.frontseat = "huxley", o.command_mode = "actuators"; }),
            "--command-mode = actuators: a frontseat takes setpoints only (--frontseat huxley)");
  EXPECT_EQ(with(s, [](RunOptions& o) { o.frontseat = "huxley", o.realtime = 0; }),
            "--realtime = 0: must be > 0 with --frontseat (a frontseat keeps its own time)");
  EXPECT_EQ(with(flat, [](RunOptions& o) { o.frontseat = "huxley"; }),
            "--frontseat = huxley: scenario three has no geodetic_origin (latitude and longitude go on the wire)");
  EXPECT_EQ(with(s, [](RunOptions& o) { o.frontseat_faults = {"2:drop@30"}; }),
            "--frontseat-faults = 2:drop@30: needs --frontseat huxley");
}

TEST(MissionProcesses, WithTheFrontseatEveryAgentIsOnTheHuxleyDriverToItsVehiclesPort) {
  RunOptions o;
  o.realtime = 1;
  o.frontseat = "huxley";
  o.frontseat_faults = {"2:drop@30"};
  const Scenario s = Fleet3();
  MissionPaths p{"/bin/sim", "/bin/agent", "/bin/fs", "/s.yaml", "/vehicles", "/out", "", {}, 42};
  const auto lines = MissionProcesses(o, s, PlannerKind::kNmpc, p);
  auto has = [](const ProcessLine& l, const std::vector<std::string>& seq) {
    return std::search(l.argv.begin(), l.argv.end(), seq.begin(), seq.end()) != l.argv.end();
  };
  const int base = 20000 + 64 * 42;
  EXPECT_TRUE(has(lines[1], {"--vehicle-driver", "huxley", "--huxley", "127.0.0.1:" + std::to_string(base)}));
  EXPECT_TRUE(has(lines[3], {"--vehicle-driver", "huxley", "--huxley", "127.0.0.1:" + std::to_string(base + 2)}));
  EXPECT_TRUE(has(lines[4], {"--frontseat", "huxley:" + std::to_string(base), "--frontseat-faults", "2:drop@30"}));
  EXPECT_TRUE(has(lines[4], {"--mode", "realtime"}));
}

TEST(RunOptions, TheScenarioTakesTheFleetSeedAndDuration) {
  RunOptions o;
  o.agents = 2;
  o.seed = 7;
  o.duration_s = 60;
  const Scenario s = MissionScenario(Fleet3(), o);
  EXPECT_EQ(s.vehicles.size(), 2u);
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.duration_s, 60.0);
  o.duration_s = NAN;
  EXPECT_THROW(MissionScenario(Fleet3(), o), InputError);
  EXPECT_EQ(ResultsDir(RunOptions{}, s, PlannerKind::kLawnmower), "results/three-lawnmower-7");
}

TEST(MissionProcesses, FieldServerFirstSimulatorLastEachWithItsOptions) {
  RunOptions o;
  o.link_loss = 0.1;
  o.time_budget_ms = 40;
  o.pace = 3;
  const Scenario s = Fleet3();
  MissionPaths p{"/bin/sim", "/bin/agent", "/bin/fs", "/s.yaml", "/vehicles", "/out", "", {}, 42};
  const auto lines = MissionProcesses(o, s, PlannerKind::kNmpc, p);
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(lines[0].name, "auvmap-fieldserver");
  EXPECT_EQ(lines[2].name, "auvmap-agent-2");
  EXPECT_EQ(lines[4].name, "auvmap-sim");
  auto has = [](const ProcessLine& l, const std::vector<std::string>& seq) {
    return std::search(l.argv.begin(), l.argv.end(), seq.begin(), seq.end()) != l.argv.end();
  };
  for (const auto& l : lines) {
    EXPECT_TRUE(has(l, {"--domain", "42"})) << l.name;
    EXPECT_TRUE(has(l, {"--vehicles", "3"})) << l.name;
  }
  EXPECT_EQ(lines[0].argv[0], "/bin/fs");
  EXPECT_TRUE(has(lines[0], {"--out", "/out"}));
  EXPECT_TRUE(has(lines[0], {"--link-loss", "0.100000"}));
  EXPECT_TRUE(has(lines[2], {"--id", "2", "--planner", "nmpc", "--journal", "/out/journals/agent-2.db"}));
  EXPECT_TRUE(has(lines[2], {"--time-budget-ms", "40.000000"}));
  EXPECT_TRUE(has(lines[4], {"--mode", "lockstep", "--pace", "3.000000"}));
  EXPECT_TRUE(has(lines[4], {"--wait-readers", "4"}));  // three agents and the field server
  EXPECT_FALSE(has(lines[4], {"--link-loss"}));  // the simulator's links are lossless
  EXPECT_EQ(ShellLine({"/bin/a", "x y", "it's"}), "/bin/a 'x y' \"it's\"");
}

TEST(FaultSchedule, FaultsFireOnTheSimulatedClockAndEndAfterTheirWallTime) {
  FaultSchedule f({{"kill", "auvmap-agent-1", 30, 2}, {"stop", "auvmap-agent-2", 40, 5}, {"pause", "auvmap-agent-3", 35, 6}});
  const auto all = [](const std::string&) { return true; };
  EXPECT_TRUE(f.Due(29.0, 100.0, all).empty());
  auto a = f.Due(30.0, 101.0, all);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].kind, FaultAction::Kind::kKill);
  EXPECT_EQ(a[0].process, "auvmap-agent-1");
  EXPECT_TRUE(f.Due(31.0, 102.9, all).empty());  // the restart waits 2 wall s
  a = f.Due(36.0, 103.0, all);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0].kind, FaultAction::Kind::kRestart);
  EXPECT_EQ(a[1].kind, FaultAction::Kind::kPause);
  a = f.Due(45.0, 104.0, all);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].kind, FaultAction::Kind::kStop);
  a = f.Due(60.0, 109.0, all);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].kind, FaultAction::Kind::kResume);
  EXPECT_TRUE(f.Due(200.0, 500.0, all).empty());  // a stop is never undone, each fault fires once
  const json& log = f.log();
  ASSERT_EQ(log.size(), 3u);
  EXPECT_EQ(log[0]["at_s"], 30.0);
  EXPECT_EQ(log[0]["restarted_wall_s"], 103.0);
  EXPECT_EQ(log[1]["kind"], "pause");
  EXPECT_EQ(log[1]["resumed_wall_s"], 109.0);
  EXPECT_FALSE(log[2].contains("resumed_wall_s"));
}

TEST(FaultSchedule, AVehicleLeavesByItselfOnTheSimulatedClock) {
  RunOptions o;
  o.process_faults = {ParseLeave("2@40.5")};
  EXPECT_EQ(o.process_faults[0].process, "auvmap-agent-2");
  EXPECT_THROW(ParseLeave("2"), InputError);
  EXPECT_THROW(ParseLeave("x@4"), InputError);
  EXPECT_THROW(ParseLeave("2@-1"), InputError);
  const Scenario s = Fleet3();
  MissionPaths p{"/bin/sim", "/bin/agent", "/bin/fs", "/s.yaml", "/vehicles", "/out", "", {}, 42};
  const auto lines = MissionProcesses(o, s, PlannerKind::kLawnmower, p);
  auto has = [](const ProcessLine& l, const std::vector<std::string>& seq) {
    return std::search(l.argv.begin(), l.argv.end(), seq.begin(), seq.end()) != l.argv.end();
  };
  EXPECT_TRUE(has(lines[2], {"--leave-at-s", "40.5"}));
  EXPECT_FALSE(has(lines[1], {"--leave-at-s"}));
  FaultSchedule f(o.process_faults);
  EXPECT_TRUE(f.empty());  // nothing for the supervisor to do
  EXPECT_EQ(f.log()[0]["note"], "the agent leaves by itself");
}

TEST(FaultSchedule, AProcessNotRunningIsNotedAndSkipped) {
  FaultSchedule f({{"kill", "auvmap-fieldserver", 10, 1}});
  EXPECT_TRUE(f.Due(10.0, 5.0, [](const std::string&) { return false; }).empty());
  EXPECT_EQ(f.log()[0]["note"], "was not running");
  EXPECT_TRUE(f.Due(20.0, 50.0, [](const std::string&) { return true; }).empty());
}

TEST(Summary, TheLaunchersViewTheMetricsAndTheEventsInOneDocument) {
  RunOptions o;
  o.realtime = 2;
  const Scenario s = Fleet3();
  const json metrics = {{"scenario", "ignored"}, {"dds_domain", 99}, {"sim_time_s", 120.0},
                        {"rejects", {{"1", 0}, {"fieldserver", 4}}}, {"rmse", {{"final", 0.2}}}};
  SummaryParts p;
  p.options = &o;
  p.scenario = &s;
  p.scenario_file = "/abs/three.yaml";
  p.planner = "nmpc";
  p.agents = {1, 2, 3};
  p.domain = 17;
  p.wall_s = 70.0;
  p.sim_wall_s = 60.0;
  p.metrics = &metrics;
  p.crashes = json::array({{{"kind", "crash"}, {"process", "auvmap-agent-2"}}});
  p.event_lines = {R"({"kind": "terrain_contact", "vehicle": 1})", "not json", ""};
  p.processes = {{"auvmap-sim", "exited with status 0", true, 0, 50.0, {{10.0, 40.0}}}};
  const json j = AssembleSummary(p);
  EXPECT_EQ(j["scenario"], "three");
  EXPECT_EQ(j["dds_domain"], 17);
  EXPECT_EQ(j["mode"], "realtime");
  EXPECT_EQ(j["scenario_file"], "/abs/three.yaml");
  EXPECT_DOUBLE_EQ(j["realtime_factor"].get<double>(), 2.0);
  EXPECT_EQ(j["rmse"]["final"], 0.2);
  ASSERT_EQ(j["events"].size(), 3u);  // the crash, the simulator's event, the field server's rejects
  EXPECT_EQ(j["events"][1]["kind"], "terrain_contact");
  EXPECT_EQ(j["events"][2], (json{{"kind", "rejects"}, {"process", "fieldserver"}, {"count", 4}}));
  EXPECT_EQ(j["processes"][0]["peak_rss_mb"], 50.0);
  EXPECT_FALSE(j.contains("process_faults"));
}

TEST(Launcher, SeedsAndClocksReadAsTheyAreWritten) {
  EXPECT_EQ(ParseSeeds("1-3,7"), (std::vector<long long>{1, 2, 3, 7}));
  EXPECT_THROW(ParseSeeds("3-1"), InputError);
  EXPECT_EQ(Clock(65), "1:05");
  EXPECT_EQ(Clock(3725), "1:02:05");
  EXPECT_EQ(Clock(-1), "--:--");
  EXPECT_EQ(ProgressLine(60, 120, 0.5, 30).substr(0, 32), "[###############...............]");
}

}  // namespace
}  // namespace auvmap::tools
