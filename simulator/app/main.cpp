// auvmap-sim: the ocean and the vehicles as a DDS participant.
//
// Each control step k: publish Clock(k), every vehicle's NavEstimate, the
// samples taken since step k-1 and (periodically) a TruthSnapshot; collect
// ActuatorCommands or SetpointCommands for step k (lockstep: until every
// live vehicle's command is in or the step timeout passes; real time: until
// the wall clock says so); step the world. With --frontseat each vehicle is
// also a frontseat behind the Huxley payload interface on TCP (real time
// only): its sentences go out after each step and the setpoints it takes
// from its backseat are what the vehicle flies. Configuration errors exit with status 2 before any
// DDS entity exists; SIGINT and SIGTERM stop it cleanly.
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "auvmap/common/config_files.hpp"
#include "auvmap/common/demand.hpp"
#include "auvmap/common/process.hpp"
#include "auvmap/common/random.hpp"
#include "auvmap/simulator/acoustic_channel.hpp"
#include "auvmap/simulator/command_board.hpp"
#include "auvmap/simulator/dds/sim_port.hpp"
#include "auvmap/simulator/frontseat/frontseat_host.hpp"
#include "auvmap/simulator/world.hpp"

namespace {

// The acoustic channel's random stream (the world's are 1 and 2).
constexpr std::uint64_t kAcousticStream = 3;


using namespace auvmap;
using namespace auvmap::simulator;
using Clock = std::chrono::steady_clock;

struct Options : process::MissionOptions {
  std::string vehicles_dir;
  std::string mode = "lockstep";
  std::string record;
  std::string events;
  std::string links;  // the comms model's table, as JSON, for a launcher
  std::string ip_vehicles;  // replaces comms.ip_vehicles ("none": no vehicle on IP)
  std::string frontseat;                      // huxley:PORT
  std::vector<std::string> frontseat_faults;  // ID:SPEC each
  long long seed = -1;
  double realtime_factor = 1.0;
  double pace = 0.0;  // lockstep: at most this many simulated seconds per wall second; 0: no limit
  double step_timeout_ms = 500.0;
  double start_timeout_s = 30.0;
  int miss_limit = 3;
  int wait_readers = 0;  // lockstep: the clock readers to wait for before step 0

