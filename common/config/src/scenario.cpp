#include "auvmap/common/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/format.hpp"
#include "auvmap/common/yaml_reader.hpp"

namespace auvmap {
namespace {

using internal::FormatNumber;
using yaml::Fail;
using yaml::Require;
using yaml::Section;
using yaml::Vec;

void ReadSensor(Section s, SensorConfig& c) {
  c.noise_variance = s.Positive("noise_variance", c.noise_variance);
  c.rate_hz = s.Number("rate_hz", c.rate_hz);
  s.Done();
  c.ValidateOrThrow(s.path());
}

void ReadNavigation(Section s, NavigationConfig& c) {
  for (auto [key, ref] : {std::pair<const char*, double*>{"initial_sigma_m", &c.initial_sigma_m},
                          {"drift_fraction", &c.drift_fraction},
                          {"scale_fraction", &c.scale_fraction},
                          {"drift_correlation_m", &c.drift_correlation_m},
                          {"random_walk_m2_per_s", &c.random_walk_m2_per_s},
                          {"depth_sigma_m", &c.depth_sigma_m},
                          {"gnss_sigma_m", &c.gnss_sigma_m},
                          {"gnss_max_depth_m", &c.gnss_max_depth_m},
                          {"acoustic_fix_interval_s", &c.acoustic_fix_interval_s},
                          {"acoustic_sigma_m", &c.acoustic_sigma_m}})
    *ref = s.Number(key, *ref);
  s.Done();
  c.ValidateOrThrow(s.path());
}

void ReadGrid(Section s, GridConfig& g) {
  const char* const names[3] = {"north", "east", "down"};
  if (s.Has("cells")) {
    const Vector3 v = s.Vec3("cells", Vector3::Zero());
    for (int a = 0; a < 3; ++a) {
      const std::string p = s.P("cells") + "[" + std::to_string(a) + "] (" + names[a] + ")";
      Require(v[a] == std::floor(v[a]), p, v[a], "must be an integer");
      Require(std::abs(v[a]) <= 1e9, p, v[a], "must be in [1, 4096]");
      g.cells[static_cast<std::size_t>(a)] = static_cast<int>(v[a]);
    }
  }
  g.spacing_m = s.Vec3("spacing_m", g.spacing_m);
  g.origin_m = s.Vec3("origin_m", g.origin_m);
  s.Done();
  g.ValidateOrThrow(s.path());
}

void ReadMap(Section s, FieldMapConfig& m) {
  m.prior_mean = s.Number("prior_mean", m.prior_mean);
  m.prior_variance = s.Number("prior_variance", m.prior_variance);
  m.process_noise = s.Number("process_noise", m.process_noise);
  m.diffusivity_m2_s = s.Number("diffusivity_m2_s", m.diffusivity_m2_s);
  m.max_courant = s.Number("max_courant", m.max_courant);
  s.Done();
  m.ValidateOrThrow("map");
}

void ReadFlow(Section s, const GridConfig& grid, std::uint64_t seed, FlowConfig& f) {
  f.kind = s.String("kind", f.kind);
  const Vector3 extent(grid.cells[0] * grid.spacing_m[0], grid.cells[1] * grid.spacing_m[1],
                       grid.cells[2] * grid.spacing_m[2]);
  if (f.kind == "uniform") {
    f.velocity_m_s = s.Vec3("velocity_m_s", f.velocity_m_s);
  } else if (f.kind == "lid_driven_cavity") {
    auto& c = f.cavity;
    c.lid_speed_m_s = s.Number("lid_speed_m_s", c.lid_speed_m_s);
    c.side_m = s.Number("side_m", extent[0]);
    c.reynolds = s.Number("reynolds", c.reynolds);
    c.solver_nodes = s.Integer("solver_nodes", c.solver_nodes);
    const Vector3 o = s.Vec3("origin_m", grid.origin_m);
    c.origin_north_m = o[0];
    c.origin_east_m = o[1];
  } else if (f.kind == "channel") {
    auto& c = f.channel;
    c.mean_speed_m_s = s.Number("mean_speed_m_s", c.mean_speed_m_s);
    c.turbulence_intensity = s.Number("turbulence_intensity", c.turbulence_intensity);
    c.length_scale_m = s.Number("length_scale_m", c.length_scale_m);
    c.modes = s.Integer("modes", c.modes);
    c.time_varying = s.Boolean("time_varying", c.time_varying);
    c.seed = s.Unsigned("seed", seed);
    c.box_min_W = s.Vec3("box_min_m", grid.origin_m);
    c.box_size_m = s.Vec3("box_size_m", extent);
  } else if (f.kind == "netcdf") {
    f.file = s.String("file", "");
    f.start_utc = s.String("start_utc", "");
  } else {
    Fail(s.P("kind"), f.kind, "must be one of uniform, lid_driven_cavity, channel, netcdf");
  }
  s.Done();
  f.ValidateOrThrow(s.path());
}

// The forecast section; its uncertainty goes to the map's config (the map
// turns it into process noise).
void ReadForecast(Section s, const GridConfig& grid, std::uint64_t seed, ForecastConfig& f, FieldMapConfig& map) {
  if (s.Has("flow")) {
    f.flow = FlowConfig{};
    ReadFlow(s.Sub("flow"), grid, seed, *f.flow);
  }
  if (s.Has("error")) {
    Section e = s.Sub("error");
    FlowErrorConfig& c = f.error;
    c.bias_m_s = e.Vec3("bias_m_s", c.bias_m_s);
    c.fraction = e.Number("fraction", c.fraction);
    c.rms_m_s = e.Number("rms_m_s", c.rms_m_s);
    c.length_scale_m = e.Number("length_scale_m", c.length_scale_m);
    c.modes = e.Integer("modes", c.modes);
    c.seed = e.Unsigned("seed", c.seed);
    e.Done();
    c.ValidateOrThrow(e.path());
  }
  map.flow_uncertainty_m_s = s.Number("uncertainty_m_s", map.flow_uncertainty_m_s);
  map.flow_error_time_s = s.Number("uncertainty_time_s", map.flow_error_time_s);
  s.Done();
  f.ValidateOrThrow(s.path());
  Require(map.flow_uncertainty_m_s >= 0.0 && map.flow_uncertainty_m_s <= 5.0, s.P("uncertainty_m_s"),
          map.flow_uncertainty_m_s, "must be in [0, 5] m/s");
  Require(map.flow_error_time_s >= 0.0 && map.flow_error_time_s <= 86400.0, s.P("uncertainty_time_s"),
          map.flow_error_time_s, "must be in [0, 86400] s (0: one cell's crossing)");
}

void ReadField(Section s, TrueFieldConfig& f) {
  f.units = s.String("units", f.units);
  f.background = s.Number("background", f.background);
  f.gradient_per_m = s.Vec3("gradient_per_m", f.gradient_per_m);
  const auto blobs = s.List("blobs");
  for (std::size_t i = 0; i < blobs.size(); ++i) {
    Section b(blobs[i], s.P("blobs") + "[" + std::to_string(i) + "]");
    Blob blob;
    blob.center_m = b.Vec3("center_m", blob.center_m);
    blob.sigma_m = b.Vec3("sigma_m", blob.sigma_m);
    blob.amplitude = b.Number("amplitude", blob.amplitude);
    b.Done();
    f.blobs.push_back(blob);
  }
  f.diffusivity_m2_s = s.Number("diffusivity_m2_s", f.diffusivity_m2_s);
  f.refine = s.Integer("refine", f.refine);
  f.time_step_s = s.Number("time_step_s", f.time_step_s);
  s.Done();
  f.ValidateOrThrow(s.path());
}

void ReadTerrain(Section s, TerrainConfig& t) {
  t.seabed_depth_m = s.Number("seabed_depth_m", t.seabed_depth_m);
  const auto mounds = s.List("mounds");
  for (std::size_t i = 0; i < mounds.size(); ++i) {
    Section m(mounds[i], s.P("mounds") + "[" + std::to_string(i) + "]");
    Mound mound;
    const Vector3 c = m.Vec3("center_m", Vector3::Zero());
    mound.north_m = c[0];
    mound.east_m = c[1];
    mound.height_m = m.Number("height_m", mound.height_m);
    mound.sigma_m = m.Number("sigma_m", mound.sigma_m);
    m.Done();
    t.mounds.push_back(mound);
  }
  s.Done();
  t.ValidateOrThrow(s.path());
}

void ReadSimulator(Section s, SimulatorConfig& c) {
  c.physics_dt_s = s.Number("physics_dt_s", c.physics_dt_s);
  c.integrator = s.String("integrator", c.integrator);
  c.truth_snapshot_interval_s = s.Number("truth_snapshot_interval_s", c.truth_snapshot_interval_s);
  c.domain_margin_m = s.Number("domain_margin_m", c.domain_margin_m);
  s.Done();
  c.ValidateOrThrow(s.path());
}

void ReadPlanner(Section s, PlannerConfig& p) {
  p.kind = ParsePlannerKind(s.P("kind"), s.String("kind", ToString(p.kind)));
  p.horizon_steps = s.Integer("horizon_steps", p.horizon_steps);
  p.sample_time_s = s.Number("sample_time_s", p.sample_time_s);
  p.gain = s.String("gain", p.gain);
  p.flat_gain = s.Number("flat_gain", p.flat_gain);
  p.flat_horizon_steps = s.Integer("flat_horizon_steps", p.flat_horizon_steps);
  p.flat_for_steps = s.Integer("flat_for_steps", p.flat_for_steps);
  for (auto [key, ref] : {std::pair<const char*, double*>{"alpha_info", &p.alpha_info},
                          {"alpha_coll", &p.alpha_coll}, {"rho", &p.rho}, {"safety_distance_m", &p.safety_distance_m},
                          {"alpha_comms", &p.alpha_comms}, {"comms_range_m", &p.comms_range_m},
                          {"alpha_stay", &p.alpha_stay}, {"stay_below", &p.stay_below}})
    *ref = s.Number(key, *ref);
  if (s.Has("comms_gateway_m")) p.comms_gateway_m = s.Vec3("comms_gateway_m", Vector3::Zero());
  p.lane_spacing_m = s.Number("lane_spacing_m", p.lane_spacing_m);
  p.cruise_speed_m_s = s.Number("cruise_speed_m_s", p.cruise_speed_m_s);
  s.Done();
  p.ValidateOrThrow(s.path());
}

// "HH:MM:SS" as seconds of the day.
double TimeOfDay(const std::string& text, const std::string& path) {
  int h = -1, m = -1, sec = -1;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%2d:%2d:%2d%c", &h, &m, &sec, &tail) != 3 || h < 0 || h > 23 || m < 0 || m > 59 ||
      sec < 0 || sec > 59)
    Fail(path, text, "must be a UTC time of day HH:MM:SS");
  return h * 3600.0 + m * 60.0 + sec;
}

void ReadBackseat(Section s, BackseatConfig& b) {
  b.driver = s.String("driver", b.driver);
  b.command = s.String("command", b.command);
  b.host = s.String("host", b.host);
  b.port = s.Integer("port", b.port);
  b.gpsd = s.String("gpsd", b.gpsd);
  b.ctd_port = s.String("ctd_port", b.ctd_port);
  b.ctd_baud = s.Integer("ctd_baud", b.ctd_baud);
  if (s.Has("ctd_fields")) b.ctd_fields = s.Strings("ctd_fields");
  if (s.Has("mission_start_utc")) b.mission_start_s = TimeOfDay(s.String("mission_start_utc", ""), s.P("mission_start_utc"));
  s.Done();
  b.ValidateOrThrow(s.path());
}

void ReadGeodeticOrigin(Section s, std::optional<GeodeticOrigin>& o) {
  GeodeticOrigin g;
  g.lat_deg = s.Number("lat_deg", std::nan(""));
  g.lon_deg = s.Number("lon_deg", std::nan(""));
  s.Done();
  g.ValidateOrThrow(s.path());
  o = g;
}

void ReadModem(Section s, ModemConfig& m) {
  m.enabled = true;
  m.bit_rate_bps = s.Number("bit_rate_bps", m.bit_rate_bps);
  m.frame_bytes = s.Integer("frame_bytes", m.frame_bytes);
  m.mac = s.String("mac", m.mac);
  m.acquisition_s = s.Number("acquisition_s", m.acquisition_s);
  m.guard_s = s.Number("guard_s", m.guard_s);
  m.sound_speed_m_s = s.Number("sound_speed_m_s", m.sound_speed_m_s);
  m.exact = s.Boolean("exact", m.exact);
  m.position_shift = s.Integer("position_shift", m.position_shift);
  m.value_shift = s.Integer("value_shift", m.value_shift);
  s.Done();
}

void ReadComms(Section s, CommsConfig& c) {
  c.enabled = s.Boolean("enabled", c.enabled);
  c.range_m = s.Number("range_m", c.range_m);
  c.loss_at_range = s.Number("loss_at_range", c.loss_at_range);
  c.bandwidth_bytes_s = s.Number("bandwidth_bytes_s", c.bandwidth_bytes_s);
  c.has_shore = s.Has("shore_m");
  c.shore_m = s.Vec3("shore_m", c.shore_m);
  if (s.Has("modem")) ReadModem(s.Sub("modem"), c.modem);
  c.surface_depth_m = s.Number("surface_depth_m", c.surface_depth_m);
  const std::vector<YAML::Node> windows = s.List("full_link_windows_s");
  for (std::size_t i = 0; i < windows.size(); ++i) {
    const std::string at = s.P("full_link_windows_s") + "[" + std::to_string(i) + "]";
    if (!windows[i].IsSequence() || windows[i].size() != 2)
      throw InputError(at + ": must be a list [start_s, end_s]");
    c.full_link_windows.push_back(FullLinkWindow{yaml::Section::ParseNumber(windows[i][0], at + "[0]"),
                                                 yaml::Section::ParseNumber(windows[i][1], at + "[1]")});
  }
  const std::vector<YAML::Node> ip = s.List("ip_vehicles");
  for (std::size_t i = 0; i < ip.size(); ++i) {
    const std::string at = s.P("ip_vehicles") + "[" + std::to_string(i) + "]";
    const double id = yaml::Section::ParseNumber(ip[i], at);
    Require(id >= 1.0 && id <= 65535.0 && id == std::floor(id), at, id, "must be a vehicle id (a whole number >= 1)");
    c.ip_vehicles.push_back(static_cast<int>(id));
  }
  s.Done();
  c.ValidateOrThrow(s.path());
}

}  // namespace

