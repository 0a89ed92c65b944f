#pragma once
/// \file
/// Scenario: everything one mission needs, read from a YAML file.
///
/// Loading is strict: an unknown key, a value of the wrong type or a value
/// that breaks a rule throws InputError with the field's full path, the value
/// and the rule, e.g.
/// `vehicles[2].sensor.noise_variance = -1: must be > 0`.
/// Programs exit with status 2 on such an error before doing anything else.
/// Every member has a default; the shipped files in scenarios/ say why each
/// value is what it is.

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "auvmap/common/channel_flow.hpp"
#include "auvmap/common/field_map.hpp"
#include "auvmap/common/local_frame.hpp"
#include "auvmap/common/flow_error.hpp"
#include "auvmap/common/flow_field.hpp"
#include "auvmap/common/frames.hpp"
#include "auvmap/common/grid3.hpp"
#include "auvmap/common/lid_driven_cavity.hpp"
#include "auvmap/common/navigation.hpp"
#include "auvmap/common/sensor.hpp"

namespace auvmap {

struct GridConfig {
  std::array<int, 3> cells{40, 40, 2};  ///< north, east, down
  Vector3 spacing_m{1.0, 1.0, 1.0};
  Vector3 origin_m{0.0, 0.0, 0.0};      ///< NED of the grid's low corner
  /// Every rule of the section; `prefix` names it in messages. \throws InputError.
  void ValidateOrThrow(const std::string& prefix = "grid") const;
  Grid3 ToGrid() const { return Grid3(cells, spacing_m, origin_m); }
};

struct FlowConfig {
  std::string kind = "lid_driven_cavity";  ///< uniform | lid_driven_cavity | channel | netcdf
  Vector3 velocity_m_s = Vector3::Zero();  ///< uniform
  LidDrivenCavityConfig cavity;            ///< lid_driven_cavity
  ChannelFlowConfig channel;               ///< channel
  std::string file;                        ///< netcdf, relative to the scenario file
  /// netcdf: mission time 0 (UTC, "YYYY-MM-DDThh:mm:ssZ") on the file's CF
  /// time axis; empty: the file's first time.
  std::string start_utc;
  /// Every rule of the section; `prefix` names it in messages. \throws InputError.
  void ValidateOrThrow(const std::string& prefix = "flow") const;
};

/// What the agents know of the flow, where it is not the truth: the map
/// and the planner of every agent (and the field server's map) run on this
/// forecast, while the simulator moves the water and the vehicles with
/// `flow`. Without a `forecast` section the forecast is the truth.
struct ForecastConfig {
  /// The forecast's own flow (another file, say); empty: the truth's.
  std::optional<FlowConfig> flow;
  /// An error added to it (none by default).
  FlowErrorConfig error;
  /// Whether the forecast differs from the truth at all.
  bool DiffersFromTruth() const { return flow.has_value() || error.Any(); }
  /// Every rule of the section; `prefix` names it in messages. \throws InputError.
  void ValidateOrThrow(const std::string& prefix = "forecast") const;
};

/// A Gaussian bump of the initial true field.
struct Blob {
  Vector3 center_m = Vector3::Zero();
  Vector3 sigma_m{5.0, 5.0, 5.0};
  double amplitude = 1.0;
};

/// The true field (simulation): it starts as background + gradient . (p -
/// grid origin) + blobs and then evolves in the flow on the simulator's own
/// grid (the map grid refined `refine` times per axis) and time step.
struct TrueFieldConfig {
  std::string units = "degC";
  double background = 10.0;
  Vector3 gradient_per_m = Vector3::Zero();
  std::vector<Blob> blobs;
  double diffusivity_m2_s = 0.0;  ///< the true ocean's mixing
  int refine = 2;                 ///< truth cells per map cell, per axis
  double time_step_s = 1.0;       ///< the truth's own step
  /// Every rule of the section; `prefix` names it in messages. \throws InputError.
  void ValidateOrThrow(const std::string& prefix = "field") const;
  double Evaluate(const Vector3& p_W, const Vector3& origin_W) const;
};

/// A Gaussian rise of the seabed.
struct Mound {
  double north_m = 0.0, east_m = 0.0;
  double height_m = 1.0;  ///< above the flat seabed
  double sigma_m = 5.0;
};

/// The seabed: a flat bottom at seabed_depth_m with mounds on it. Vehicles
/// are kept between the surface and the seabed; contact is an event.
struct TerrainConfig {
  double seabed_depth_m = 0.0;  ///< 0: the bottom face of the grid
  std::vector<Mound> mounds;
  /// Every rule of the section; `prefix` names it in messages. \throws InputError.
  void ValidateOrThrow(const std::string& prefix = "terrain") const;
  /// Depth of the seabed below (north, east), m.
  double Depth(double north_m, double east_m) const;
};

/// How the simulator steps the world.
struct SimulatorConfig {
  double physics_dt_s = 0.02;             ///< vehicle dynamics step
  std::string integrator = "rk4";         ///< rk4 | euler (Fossen's semi-implicit Euler)
  double truth_snapshot_interval_s = 10;  ///< TruthSnapshot period; 0: none
  double domain_margin_m = 0.0;           ///< how far outside the grid a vehicle may go before it has left the domain
  /// Every rule of the section; `prefix` names it in messages. \throws InputError.
  void ValidateOrThrow(const std::string& prefix = "simulator") const;
};

/// How the agent reaches its vehicle (the drivers are agent/vehicle's).
struct BackseatConfig {
  std::string driver = "sim";      ///< sim: the simulator's DDS topics; huxley: Bluefin's payload interface over TCP
  std::string command;             ///< actuators | setpoints; empty: actuators for sim, setpoints for huxley
  std::string host = "127.0.0.1";  ///< huxley: the frontseat's address
  int port = 29500;                ///< huxley: its TCP port
  double mission_start_s = 0.0;    ///< huxley: the time of day (UTC, s) of the mission's t = 0
  std::string gpsd;                ///< huxley: the payload's gpsd, HOST:PORT (empty: none)
  /// huxley: the payload's own CTD on a serial line (empty: the frontseat's
  /// BFCTD), its baud rate and the fields of its lines, in order (empty:
  /// an SBE 49's default, temperature, conductivity, pressure).
  std::string ctd_port;
  int ctd_baud = 9600;
  std::vector<std::string> ctd_fields;
  /// The command mode in force.
  std::string Command() const { return command.empty() ? (driver == "huxley" ? "setpoints" : "actuators") : command; }
  /// \throws InputError naming the field, the value and the rule.
  void ValidateOrThrow(const std::string& prefix) const;
};

struct VehicleConfig {
  int id = 1;
  std::string model = "remus100";  ///< vehicles/<model>.yaml
  Vector3 start_m = Vector3::Zero();
  double heading_deg = 0.0;
  double start_delay_s = 0.0;
  SensorConfig sensor;
  NavigationConfig navigation;
  BackseatConfig backseat;
  /// Every rule of the vehicle's entry. \throws InputError.
  void ValidateOrThrow(const std::string& prefix) const;
};

/// Which planner flies the vehicles, parsed once from its text.
enum class PlannerKind { kNmpc, kLawnmower };
/// "nmpc" or "lawnmower". \throws InputError naming `field` (a YAML path
/// or an option) and the value otherwise.
PlannerKind ParsePlannerKind(const std::string& field, const std::string& value);
/// The text ParsePlannerKind reads.
const char* ToString(PlannerKind kind);

struct PlannerConfig {
  PlannerKind kind = PlannerKind::kNmpc;
  int horizon_steps = 15;     ///< Hp
  double sample_time_s = 1.0; ///< Ts
  double alpha_info = 1.0;
  /// What a sample is worth to the NMPC: "information", the region
  /// information it adds (eq. 12-13, each cell counted up to the sensor's
  /// accuracy, the mission's measure), or "variance", the variance it
  /// removes (which favours unknown cells over half-known ones).
  std::string gain = "information";
  /// The variable-length horizon (the paper's fix for the final stage):
  /// once the mean gain along the NMPC's warm start has been below
  /// flat_gain for flat_for_steps solves in a row, the horizon grows to
  /// flat_horizon_steps and its end is drawn toward the remaining unknown.
  /// flat_gain 0 keeps the horizon fixed.
  double flat_gain = 0.1;
  int flat_horizon_steps = 30;  ///< 0 or <= horizon_steps: the attraction alone
  /// A dip of a few solves (crossing a track already measured) passes by
  /// itself; only a flat gain that lasts calls for the longer horizon.
  int flat_for_steps = 5;
  /// Water that stays (an open flow carries what is measured out of the
  /// grid): when the water around an NMPC vehicle leaves the grid sooner
  /// than stay_below times the longest stay of any water, its horizon's
  /// end is drawn, with weight alpha_stay, to unknown water that stays.
  /// A closed basin's water all stays, so this never acts there.
  /// alpha_stay 0: off.
  double alpha_stay = 3.0;
  double stay_below = 0.6;
  double alpha_coll = 10.0;
  double rho = 100.0;         ///< weight of the soft constraints' slack
  double safety_distance_m = 4.0;
  /// The NMPC's communication-range layer (eq. 15 names the layers): a
  /// soft cost sqrt(alpha_comms) times how far each predicted point lies
  /// beyond comms_range_m of its nearest contact: a live peer (at that time
  /// in its plan, else its plan's last point) or, with a surface gateway
  /// (comms.shore_m), the gateway and only the peers that reach it without
  /// this vehicle, so the fleet keeps a chain to the shore. 0: off (the default); the
  /// operator's weights change it at run time. comms_range_m 0: the comms
  /// model's range_m.
  double alpha_comms = 0.0;
  double comms_range_m = 0.0;
  /// The surface gateway for that layer (NED, m), for a vehicle at sea
  /// where no comms model runs; unset: the comms model's shore station.
  std::optional<Vector3> comms_gateway_m;
  double lane_spacing_m = 4.0;  ///< lawnmower
  double cruise_speed_m_s = 1.0;  ///< both planners' speed through the water
  /// Every rule of the section; `prefix` names it in messages. \throws InputError.
  void ValidateOrThrow(const std::string& prefix = "planner") const;
};

/// The comms model of the simulator (see comms.hpp): links between
/// vehicles, and to the shore station when its position is given, limited
/// by range, with loss growing with distance, and a sending budget per
/// vehicle. Off by default.
/// The acoustic modems of the comms model (comms.modem): every vehicle
/// (and the shore gateway, when the comms model places one) has one, they
/// share one medium, and a frame of frame_bytes takes
///
///     acquisition_s + 8 frame_bytes / bit_rate_bps
///
/// on the channel, then reaches a receiver at distance d after d /
/// sound_speed_m_s, lost with the comms model's LinkLoss(d). Medium access:
/// `tdma` gives each modem, in id order, a slot of one frame plus guard_s
/// (default: range_m / sound_speed_m_s, so no frame overlaps the next
/// slot's within range); `aloha` sends at once, and two frames that
/// overlap at a receiver are both lost there. A modem cannot hear while it
/// sends (half duplex).
struct ModemConfig {
  bool enabled = false;
  double bit_rate_bps = 600.0;
  int frame_bytes = 64;
  std::string mac = "tdma";       ///< tdma or aloha
  double acquisition_s = 0.2;     ///< preamble and detection per frame
  double guard_s = -1.0;          ///< < 0: range_m / sound_speed_m_s
  double sound_speed_m_s = 1500.0;
  /// The quantisation of shared measurements: exact, or quantised with
  /// position steps of about 1/2^position_shift of the smallest cell and
  /// value steps of sqrt(R)/2^value_shift (common/acoustic messages.hpp).
  bool exact = false;
  int position_shift = 4;
  int value_shift = 3;
  /// Seconds a frame takes on the channel.
  double FrameSeconds() const { return acquisition_s + 8.0 * frame_bytes / bit_rate_bps; }
  /// \throws InputError naming the field under `prefix`.
  void ValidateOrThrow(const std::string& prefix) const;
};

/// When the fleet's IP path (the full-rate DDS gossip) is up: between two
/// modems both at the surface (shallower than surface_depth_m; the shore is
/// always there), and between any two within a full-link window (a
/// surfacing, a gateway in reach). Elsewhere, with a modem, only the
/// acoustic path carries the gossip.
struct FullLinkWindow {
  double start_s = 0.0, end_s = 0.0;
};

struct CommsConfig {
  bool enabled = false;
  double range_m = 2000.0;
  double loss_at_range = 0.5;     ///< packet loss share at range_m, growing with distance
  double bandwidth_bytes_s = 0.0; ///< per vehicle; 0: unlimited
  bool has_shore = false;          ///< shore_m given: the field server's link is range-limited too
  Vector3 shore_m = Vector3::Zero();  ///< the shore station's (gateway's) position, NED
  ModemConfig modem;
  double surface_depth_m = 0.5;
  std::vector<FullLinkWindow> full_link_windows;
  /// With a modem: the vehicles on IP links (a surface vehicle's radio, a
  /// tethered buoy): the IP path is always up between two of them and
  /// between one and the shore station. The others' links are acoustic.
  std::vector<int> ip_vehicles;
  /// Whether `id` is one of ip_vehicles.
  bool OnIp(int id) const;
  /// Whether the IP path is up at t_s between a and b (vehicle ids, or
  /// the field server's, the shore station's, which is on IP) at these
  /// depths: both on IP links, both at the surface, or within a full-link
  /// window.
  bool IpUp(double t_s, int a, double depth_a_m, int b, double depth_b_m) const;
  /// Every rule of the section; `prefix` names it in messages. \throws InputError.
  void ValidateOrThrow(const std::string& prefix = "comms") const;
};

struct Scenario {
  std::string name = "unnamed";
  std::string description;
  std::uint64_t seed = 1;
  double duration_s = 300.0;
  double time_step_s = 1.0;
  GridConfig grid;
  FieldMapConfig map;
  FlowConfig flow;              ///< the truth: what the simulator moves the water with
  ForecastConfig forecast;      ///< what the agents carry their maps and plan with
  TrueFieldConfig field;
  TerrainConfig terrain;
  SimulatorConfig simulator;
  SensorConfig sensor;          ///< defaults for every vehicle
  NavigationConfig navigation;  ///< defaults for every vehicle
  std::vector<VehicleConfig> vehicles;
  PlannerConfig planner;
  CommsConfig comms;
  /// Where the grid's NED origin lies on the Earth: needed where positions
  /// come or go as latitude and longitude (the huxley driver).
  std::optional<GeodeticOrigin> geodetic_origin;
  std::string source_dir = ".";  ///< directory of the file, for relative paths

  /// Every rule: each section's (so a scenario built in code is checked
  /// as one read from a file) and those that span sections.
  /// \throws InputError naming the field, the value and the rule.
  void ValidateOrThrow() const;
};

/// The gossip id of the field server (vehicle ids are below it).
inline constexpr int kFieldServerId = 65535;

/// Keeps the first n vehicles (the `--vehicles` option of the processes,
/// which must agree on the fleet: the lawnmower splits its lanes among it).
/// n = 0 keeps all. \throws InputError naming the option when n is out of
/// range.
void KeepFirstVehicles(Scenario& s, int n);

/// Sets comms.ip_vehicles from a command line's list ("2,3", or "none")
/// and checks the scenario again. \throws InputError naming `option`.
void SetIpVehicles(Scenario& s, const std::string& option, const std::string& list);

/// Parses YAML text. \throws InputError (with `origin` in the message).
Scenario ParseScenario(const std::string& yaml_text, const std::string& origin = "scenario");
// Reading a scenario file and building its flow touch files and the
// environment: LoadScenario and MakeFlow are the I/O library's
// (config_files.hpp).

}  // namespace auvmap