  /// Every rule of the simulator's own options. \throws InputError.
  void ValidateOrThrow() const {
    if (wait_readers < 0 || wait_readers > 1000)
      throw InputError("--wait-readers = " + std::to_string(wait_readers) + ": must be in [0, 1000]");
    if (mode != "lockstep" && mode != "realtime") throw InputError("--mode = " + mode + ": must be lockstep or realtime");
    if (!(pace >= 0.0 && pace <= 10000.0))
      throw InputError("--pace = " + std::to_string(pace) + ": must be in [0, 10000] (0: as fast as the agents)");
    if (pace > 0.0 && mode != "lockstep")
      throw InputError("--pace = " + std::to_string(pace) + ": only in lockstep mode (real-time mode has --realtime-factor)");
    if (!(realtime_factor > 0.0 && realtime_factor <= 10000.0))
      throw InputError("--realtime-factor = " + std::to_string(realtime_factor) + ": must be in (0, 10000]");
    if (!(step_timeout_ms > 0.0)) throw InputError("--step-timeout-ms = " + std::to_string(step_timeout_ms) + ": must be > 0");
    if (!frontseat.empty() && mode != "realtime")
      throw InputError("--frontseat = " + frontseat + ": needs --mode realtime (a frontseat keeps the vehicle's own time)");
    if (frontseat.empty() && !frontseat_faults.empty())
      throw InputError("--frontseat-faults = " + frontseat_faults.front() + ": needs --frontseat");
    process::CheckDomain(domain);
  }
};

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

/// A file the run writes (--record, --events), or none.
struct OutFile {
  std::FILE* f = nullptr;
  OutFile(const std::string& path, const char* mode, const char* option) {
    if (path.empty()) return;
    f = std::fopen(path.c_str(), mode);
    if (!f) throw InputError(std::string(option) + " = " + path + ": cannot be written");
  }
  ~OutFile() {
    if (f) std::fclose(f);
  }
  OutFile(const OutFile&) = delete;
  OutFile& operator=(const OutFile&) = delete;
};

void Record(std::FILE* f, const World& w, const StepReport& rep) {
  if (!f) return;
  // Hex floats: the file compares bit for bit.
  for (std::size_t i = 0; i < w.size(); ++i) {
    const auto& s = w.truth(i);
    std::fprintf(f, "v,%llu,%d", static_cast<unsigned long long>(rep.step), w.id(i));
    for (int j = 0; j < 6; ++j) std::fprintf(f, ",%a", s.eta[j]);
    for (int j = 0; j < 6; ++j) std::fprintf(f, ",%a", s.nu[j]);
    std::fprintf(f, "\n");
  }
  for (const auto& s : rep.samples)
    std::fprintf(f, "s,%llu,%d,%llu,%a,%a,%a,%a,%a\n", static_cast<unsigned long long>(rep.step), s.vehicle_id,
                 static_cast<unsigned long long>(s.seq), s.t_s, s.value, s.nav.p_W.x(), s.nav.p_W.y(), s.nav.p_W.z());
}

/// The world's events of a step: logged, and one JSON line each in --events.
std::uint64_t LogEvents(const StepReport& rep, std::FILE* events) {
  for (const WorldEvent& e : rep.events) {
    spdlog::info("event {} vehicle {} at t = {:.2f} s, position [{:.2f}, {:.2f}, {:.2f}]", ToString(e.kind), e.vehicle_id,
                 e.t_s, e.p_W.x(), e.p_W.y(), e.p_W.z());
    if (!events) continue;
    std::fprintf(events, "{\"t_s\": %.3f, \"vehicle\": %d, \"kind\": \"%s\", \"p_W\": [%.3f, %.3f, %.3f]}\n", e.t_s,
                 e.vehicle_id, ToString(e.kind), e.p_W.x(), e.p_W.y(), e.p_W.z());
    std::fflush(events);
  }
  return rep.events.size();
}

/// The loop around the world: publish the step, collect its commands,
/// step. The world, the board and the port are built before it runs.
class Simulation {
 public:
  Simulation(const Options& o, const Scenario& s, World& world, CommandBoard& board, simulator::dds::SimulatorPort& port,
             frontseat::FrontseatHost* frontseats)
      : o_(o), s_(s), world_(world), board_(board), port_(port), frontseats_(frontseats), lockstep_(o.mode == "lockstep"),
        map_grid_(s.grid.ToGrid()), truth_fits_(map_grid_.size() <= 1048576) {
    if (!truth_fits_) spdlog::warn("the map grid has {} cells, more than a TruthSnapshot holds; none are sent", map_grid_.size());
    if (s.comms.enabled && s.comms.modem.enabled) {
      channel_.emplace(s.comms, acoustic::ModemMembers(s), StreamSeed(s.seed, kAcousticStream, 0),
                       acoustic::ModemListeners(s));
      const auto& sc = channel_->schedule();
      spdlog::info("acoustic modems: {} bit/s, {}-byte frames of {:.2f} s, {} slots of {:.2f} s ({} members, cycle {:.1f} s)",
                   s.comms.modem.bit_rate_bps, s.comms.modem.frame_bytes, sc.frame_s(), s.comms.modem.mac, sc.slot_s(),
                   sc.members().size(), sc.cycle_s());
      std::string ip;
      for (int id : s.comms.ip_vehicles) ip += (ip.empty() ? "" : ", ") + std::to_string(id);
      spdlog::info("vehicles on IP links: {}; the others' links are acoustic (IP at the surface{})",
                   ip.empty() ? "none" : ip, s.comms.full_link_windows.empty() ? "" : " and in the full-link windows");
    }
  }