double TrueFieldConfig::Evaluate(const Vector3& p, const Vector3& origin) const {
  double v = background + gradient_per_m.dot(p - origin);
  for (const Blob& b : blobs) {
    const Vector3 d = (p - b.center_m).cwiseQuotient(b.sigma_m);
    v += b.amplitude * std::exp(-0.5 * d.squaredNorm());
  }
  return v;
}

double TerrainConfig::Depth(double north_m, double east_m) const {
  double d = seabed_depth_m;
  for (const Mound& m : mounds) {
    const double dn = (north_m - m.north_m) / m.sigma_m, de = (east_m - m.east_m) / m.sigma_m;
    d -= m.height_m * std::exp(-0.5 * (dn * dn + de * de));
  }
  return d;
}

void GridConfig::ValidateOrThrow(const std::string& prefix) const {
  const char* const names[3] = {"north", "east", "down"};
  for (std::size_t a = 0; a < 3; ++a)
    Require(cells[a] >= 1 && cells[a] <= 4096, prefix + ".cells[" + std::to_string(a) + "] (" + names[a] + ")", cells[a],
            "must be in [1, 4096]");
  for (int a = 0; a < 3; ++a)
    Require(spacing_m[a] > 0.0 && std::isfinite(spacing_m[a]),
            prefix + ".spacing_m[" + std::to_string(a) + "] (" + names[a] + ")", spacing_m[a], "must be > 0");
  const double total = static_cast<double>(cells[0]) * cells[1] * cells[2];
  Require(total <= 5e7, prefix + ".cells", total, "must hold at most 50,000,000 cells in all");
}

