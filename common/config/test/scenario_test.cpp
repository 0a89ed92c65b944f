#include "auvmap/common/config_files.hpp"
#include "auvmap/common/scenario.hpp"

#include <cctype>
#include <cstdlib>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/source_dir.hpp"

namespace auvmap {
namespace {

using ::testing::HasSubstr;

const char* kMinimal = R"(
name: t
grid: {cells: [10, 10, 2], spacing_m: [1, 1, 1]}
flow: {kind: uniform, velocity_m_s: [0.1, 0, 0]}
vehicles:
  - {id: 1, start_m: [1, 1, 1]}
  - {id: 2, start_m: [2, 1, 1]}
)";

std::string ErrorOf(const std::string& yaml) {
  try {
    ParseScenario(yaml, "test");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

// Replaces the first occurrence of `from` in the minimal scenario.
std::string With(const std::string& from, const std::string& to) {
  std::string s = kMinimal;
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

TEST(Scenario, ShippedScenariosLoadAndBuildTheirFlows) {
  for (const char* name : {"vortex", "channel3d", "paper65"}) {
    const Scenario s = LoadScenario(SourceDir() + "/scenarios/" + name + ".yaml");
    EXPECT_EQ(s.name, name);
    const Grid3 g = s.grid.ToGrid();
    const auto flow = MakeFlow(s);
    EXPECT_TRUE(flow->Velocity(g.CellCenter(g.size() / 2), 0.0).allFinite());
    for (const auto& v : s.vehicles) EXPECT_TRUE(g.Contains(v.start_m));
  }
  const Scenario v = LoadScenario(SourceDir() + "/scenarios/vortex.yaml");
  EXPECT_EQ(v.grid.cells, (std::array<int, 3>{40, 40, 2}));
  EXPECT_EQ(v.vehicles.size(), 5u);
  EXPECT_EQ(v.flow.kind, "lid_driven_cavity");
  EXPECT_DOUBLE_EQ(v.flow.cavity.side_m, 240.0);
  EXPECT_EQ(LoadScenario(SourceDir() + "/scenarios/channel3d.yaml").grid.cells, (std::array<int, 3>{42, 64, 16}));
  EXPECT_EQ(LoadScenario(SourceDir() + "/scenarios/paper65.yaml").grid.cells, (std::array<int, 3>{65, 43, 16}));
}

// The forecast: the agents' own flow and an error model on it, apart from
// the simulator's truth; the stated uncertainty goes to the map.
TEST(Scenario, TheForecastIsNotTheTruth) {
  const Scenario plain = ParseScenario(kMinimal, "test");
  EXPECT_FALSE(plain.forecast.DiffersFromTruth());
  const Scenario s = ParseScenario(std::string(kMinimal) + R"(
forecast:
  flow: {kind: uniform, velocity_m_s: [0.0, 0.2, 0]}
  error: {bias_m_s: [0.01, 0, 0], fraction: 0.3, length_scale_m: 4, seed: 9}
  uncertainty_m_s: 0.05
  uncertainty_time_s: 20
)", "test");
  ASSERT_TRUE(s.forecast.DiffersFromTruth());
  EXPECT_DOUBLE_EQ(s.map.flow_uncertainty_m_s, 0.05);
  EXPECT_DOUBLE_EQ(s.map.flow_error_time_s, 20.0);
  EXPECT_EQ(s.forecast.error.seed, 9u);
  const auto truth = MakeFlow(s);
  const auto forecast = MakeForecastFlow(s);
  const Vector3 p(5, 5, 1);
  EXPECT_EQ(truth->Velocity(p, 0.0), Vector3(0.1, 0, 0));
  const Vector3 d = forecast->Velocity(p, 0.0) - Vector3(0.01, 0.2, 0.0);
  EXPECT_GT(d.norm(), 0.0);   // the random part
  EXPECT_LT(d.norm(), 0.5);   // of 0.3 * 0.2 m/s RMS
  EXPECT_THAT(forecast->Describe(), HasSubstr("uniform flow [0, 0.2, 0] m/s with an error"));
}

TEST(Scenario, VehiclesInheritAndOverrideSensorAndNavigation) {
  const Scenario s = ParseScenario(With("  - {id: 2, start_m: [2, 1, 1]}",
                                        "  - {id: 2, start_m: [2, 1, 1], sensor: {noise_variance: 0.5}}") +
                                   "sensor: {noise_variance: 0.02}\n");
  EXPECT_DOUBLE_EQ(s.vehicles[0].sensor.noise_variance, 0.02);
  EXPECT_DOUBLE_EQ(s.vehicles[1].sensor.noise_variance, 0.5);
}

TEST(Scenario, ReadsTheBackseatAndTheGeodeticOrigin) {
  const Scenario s = ParseScenario(
      With("  - {id: 2, start_m: [2, 1, 1]}",
           "  - {id: 2, start_m: [2, 1, 1], backseat: {driver: huxley, host: 10.0.0.2, port: 29501, "
           "mission_start_utc: '13:30:15'}}\ngeodetic_origin: {lat_deg: 41.52, lon_deg: -70.67}"));
  EXPECT_EQ(s.vehicles[0].backseat.driver, "sim");
  EXPECT_EQ(s.vehicles[0].backseat.Command(), "actuators");
  const BackseatConfig& b = s.vehicles[1].backseat;
  EXPECT_EQ(b.driver, "huxley");
  EXPECT_EQ(b.Command(), "setpoints");
  EXPECT_EQ(b.host, "10.0.0.2");
  EXPECT_EQ(b.port, 29501);
  EXPECT_DOUBLE_EQ(b.mission_start_s, 13 * 3600 + 30 * 60 + 15);
  ASSERT_TRUE(s.geodetic_origin.has_value());
  EXPECT_DOUBLE_EQ(s.geodetic_origin->lat_deg, 41.52);
  EXPECT_DOUBLE_EQ(s.geodetic_origin->lon_deg, -70.67);
}

// The communication-range layer's keys, the gateway among them for a
// vehicle at sea with no comms model; unset, the gateway stays unset.
TEST(Scenario, ReadsTheCommunicationRangeLayer) {
  const Scenario s = ParseScenario(
      With("name: t", "name: t\nplanner: {alpha_comms: 10, comms_range_m: 130, comms_gateway_m: [5, 6, 0]}"));
  EXPECT_DOUBLE_EQ(s.planner.alpha_comms, 10.0);
  EXPECT_DOUBLE_EQ(s.planner.comms_range_m, 130.0);
  ASSERT_TRUE(s.planner.comms_gateway_m.has_value());
  EXPECT_EQ(*s.planner.comms_gateway_m, Vector3(5, 6, 0));
  EXPECT_FALSE(ParseScenario(With("name: t", "name: t")).planner.comms_gateway_m.has_value());
}

struct RuleCase {
  std::string from, to, message;
};
void PrintTo(const RuleCase& c, std::ostream* os) { *os << '"' << c.message << '"'; }

class ScenarioRule : public ::testing::TestWithParam<RuleCase> {};

TEST_P(ScenarioRule, NamesFieldValueAndRule) {
  const RuleCase& c = GetParam();
  EXPECT_THAT(ErrorOf(With(c.from, c.to)), HasSubstr(c.message));
}

INSTANTIATE_TEST_SUITE_P(
    EveryRule, ScenarioRule,
    ::testing::Values(
        RuleCase{"name: t", "name: t\nbogus: 1", "bogus: unknown key (known here:"},
        RuleCase{"name: t", "name: t\nduration_s: -5", "duration_s = -5: must be in (0, 864000] (10 days)"},
        RuleCase{"name: t", "name: t\ntime_step_s: 0", "time_step_s = 0: must be > 0 and <= duration_s"},
        RuleCase{"name: t", "name: t\nseed: -3", "seed = -3: must be a non-negative integer"},
        RuleCase{"cells: [10, 10, 2]", "cells: [10, 0, 2]", "grid.cells[1] (east) = 0: must be in [1, 4096]"},
        RuleCase{"cells: [10, 10, 2]", "cells: [10, 2.5, 2]", "grid.cells[1] (east) = 2.5: must be an integer"},
        RuleCase{"cells: [10, 10, 2]", "cells: [10, 10]", "grid.cells = [10, 10]: must be a list of 3 numbers"},
        RuleCase{"spacing_m: [1, 1, 1]", "spacing_m: [1, 1, -2]", "grid.spacing_m[2] (down) = -2: must be > 0"},
        RuleCase{"spacing_m: [1, 1, 1]", "spacing_m: [1, .nan, 1]", "grid.spacing_m[1] = .nan: must be a finite number"},
        RuleCase{"spacing_m: [1, 1, 1]", "spacing_m: [1, 1, 1], colour: red", "grid.colour: unknown key"},
        RuleCase{"name: t", "name: t\nmap: {prior_variance: 0}", "map.prior_variance = 0: must be finite and > 0"},
        RuleCase{"name: t", "name: t\nmap: {process_noise: -1}", "map.process_noise = -1: must be finite and >= 0"},
        RuleCase{"kind: uniform", "kind: vortex", "flow.kind = vortex: must be one of uniform, lid_driven_cavity"},
        RuleCase{"velocity_m_s: [0.1, 0, 0]", "velocity_m_s: [9, 0, 0]", "flow.velocity_m_s = 9: speed must be <= 5 m/s"},
        RuleCase{"{kind: uniform, velocity_m_s: [0.1, 0, 0]}", "{kind: lid_driven_cavity, reynolds: 5000}",
                 "flow.reynolds = 5000: must be in (0, 1000]"},
        RuleCase{"{kind: uniform, velocity_m_s: [0.1, 0, 0]}", "{kind: lid_driven_cavity, lid_speed_m_s: 0.1, modes: 3}",
                 "flow.modes: unknown key"},
        RuleCase{"{kind: uniform, velocity_m_s: [0.1, 0, 0]}", "{kind: channel, turbulence_intensity: 2}",
                 "flow.turbulence_intensity = 2: must be in [0, 1]"},
        RuleCase{"{kind: uniform, velocity_m_s: [0.1, 0, 0]}", "{kind: netcdf}", "flow.file = \"\": must name a NetCDF file"},
        RuleCase{"name: t", "name: t\nfield: {blobs: [{sigma_m: [1, 0, 1]}]}", "field.blobs[0].sigma_m[1] = 0: must be > 0"},
        RuleCase{"name: t", "name: t\nseed: 1\nseed: 2", "seed: duplicate key"},
        RuleCase{"name: t", "name: t\nterrain: {mounds: [{sigma_m: 0}]}", "terrain.mounds[0].sigma_m = 0: must be > 0"},
        RuleCase{"name: t", "name: t\nsimulator: {physics_dt_s: 0.3}",
                 "simulator.physics_dt_s = 0.3: must be <= 0.1 (the fins' time constants)"},
        RuleCase{"name: t", "name: t\nsimulator: {physics_dt_s: 0.03}",
                 "simulator.physics_dt_s = 0.03: must divide time_step_s (1 s) into whole steps"},
        RuleCase{"name: t", "name: t\nsimulator: {integrator: leapfrog}", "simulator.integrator = leapfrog: must be rk4 or euler"},
        RuleCase{"name: t", "name: t\nfield: {refine: 0}", "field.refine = 0: must be in [1, 8]"},
        RuleCase{"name: t", "name: t\nterrain: {seabed_depth_m: 1}", "vehicles[0].start_m = [1, 1, 1]: must lie above the seabed (1 m there)"},
        RuleCase{"name: t", "name: t\nsensor: {noise_variance: -1}", "sensor.noise_variance = -1: must be > 0"},
        RuleCase{"name: t", "name: t\nsensor: {rate_hz: 0}", "sensor.rate_hz = 0: must be in (0, 100]"},
        RuleCase{"  - {id: 2, start_m: [2, 1, 1]}", "  - {id: 2, start_m: [2, 1, 1], sensor: {noise_variance: -1}}",
                 "vehicles[1].sensor.noise_variance = -1: must be > 0"},
        RuleCase{"name: t", "name: t\nnavigation: {drift_fraction: -0.1}", "navigation.drift_fraction = -0.1: must be in [0, 0.2] (20% of distance)"},
        RuleCase{"name: t", "name: t\nnavigation: {depth_sigma_m: 0}", "navigation.depth_sigma_m = 0: must be > 0"},
        RuleCase{"  - {id: 2, start_m: [2, 1, 1]}", "  - {id: 1, start_m: [2, 1, 1]}",
                 "vehicles[1].id = 1: must be unique among the vehicles"},
        RuleCase{"  - {id: 2, start_m: [2, 1, 1]}", "  - {id: 2, start_m: [2, 50, 1]}",
                 "vehicles[1].start_m = [2, 50, 1]: must lie inside the grid"},
        RuleCase{"  - {id: 2, start_m: [2, 1, 1]}", "  - {id: 0, start_m: [2, 1, 1]}", "vehicles[1].id = 0: must be in [1, 65534] (65535 is the field server's)"},
        RuleCase{"  - {id: 2, start_m: [2, 1, 1]}", "  - {id: 2, start_m: [2, 1, 1], model: 'Big Sub'}",
                 "vehicles[1].model = Big Sub: must be a vehicle file name"},
        RuleCase{"  - {id: 2, start_m: [2, 1, 1]}", "  - {id: 2, start_m: [2, 1, 1], start_delay_s: -1}",
                 "vehicles[1].start_delay_s = -1: must be >= 0"},
        RuleCase{"  - {id: 2, start_m: [2, 1, 1]}", "  - {id: 2, start_m: [2, 1, 1], backseat: {driver: ecoRT}}",
                 "vehicles[1].backseat.driver = ecoRT: must be sim or huxley"},
        RuleCase{"  - {id: 2, start_m: [2, 1, 1]}", "  - {id: 2, start_m: [2, 1, 1], backseat: {command: rpm}}",
                 "vehicles[1].backseat.command = rpm: must be actuators or setpoints"},
        RuleCase{"  - {id: 2, start_m: [2, 1, 1]}",
                 "  - {id: 2, start_m: [2, 1, 1], backseat: {driver: huxley, command: actuators}}\n"
                 "geodetic_origin: {lat_deg: 41.5, lon_deg: -70.7}",
                 "vehicles[1].backseat.command = actuators: must be setpoints with the huxley driver"},
        RuleCase{"  - {id: 2, start_m: [2, 1, 1]}", "  - {id: 2, start_m: [2, 1, 1], backseat: {gpsd: '127.0.0.1:2947'}}",
                 "vehicles[1].backseat.gpsd = 127.0.0.1:2947: only with the huxley driver"},
        RuleCase{"  - {id: 2, start_m: [2, 1, 1]}", "  - {id: 2, start_m: [2, 1, 1], backseat: {ctd_port: /dev/ttyS0}}",
                 "vehicles[1].backseat.ctd_port = /dev/ttyS0: only with the huxley driver"},
        RuleCase{"  - {id: 2, start_m: [2, 1, 1]}", "  - {id: 2, start_m: [2, 1, 1], backseat: {ctd_fields: temperature}}",
                 "vehicles[1].backseat.ctd_fields = temperature: must be a list of names"},
        RuleCase{"  - {id: 2, start_m: [2, 1, 1]}", "  - {id: 2, start_m: [2, 1, 1], backseat: {port: 70000}}",
                 "vehicles[1].backseat.port = 70000: must be in [1, 65535]"},
        RuleCase{"  - {id: 2, start_m: [2, 1, 1]}",
                 "  - {id: 2, start_m: [2, 1, 1], backseat: {driver: huxley, mission_start_utc: '25:00:00'}}",
                 "vehicles[1].backseat.mission_start_utc = 25:00:00: must be a UTC time of day HH:MM:SS"},
        RuleCase{"  - {id: 2, start_m: [2, 1, 1]}", "  - {id: 2, start_m: [2, 1, 1], backseat: {driver: huxley}}",
                 "geodetic_origin = (missing): must be given where a vehicle's backseat.driver is huxley (vehicles[1])"},
        RuleCase{"name: t", "name: t\ngeodetic_origin: {lat_deg: 95, lon_deg: 0}", "geodetic_origin.lat_deg = 95: must be in [-89, 89]"},
        RuleCase{"  - {id: 2, start_m: [2, 1, 1]}", "  - {id: 2, start_m: [2, 1, 1], speed: 3}", "vehicles[1].speed: unknown key"},
        RuleCase{"vehicles:\n  - {id: 1, start_m: [1, 1, 1]}\n  - {id: 2, start_m: [2, 1, 1]}\n", "vehicles: []\n",
                 "vehicles = []: must list at least one vehicle"},
        RuleCase{"name: t", "name: t\nplanner: {kind: greedy}", "planner.kind = greedy: must be nmpc or lawnmower"},
        RuleCase{"name: t", "name: t\nplanner: {horizon_steps: 0}", "planner.horizon_steps = 0: must be in [1, 100]"},
        RuleCase{"name: t", "name: t\nplanner: {gain: entropy}", "planner.gain = entropy: must be information or variance"},
        RuleCase{"name: t", "name: t\nplanner: {flat_gain: 2}", "planner.flat_gain = 2: must be in [0, 1]"},
        RuleCase{"name: t", "name: t\nplanner: {flat_for_steps: 0}", "planner.flat_for_steps = 0: must be in [1, 100]"},
        RuleCase{"name: t", "name: t\nplanner: {alpha_stay: -1}", "planner.alpha_stay = -1: must be >= 0"},
        RuleCase{"name: t", "name: t\nplanner: {stay_below: 1}", "planner.stay_below = 1: must be in (0, 1)"},
        RuleCase{"name: t", "name: t\nplanner: {flat_horizon_steps: 200}",
                 "planner.flat_horizon_steps = 200: must be in [0, 100]"},
        RuleCase{"name: t", "name: t\nplanner: {alpha_coll: -1}", "planner.alpha_coll = -1: must be >= 0"},
        RuleCase{"name: t", "name: t\nplanner: {alpha_comms: -0.5}", "planner.alpha_comms = -0.5: must be >= 0"},
        RuleCase{"name: t", "name: t\nplanner: {comms_range_m: -1}", "planner.comms_range_m = -1: must be >= 0"},
        RuleCase{"name: t", "name: t\nplanner: {comms_gateway_m: [0, 0]}",
                 "planner.comms_gateway_m = [0, 0]: must be a list of 3 numbers"},
        RuleCase{"name: t", "name: t\nplanner: {lane_spacing_m: 0}", "planner.lane_spacing_m = 0: must be > 0"},
        RuleCase{"name: t", "name: t\ncomms: {loss_at_range: 1.5}", "comms.loss_at_range = 1.5: must be in [0, 1]"},
        RuleCase{"name: t", "name: t\ncomms: {enabled: maybe}", "comms.enabled = maybe: must be true or false"},
        RuleCase{"name: t", "name: t\ncomms: {shore_m: [1, 2]}", "comms.shore_m = [1, 2]: must be a list of 3 numbers"},
        RuleCase{"name: t", "name: t\ncomms: {modem: {mac: csma}}", "comms.modem.mac = csma: must be tdma or aloha"},
        RuleCase{"name: t", "name: t\ncomms: {modem: {frame_bytes: 8}}", "comms.modem.frame_bytes = 8: must be in [16, 2048]"},
        RuleCase{"name: t", "name: t\ncomms: {modem: {bit_rate_bps: 1}}", "comms.modem.bit_rate_bps = 1: must be in [10, 1e6]"},
        RuleCase{"name: t", "name: t\ncomms: {modem: {rate: 1}}", "comms.modem.rate: unknown key"},
        RuleCase{"name: t", "name: t\ncomms: {full_link_windows_s: [[10, 5]]}",
                 "comms.full_link_windows_s[0][1] = 5: must be > the window's start"},
        RuleCase{"name: t", "name: t\ncomms: {full_link_windows_s: [7]}",
                 "comms.full_link_windows_s[0]: must be a list [start_s, end_s]"},
        RuleCase{"name: t", "name: t\ncomms: {ip_vehicles: [2]}",
                 "comms.ip_vehicles = a list of 1: needs a modem (comms.modem): without one every link is IP"},
        RuleCase{"name: t", "name: t\ncomms: {modem: {}, ip_vehicles: [9]}",
                 "comms.ip_vehicles[0] = 9: must be a vehicle of the fleet"},
        RuleCase{"name: t", "name: t\ncomms: {modem: {}, ip_vehicles: [2, 2]}",
                 "comms.ip_vehicles[1] = 2: must not repeat a vehicle"},
        RuleCase{"name: t", "name: t\ncomms: {modem: {}, ip_vehicles: [1.5]}",
                 "comms.ip_vehicles[0] = 1.5: must be a vehicle id (a whole number >= 1)"},
        RuleCase{"name: t", "name: t\nforecast: {error: {fraction: 0.1, rms_m_s: 0.1}}",
                 "forecast.error.rms_m_s = 0.1: must not be given with fraction"},
        RuleCase{"name: t", "name: t\nforecast: {error: {length_scale_m: 0}}",
                 "forecast.error.length_scale_m = 0: must be in (0, 1e6] m"},
        RuleCase{"name: t", "name: t\nforecast: {flow: {kind: netcdf}}", "forecast.flow.file = \"\": must name a NetCDF file"},
        RuleCase{"name: t", "name: t\nforecast: {uncertainty_m_s: -0.1}",
                 "forecast.uncertainty_m_s = -0.1: must be in [0, 5] m/s"},
        RuleCase{"name: t", "name: t\nforecast: {errors: {}}", "forecast.errors: unknown key"},
        RuleCase{"grid: {cells: [10, 10, 2], spacing_m: [1, 1, 1]}", "grid: 5", "grid: must be a mapping"}),
    // Test names: the case number and the field the message names.
    [](const ::testing::TestParamInfo<RuleCase>& rule) {
      std::string name = std::to_string(rule.index) + "_";
      for (char ch : rule.param.message.substr(0, rule.param.message.find(':')))
        name += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
      return name;
    });

// A scenario built in code is checked by the same rules, with the same
// messages, as one read from a file.
TEST(Scenario, AScenarioBuiltInCodeIsCheckedByTheFilesRules) {
  auto message = [](auto edit) {
    Scenario s;
    s.vehicles.push_back(VehicleConfig{});
    s.vehicles[0].start_m = Vector3(5, 5, 0.5);
    edit(s);
    try {
      s.ValidateOrThrow();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message([](Scenario&) {}), "accepted");
  EXPECT_EQ(message([](Scenario& s) { s.simulator.physics_dt_s = 0.3; }),
            "simulator.physics_dt_s = 0.3: must be <= 0.1 (the fins' time constants)");
  EXPECT_EQ(message([](Scenario& s) { s.planner.horizon_steps = 0; }), "planner.horizon_steps = 0: must be in [1, 100]");
  EXPECT_EQ(message([](Scenario& s) { s.grid.cells[2] = 0; }), "grid.cells[2] (down) = 0: must be in [1, 4096]");
  EXPECT_EQ(message([](Scenario& s) { s.comms.loss_at_range = 1.5; }), "comms.loss_at_range = 1.5: must be in [0, 1]");
  EXPECT_EQ(message([](Scenario& s) { s.field.refine = 0; }), "field.refine = 0: must be in [1, 8]");
  EXPECT_EQ(message([](Scenario& s) { s.flow.kind = "vortex"; }),
            "flow.kind = vortex: must be one of uniform, lid_driven_cavity, channel, netcdf");
  EXPECT_EQ(message([](Scenario& s) { s.vehicles[0].sensor.noise_variance = -1; }).rfind("vehicles[0].sensor.noise_variance = -1", 0),
            0u);
  EXPECT_EQ(message([](Scenario& s) { s.vehicles[0].start_delay_s = -1; }), "vehicles[0].start_delay_s = -1: must be >= 0");
  EXPECT_EQ(message([](Scenario& s) { s.terrain.mounds.push_back(Mound{0, 0, 1, 0}); }),
            "terrain.mounds[0].sigma_m = 0: must be > 0");
}

TEST(Scenario, BrokenYamlAndMissingFilesSayWhere) {
  EXPECT_THAT(ErrorOf("grid: [1, 2"), HasSubstr("test: not valid YAML"));
  try {
    LoadScenario("/nonexistent/x.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("scenario file '/nonexistent/x.yaml': cannot be read"));
  }
}

}  // namespace
}  // namespace auvmap