  void Run(std::FILE* record, std::FILE* events) {
    while (!process::StopRequested()) {
      Publish();
      if (world_.Finished()) break;
      if (lockstep_) {
        WaitForCommands();
        if (o_.pace > 0.0) WaitForWallTime(o_.pace);  // the step ends no sooner than its wall time at the pace
      } else {
        Take();
        WaitForWallTime(o_.realtime_factor);
      }
      if (process::StopRequested()) break;
      last_ = world_.Step(CloseStep());
      events_ += LogEvents(last_, events);
      Record(record, world_, last_);
    }
  }

  void Summary() const {
    const CommandCounts& c = board_.counts();
    if (process::StopRequested()) spdlog::info("stopping on signal {}", process::StopSignal().load());
    spdlog::info(
        "finished at step {} (t = {} s) in {:.2f} s wall: commands accepted {}, clamped {}, rejected {} (unknown vehicle "
        "{}, not finite {}, stale {}, future {}); missed {}; samples {}; events {}",
        world_.step(), world_.t(), Seconds(Clock::now() - wall0_), c.accepted, c.clamped, c.rejected(), c.unknown_vehicle,
        c.not_finite, c.stale, c.future, missed_, samples_, events_);
    spdlog::info("commands refused for naming another vehicle than the partition they were written in: {}",
                 port_.foreign_commands());
    if (frontseats_)
      for (const auto& line : frontseats_->Figures()) spdlog::info("{}", line);
    if (channel_) {
      const ChannelCounters& k = channel_->counters();
      spdlog::info(
          "acoustic channel: frames offered {}, refused {} (queue full or not a member) and {} by the port, sent {}; "
          "receptions delivered {}, lost to range {}, to collisions {}, to half duplex {}",
          k.offered, k.queue_full, port_.modem_rejects(), k.sent, k.delivered, k.lost_range, k.lost_collision,
          k.lost_half_duplex);
    }
  }

 private:
  /// Step k's messages: the last step's samples first (an agent plans as
  /// soon as its navigation for this step is in, and by then its sample is
  /// too), the clock and navigation, the link table, the truth when due.
  void Publish() {
    const std::uint64_t k = world_.step();
    std::vector<NavFix> navs;
    for (std::size_t i = 0; i < world_.size(); ++i) navs.push_back(world_.Navigation(i));
    port_.SetStep(world_, navs, lockstep_);
    if (frontseats_) frontseats_->AfterStep(world_, navs, last_);
    port_.PublishSamples(last_.samples, k);
    samples_ += last_.samples.size();
    port_.Announce();
    port_.PublishLinks(world_, s_.comms);
    if (channel_) port_.PublishReceptions(channel_->Advance(world_.t(), ModemPositions()));
    const double every = s_.simulator.truth_snapshot_interval_s;
    if (truth_fits_ && every > 0.0 && world_.t() + 1e-9 >= next_truth_) {
      port_.PublishTruth(k, world_.t(), map_grid_, world_.ocean().OnMapGrid());
      next_truth_ += every;
    }
  }

  /// Lockstep: until every live vehicle's command for the step is in or
  /// the step's timeout passes, the clock and navigation again every 250 ms.
  void WaitForCommands() {
    const std::uint64_t k = world_.step();
    const double limit = k == 0 ? o_.start_timeout_s : o_.step_timeout_ms / 1000.0;
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(limit));
    Take();
    auto next_announce = Clock::now() + std::chrono::milliseconds(250);
    // Step 0 also waits for the mission's other processes to listen (a
    // field server that matches only after a fast mission has ended would
    // never see the clock move), and for the field server's truth reader
    // when truth goes out: one matched a few steps late had no truth of
    // step 0 to score it against, and a run's figures then depended on it.
    // Matched on the writer's side is not enough: the field server's
    // reader takes the snapshot only once it has discovered the writer too,
    // and in a fast lockstep mission the next snapshot (the writer keeps the
    // last) could replace step 0's first. So step 0 waits until the truth
    // is acknowledged.
    const bool truth_out = truth_fits_ && s_.simulator.truth_snapshot_interval_s > 0.0 && o_.wait_readers > 0;
    auto listening = [&] {
      return port_.clock_readers() >= o_.wait_readers &&
             (!truth_out || (port_.truth_readers() >= 1 && port_.truth_delivered()));
    };
    auto ready = [&] { return board_.Complete(k) && (k > 0 || listening()); };
    while (!ready() && !process::StopRequested()) {
      const double left = Seconds(deadline - Clock::now());
      if (left <= 0.0) break;
      port_.Wait(std::min(left, 0.05));
      Take();
      if (Clock::now() >= next_announce) {
        port_.Announce();
        next_announce += std::chrono::milliseconds(250);
      }
    }
  }