void FlowConfig::ValidateOrThrow(const std::string& prefix) const {
  if (kind == "uniform") {
    Require(velocity_m_s.norm() <= 5.0, prefix + ".velocity_m_s", velocity_m_s.norm(), "speed must be <= 5 m/s");
  } else if (kind == "lid_driven_cavity") {
    cavity.ValidateOrThrow(prefix);
  } else if (kind == "channel") {
    channel.ValidateOrThrow(prefix);
  } else if (kind == "netcdf") {
    if (file.empty()) Fail(prefix + ".file", "\"\"", "must name a NetCDF file");
  } else {
    Fail(prefix + ".kind", kind, "must be one of uniform, lid_driven_cavity, channel, netcdf");
  }
}

void ForecastConfig::ValidateOrThrow(const std::string& prefix) const {
  if (flow) flow->ValidateOrThrow(prefix + ".flow");
  error.ValidateOrThrow(prefix + ".error");
}

void TrueFieldConfig::ValidateOrThrow(const std::string& prefix) const {
  for (std::size_t i = 0; i < blobs.size(); ++i)
    for (int a = 0; a < 3; ++a)
      Require(blobs[i].sigma_m[a] > 0.0, prefix + ".blobs[" + std::to_string(i) + "].sigma_m[" + std::to_string(a) + "]",
              blobs[i].sigma_m[a], "must be > 0");
  Require(diffusivity_m2_s >= 0.0, prefix + ".diffusivity_m2_s", diffusivity_m2_s, "must be >= 0");
  Require(diffusivity_m2_s <= 100.0, prefix + ".diffusivity_m2_s", diffusivity_m2_s, "must be <= 100");
  Require(refine >= 1 && refine <= 8, prefix + ".refine", refine, "must be in [1, 8]");
  Require(time_step_s > 0.0, prefix + ".time_step_s", time_step_s, "must be > 0");
  Require(time_step_s <= 60.0, prefix + ".time_step_s", time_step_s, "must be <= 60");
}