  /// Takes commands until the end of this step on the wall clock at `speed`
  /// simulated seconds per wall second.
  void WaitForWallTime(double speed) {
    const auto due = wall0_ + std::chrono::duration_cast<Clock::duration>(
                                  std::chrono::duration<double>((world_.t() + world_.dt()) / speed));
    while (Clock::now() < due && !process::StopRequested()) {
      const double left = Seconds(due - Clock::now());
      if (frontseats_)
        frontseats_->Wait(std::min(left, 0.01));
      else
        port_.Wait(std::min(left, 0.05));
      Take();
    }
  }

  /// Where the modems are: the vehicles' true positions, and the shore
  /// gateway's when the comms model places one.
  std::map<std::uint16_t, Vector3> ModemPositions() const {
    std::map<std::uint16_t, Vector3> at;
    for (std::size_t i = 0; i < world_.size(); ++i)
      at[static_cast<std::uint16_t>(world_.id(i))] = world_.truth(i).eta.head<3>();
    if (s_.comms.has_shore) at[kFieldServerId] = s_.comms.shore_m;
    return at;
  }

  /// Commands from DDS, and the frontseats' lines from their backseats.
  void Take() {
    port_.Drain(world_, board_);
    if (channel_) port_.DrainModems(*channel_, world_.t());
    if (frontseats_) frontseats_->Poll(world_.t());
  }

  /// The commands the step applies (a vehicle without one holds its last).
  std::vector<ActuatorState> CloseStep() {
    const std::uint64_t k = world_.step();
    std::vector<int> missed;
    std::vector<ActuatorState> cmds = board_.Close(k, &missed);
    if (frontseats_)
      frontseats_->Fly(world_);
    else
      for (std::size_t i = 0; i < world_.size(); ++i) world_.SetSetpoints(i, board_.setpoints(i));
    if (!lockstep_) return cmds;
    for (int id : missed) {
      ++missed_;
      const auto i = world_.IndexOf(id);
      spdlog::warn("vehicle {} sent no command for step {}: holding its last one{}", id, k,
                   i && !board_.live(*i) ? "; it is lost and no longer waited for" : "");
    }
    return cmds;
  }

  const Options& o_;
  const Scenario& s_;
  World& world_;
  CommandBoard& board_;
  simulator::dds::SimulatorPort& port_;
  frontseat::FrontseatHost* frontseats_;
  bool lockstep_;
  Grid3 map_grid_;
  bool truth_fits_;
  const Clock::time_point wall0_ = Clock::now();
  double next_truth_ = 0.0;
  std::uint64_t missed_ = 0, events_ = 0, samples_ = 0;
  StepReport last_;
  std::optional<AcousticChannel> channel_;
};

int Run(const Options& o) {
  // Everything that can be wrong with the input is found before DDS starts.
  Scenario s = o.LoadScenario();
  if (o.seed >= 0) s.seed = static_cast<std::uint64_t>(o.seed);
  if (!o.ip_vehicles.empty()) SetIpVehicles(s, "--ip-vehicles", o.ip_vehicles);
  std::vector<VehicleParams> models;
  for (const auto& v : s.vehicles) models.push_back(FindVehicle(v.model, process::VehiclesDir(s, o.vehicles_dir)));
  o.ValidateOrThrow();
  const auto transport = auvmap::dds::ParseTransport(o.transport);
  const OutFile record(o.record, "w", "--record");
  const OutFile events(o.events, "a", "--events");  // one JSON object per line
  const auto flow = MakeFlow(s);
  spdlog::info("the true flow: {}", flow->Describe());
  World world(s, models, *flow);
  std::vector<int> ids;
  std::vector<const VehicleModel*> limits;
  for (std::size_t i = 0; i < world.size(); ++i) {
    ids.push_back(world.id(i));
    limits.push_back(&world.model(i));
  }
  CommandBoard board(ids, limits, o.mode == "lockstep", o.miss_limit);
  std::unique_ptr<frontseat::FrontseatHost> frontseats;
  if (!o.frontseat.empty()) {
    std::map<int, std::vector<FrontseatFault>> faults;
    for (const auto& f : o.frontseat_faults) {
      auto [id, list] = frontseat::ParseVehicleFaults("--frontseat-faults", f);
      auto& to = faults[id];
      to.insert(to.end(), list.begin(), list.end());
    }
    frontseats = std::make_unique<frontseat::FrontseatHost>(
        s, world, frontseat::ParseFrontseatListen("--frontseat", o.frontseat), faults);
  }

  simulator::dds::SimulatorPort port(s, o.domain, transport, o.security, o.links);
  spdlog::info("auvmap-sim: scenario {} ({} vehicles, {} s, step {} s), seed {}, domain {}, {} mode", s.name,
               world.size(), s.duration_s, s.time_step_s, s.seed, o.domain, o.mode);
  Simulation sim(o, s, world, board, port, frontseats.get());
  sim.Run(record.f, events.f);
  // The last step's messages reach the readers before the participant goes:
  // 8 s in all, shared by the writers, so a reader still repairing a loss
  // (a flooded socket) gets the time the others did not need.
  if (!port.WaitForAcks(8.0)) spdlog::warn("some readers did not acknowledge the last messages within 8 s");
  sim.Summary();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"auvmap-sim: the simulated ocean and vehicles, over DDS"};
  app.set_version_flag("--version", std::string(AUVMAP_VERSION));
  Options o;
  process::AddMissionOptions(app, o);
  app.add_option("--vehicles-dir", o.vehicles_dir, "directory of the vehicle files (default: <scenario dir>/../vehicles)");
  app.add_option("--mode", o.mode, "lockstep | realtime");
  app.add_option("--realtime-factor", o.realtime_factor, "real-time mode: simulated seconds per wall second");
  app.add_option("--pace", o.pace, "lockstep: at most this many simulated seconds per wall second (0: no limit)");
  app.add_option("--step-timeout-ms", o.step_timeout_ms, "lockstep: longest wait for a step's commands");
  app.add_option("--start-timeout-s", o.start_timeout_s, "lockstep: longest wait for the first commands");
  app.add_option("--wait-readers", o.wait_readers,
                 "lockstep: before step 0, wait (within --start-timeout-s) until this many readers take the clock");
  app.add_option("--miss-limit", o.miss_limit, "lockstep: missed steps in a row before a vehicle is no longer waited for");
  app.add_option("--seed", o.seed, "overrides the scenario's seed");
  app.add_option("--ip-vehicles", o.ip_vehicles,
                 "with modems: the vehicles on IP links, replacing the scenario's comms.ip_vehicles (2,3 or none)");
  app.add_option("--links", o.links, "with the scenario's comms model on: write its link table here every step (JSON)");
  app.add_option("--events", o.events, "append the world's events (launches, terrain contact, leaving the domain) as JSON lines");
  app.add_option("--frontseat", o.frontseat,
                 "huxley:PORT: each vehicle is also a frontseat behind Bluefin's payload interface, vehicle i (from 0) "
                 "on TCP PORT + i of 127.0.0.1 (PORT 0: any free ports); needs --mode realtime");
  app.add_option("--frontseat-faults", o.frontseat_faults,
                 "ID:FAULTS for vehicle ID's frontseat, FAULTS a comma list of refuse@T+D, takeback@T+D, drop@T, "
                 "malformed@T, stale@T (mission seconds); repeatable");
  app.add_option("--record", o.record, "write the true trajectories and samples (hex floats) to this file");
  CLI11_PARSE(app, argc, argv);
  return process::Run("auvmap-sim", o.log_level, [&] { return Run(o); });
}