void TerrainConfig::ValidateOrThrow(const std::string& prefix) const {
  Require(seabed_depth_m >= 0.0, prefix + ".seabed_depth_m", seabed_depth_m, "must be >= 0");
  for (std::size_t i = 0; i < mounds.size(); ++i)
    Require(mounds[i].sigma_m > 0.0, prefix + ".mounds[" + std::to_string(i) + "].sigma_m", mounds[i].sigma_m,
            "must be > 0");
}

void SimulatorConfig::ValidateOrThrow(const std::string& prefix) const {
  Require(physics_dt_s > 0.0, prefix + ".physics_dt_s", physics_dt_s, "must be > 0");
  Require(physics_dt_s <= 0.1, prefix + ".physics_dt_s", physics_dt_s, "must be <= 0.1 (the fins' time constants)");
  if (integrator != "rk4" && integrator != "euler") Fail(prefix + ".integrator", integrator, "must be rk4 or euler");
  Require(truth_snapshot_interval_s >= 0.0, prefix + ".truth_snapshot_interval_s", truth_snapshot_interval_s, "must be >= 0");
  Require(domain_margin_m >= 0.0, prefix + ".domain_margin_m", domain_margin_m, "must be >= 0");
}

void PlannerConfig::ValidateOrThrow(const std::string& prefix) const {
  const std::string p = prefix + ".";
  Require(horizon_steps >= 1 && horizon_steps <= 100, p + "horizon_steps", horizon_steps, "must be in [1, 100]");
  Require(sample_time_s > 0.0 && sample_time_s <= 60.0, p + "sample_time_s", sample_time_s, "must be in (0, 60]");
  if (gain != "information" && gain != "variance") Fail(p + "gain", gain, "must be information or variance");
  Require(flat_gain >= 0.0 && flat_gain <= 1.0, p + "flat_gain", flat_gain, "must be in [0, 1]");
  Require(flat_horizon_steps >= 0 && flat_horizon_steps <= 100, p + "flat_horizon_steps", flat_horizon_steps,
          "must be in [0, 100]");
  Require(flat_for_steps >= 1 && flat_for_steps <= 100, p + "flat_for_steps", flat_for_steps, "must be in [1, 100]");
  for (auto [key, v] : {std::pair<const char*, double>{"alpha_info", alpha_info},
                        {"alpha_coll", alpha_coll}, {"rho", rho}, {"safety_distance_m", safety_distance_m},
                        {"alpha_comms", alpha_comms}, {"comms_range_m", comms_range_m}, {"alpha_stay", alpha_stay}})
    Require(v >= 0.0, p + key, v, "must be >= 0");
  Require(stay_below > 0.0 && stay_below < 1.0, p + "stay_below", stay_below, "must be in (0, 1)");
  Require(lane_spacing_m > 0.0, p + "lane_spacing_m", lane_spacing_m, "must be > 0");
  Require(cruise_speed_m_s > 0.0, p + "cruise_speed_m_s", cruise_speed_m_s, "must be > 0");
  Require(cruise_speed_m_s <= 3.0, p + "cruise_speed_m_s", cruise_speed_m_s, "must be <= 3 m/s");
}

void VehicleConfig::ValidateOrThrow(const std::string& prefix) const {
  Require(id >= 1 && id < kFieldServerId, prefix + ".id", id, "must be in [1, 65534] (65535 is the field server's)");
  if (model.empty() || model.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_-") != std::string::npos)
    Fail(prefix + ".model", model, "must be a vehicle file name (a-z, 0-9, _ and -)");
  Require(std::isfinite(heading_deg), prefix + ".heading_deg", heading_deg, "must be finite");
  Require(start_delay_s >= 0.0, prefix + ".start_delay_s", start_delay_s, "must be >= 0");
  sensor.ValidateOrThrow(prefix + ".sensor");
  navigation.ValidateOrThrow(prefix + ".navigation");
  backseat.ValidateOrThrow(prefix + ".backseat");
}

void BackseatConfig::ValidateOrThrow(const std::string& prefix) const {
  if (driver != "sim" && driver != "huxley") Fail(prefix + ".driver", driver, "must be sim or huxley");
  if (!command.empty() && command != "actuators" && command != "setpoints")
    Fail(prefix + ".command", command, "must be actuators or setpoints");
  if (driver == "huxley" && Command() != "setpoints")
    Fail(prefix + ".command", command, "must be setpoints with the huxley driver (a frontseat takes setpoints only)");
  if (host.empty()) Fail(prefix + ".host", "\"\"", "must name the frontseat's address");
  if (!gpsd.empty() && driver != "huxley")
    Fail(prefix + ".gpsd", gpsd, "only with the huxley driver (the simulator plays the GNSS itself)");
  if (!ctd_port.empty() && driver != "huxley")
    Fail(prefix + ".ctd_port", ctd_port, "only with the huxley driver (the simulator plays the CTD itself)");
  Require(port >= 1 && port <= 65535, prefix + ".port", port, "must be in [1, 65535]");
  Require(mission_start_s >= 0.0 && mission_start_s < 86400.0, prefix + ".mission_start_s", mission_start_s,
          "must be a time of day in [0, 86400) s");
}

void ModemConfig::ValidateOrThrow(const std::string& prefix) const {
  Require(bit_rate_bps >= 10.0 && bit_rate_bps <= 1e6, prefix + ".bit_rate_bps", bit_rate_bps, "must be in [10, 1e6]");
  Require(frame_bytes >= 16 && frame_bytes <= 2048, prefix + ".frame_bytes", frame_bytes, "must be in [16, 2048]");
  if (mac != "tdma" && mac != "aloha") throw InputError(prefix + ".mac = " + mac + ": must be tdma or aloha");
  Require(acquisition_s >= 0.0 && acquisition_s <= 60.0, prefix + ".acquisition_s", acquisition_s, "must be in [0, 60]");
  Require(guard_s < 0.0 || guard_s <= 60.0, prefix + ".guard_s", guard_s, "must be <= 60 (< 0: from the range)");
  Require(sound_speed_m_s >= 1300.0 && sound_speed_m_s <= 1700.0, prefix + ".sound_speed_m_s", sound_speed_m_s,
          "must be in [1300, 1700] (sea water)");
  Require(position_shift >= 0 && position_shift <= 10, prefix + ".position_shift", position_shift, "must be in [0, 10]");
  Require(value_shift >= 0 && value_shift <= 12, prefix + ".value_shift", value_shift, "must be in [0, 12]");
}

bool CommsConfig::OnIp(int id) const { return std::find(ip_vehicles.begin(), ip_vehicles.end(), id) != ip_vehicles.end(); }

bool CommsConfig::IpUp(double t_s, int a, double depth_a_m, int b, double depth_b_m) const {
  const auto on_ip = [&](int id) { return id == kFieldServerId || OnIp(id); };
  if (on_ip(a) && on_ip(b)) return true;
  if (depth_a_m < surface_depth_m && depth_b_m < surface_depth_m) return true;
  for (const FullLinkWindow& w : full_link_windows)
    if (t_s >= w.start_s && t_s < w.end_s) return true;
  return false;
}

void CommsConfig::ValidateOrThrow(const std::string& prefix) const {
  Require(range_m > 0.0, prefix + ".range_m", range_m, "must be > 0");
  Require(loss_at_range >= 0.0 && loss_at_range <= 1.0, prefix + ".loss_at_range", loss_at_range, "must be in [0, 1]");
  Require(bandwidth_bytes_s >= 0.0, prefix + ".bandwidth_bytes_s", bandwidth_bytes_s, "must be >= 0");
  if (modem.enabled) modem.ValidateOrThrow(prefix + ".modem");
  Require(surface_depth_m >= 0.0 && surface_depth_m <= 10.0, prefix + ".surface_depth_m", surface_depth_m,
          "must be in [0, 10]");
  for (std::size_t i = 0; i < full_link_windows.size(); ++i) {
    const FullLinkWindow& w = full_link_windows[i];
    const std::string at = prefix + ".full_link_windows_s[" + std::to_string(i) + "]";
    Require(w.start_s >= 0.0, at + "[0]", w.start_s, "must be >= 0");
    Require(w.end_s > w.start_s, at + "[1]", w.end_s, "must be > the window's start");
  }
  if (!ip_vehicles.empty() && !modem.enabled)
    Fail(prefix + ".ip_vehicles", "a list of " + std::to_string(ip_vehicles.size()),
         "needs a modem (" + prefix + ".modem): without one every link is IP");
}

void Scenario::ValidateOrThrow() const {
  grid.ValidateOrThrow("grid");
  map.ValidateOrThrow("map");
  flow.ValidateOrThrow("flow");
  forecast.ValidateOrThrow("forecast");
  field.ValidateOrThrow("field");
  terrain.ValidateOrThrow("terrain");
  simulator.ValidateOrThrow("simulator");
  sensor.ValidateOrThrow("sensor");
  navigation.ValidateOrThrow("navigation");
  for (std::size_t i = 0; i < vehicles.size(); ++i) vehicles[i].ValidateOrThrow("vehicles[" + std::to_string(i) + "]");
  planner.ValidateOrThrow("planner");
  comms.ValidateOrThrow("comms");
  if (geodetic_origin) geodetic_origin->ValidateOrThrow("geodetic_origin");
  Require(duration_s > 0.0 && duration_s <= 864000.0, "duration_s", duration_s, "must be in (0, 864000] (10 days)");
  Require(time_step_s > 0.0 && time_step_s <= duration_s, "time_step_s", time_step_s, "must be > 0 and <= duration_s");
  const double ratio = time_step_s / simulator.physics_dt_s;
  Require(std::abs(ratio - std::round(ratio)) < 1e-9 * ratio, "simulator.physics_dt_s", simulator.physics_dt_s,
          "must divide time_step_s (" + FormatNumber(time_step_s) + " s) into whole steps");
  const Grid3 g = grid.ToGrid();
  if (vehicles.empty()) Fail("vehicles", "[]", "must list at least one vehicle");
  Require(vehicles.size() <= 64, "vehicles", static_cast<double>(vehicles.size()), "must list at most 64 vehicles");
  std::set<int> ids;
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    const VehicleConfig& v = vehicles[i];
    const std::string p = "vehicles[" + std::to_string(i) + "]";
    if (!ids.insert(v.id).second) Fail(p + ".id", std::to_string(v.id), "must be unique among the vehicles");
    if (!g.Contains(v.start_m))
      Fail(p + ".start_m", Vec(v.start_m), "must lie inside the grid " + Vec(g.origin()) + " .. " + Vec(g.max_corner()));
    if (v.backseat.driver == "huxley" && !geodetic_origin)
      Fail("geodetic_origin", "(missing)",
           "must be given where a vehicle's backseat.driver is huxley (" + p + "): the grid's NED origin on the Earth");
    const double bed = terrain.Depth(v.start_m[0], v.start_m[1]);
    if (terrain.seabed_depth_m > 0.0 && v.start_m[2] >= bed)
      Fail(p + ".start_m", Vec(v.start_m), "must lie above the seabed (" + FormatNumber(bed) + " m there)");
  }
  std::set<int> on_ip;
  for (std::size_t i = 0; i < comms.ip_vehicles.size(); ++i) {
    const int id = comms.ip_vehicles[i];
    const std::string p = "comms.ip_vehicles[" + std::to_string(i) + "]";
    if (!ids.count(id)) Fail(p, std::to_string(id), "must be a vehicle of the fleet");
    if (!on_ip.insert(id).second) Fail(p, std::to_string(id), "must not repeat a vehicle");
  }
}

Scenario ParseScenario(const std::string& text, const std::string& origin) try {
  const YAML::Node root = yaml::LoadYaml(text, origin);
  if (!root.IsMap()) throw InputError(origin + ": must be a YAML mapping of scenario sections");
  Scenario s;
  Section top(root, "");
  s.name = top.String("name", s.name);
  s.description = top.String("description", s.description);
  s.seed = top.Unsigned("seed", s.seed);
  s.duration_s = top.Number("duration_s", s.duration_s);
  s.time_step_s = top.Number("time_step_s", s.time_step_s);
  ReadGrid(top.Sub("grid"), s.grid);
  ReadMap(top.Sub("map"), s.map);
  ReadFlow(top.Sub("flow"), s.grid, s.seed, s.flow);
  if (top.Has("forecast")) ReadForecast(top.Sub("forecast"), s.grid, s.seed, s.forecast, s.map);
  ReadField(top.Sub("field"), s.field);
  ReadTerrain(top.Sub("terrain"), s.terrain);
  ReadSimulator(top.Sub("simulator"), s.simulator);
  if (s.terrain.seabed_depth_m == 0.0) s.terrain.seabed_depth_m = s.grid.origin_m[2] + s.grid.cells[2] * s.grid.spacing_m[2];
  ReadSensor(top.Sub("sensor"), s.sensor);
  ReadNavigation(top.Sub("navigation"), s.navigation);
  const auto vehicles = top.List("vehicles");
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    Section v(vehicles[i], "vehicles[" + std::to_string(i) + "]");
    VehicleConfig vc;
    vc.id = v.Integer("id", static_cast<int>(i) + 1);
    vc.model = v.String("model", vc.model);
    vc.start_m = v.Vec3("start_m", vc.start_m);
    vc.heading_deg = v.Number("heading_deg", vc.heading_deg);
    vc.start_delay_s = v.Number("start_delay_s", vc.start_delay_s);
    vc.sensor = s.sensor;
    vc.navigation = s.navigation;
    if (v.Has("sensor")) ReadSensor(v.Sub("sensor"), vc.sensor);
    if (v.Has("navigation")) ReadNavigation(v.Sub("navigation"), vc.navigation);
    if (v.Has("backseat")) ReadBackseat(v.Sub("backseat"), vc.backseat);
    v.Done();
    vc.ValidateOrThrow(v.path());
    s.vehicles.push_back(vc);
  }
  ReadPlanner(top.Sub("planner"), s.planner);
  ReadComms(top.Sub("comms"), s.comms);
  if (top.Has("geodetic_origin")) ReadGeodeticOrigin(top.Sub("geodetic_origin"), s.geodetic_origin);
  top.Done();
  s.ValidateOrThrow();
  return s;
} catch (const YAML::Exception& e) {  // a node of the wrong kind where a value was read
  throw InputError(origin + ": " + e.what());
}

PlannerKind ParsePlannerKind(const std::string& field, const std::string& value) {
  if (value == "nmpc") return PlannerKind::kNmpc;
  if (value == "lawnmower") return PlannerKind::kLawnmower;
  throw InputError(field + " = " + value + ": must be nmpc or lawnmower");
}

const char* ToString(PlannerKind kind) { return kind == PlannerKind::kNmpc ? "nmpc" : "lawnmower"; }

void KeepFirstVehicles(Scenario& s, int n) {
  const int count = static_cast<int>(s.vehicles.size());
  if (n < 0 || n > count)
    throw InputError("--vehicles = " + std::to_string(n) + ": must be in [0, " + std::to_string(count) + "] (scenario " +
                     s.name + " names " + std::to_string(count) + " vehicles; 0 keeps all)");
  if (n <= 0) return;
  s.vehicles.resize(static_cast<std::size_t>(n));
  std::vector<int>& ip = s.comms.ip_vehicles;
  ip.erase(std::remove_if(ip.begin(), ip.end(), [&](int id) { return id > 0 && std::none_of(
      s.vehicles.begin(), s.vehicles.end(), [&](const VehicleConfig& v) { return v.id == id; }); }), ip.end());
}

void SetIpVehicles(Scenario& s, const std::string& option, const std::string& list) {
  std::vector<int> ids;
  if (list != "none") {
    std::size_t at = 0;
    while (at <= list.size()) {
      const std::size_t comma = std::min(list.find(',', at), list.size());
      const std::string item = list.substr(at, comma - at);
      char* end = nullptr;
      const long id = std::strtol(item.c_str(), &end, 10);
      if (item.empty() || *end != '\0' || id < 1 || id > 65534)
        throw InputError(option + " = " + list + ": must be vehicle ids separated by commas (e.g. 2,3), or none");
      ids.push_back(static_cast<int>(id));
      at = comma + 1;
    }
  }
  s.comms.ip_vehicles = std::move(ids);
  try {
    s.ValidateOrThrow();
  } catch (const InputError& e) {
    throw InputError(option + " = " + list + ": " + e.what());
  }
}

}  // namespace auvmap
