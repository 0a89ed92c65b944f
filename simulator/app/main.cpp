// auvmap-sim: the ocean and the vehicles as a DDS participant.
//
// Each control step k: publish Clock(k), every vehicle's NavEstimate, the
// samples taken since step k-1 and (periodically) a TruthSnapshot; collect
// ActuatorCommands for step k (lockstep: until every live vehicle's command
// is in or the step timeout passes; real time: until the wall clock says
// so); step the world. Configuration errors exit with status 2 before any
// DDS entity exists; SIGINT and SIGTERM stop it cleanly.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "auvmap/common/config_files.hpp"
#include "auvmap/common/atomic_file.hpp"
#include "auvmap/common/comms.hpp"
#include "auvmap/common/demand.hpp"
#include "auvmap/common/process.hpp"
#include "auvmap/common/scenario.hpp"
#include "auvmap/dds/convert.hpp"
#include "auvmap/dds/participant.hpp"
#include "auvmap/simulator/command_board.hpp"
#include "auvmap/simulator/dds/convert.hpp"
#include "auvmap/simulator/world.hpp"
#include "auvmap/common/security_files.hpp"

namespace {


struct Options : auvmap::process::MissionOptions {
  std::string vehicles_dir;
  std::string mode = "lockstep";
  std::string record;
  std::string events;
  std::string links;  // the comms model's table, as JSON, for a launcher
  long long seed = -1;
  double realtime_factor = 1.0;
  double pace = 0.0;  // lockstep: at most this many simulated seconds per wall second; 0: no limit
  double step_timeout_ms = 500.0;
  double start_timeout_s = 30.0;
  int miss_limit = 3;
};

using Clock = std::chrono::steady_clock;
double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// A rejected command is logged; a flood of them is thinned so the log stays
// readable (every one is counted).
void LogVerdict(const auvmap::simulator::CommandResult& r) {
  static std::uint64_t n = 0;
  ++n;
  if (n <= 20 || n % 100 == 0) spdlog::warn("{}: {}", auvmap::simulator::ToString(r.verdict), r.message);
}

void Record(std::FILE* f, const auvmap::simulator::World& w, const auvmap::simulator::StepReport& rep) {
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

int Run(const Options& o) {
  using namespace auvmap;
  using namespace auvmap::simulator;
  // Everything that can be wrong with the input is found before DDS starts.
  Scenario s = o.LoadScenario();
  if (o.seed >= 0) s.seed = static_cast<std::uint64_t>(o.seed);
  const std::string vdir = auvmap::process::VehiclesDir(s, o.vehicles_dir);
  std::vector<VehicleParams> models;
  for (const auto& v : s.vehicles) models.push_back(FindVehicle(v.model, vdir));
  if (o.mode != "lockstep" && o.mode != "realtime") throw InputError("--mode = " + o.mode + ": must be lockstep or realtime");
  if (!(o.pace >= 0.0 && o.pace <= 10000.0))
    throw InputError("--pace = " + std::to_string(o.pace) + ": must be in [0, 10000] (0: as fast as the agents)");
  if (o.pace > 0.0 && o.mode != "lockstep")
    throw InputError("--pace = " + std::to_string(o.pace) + ": only in lockstep mode (real-time mode has --realtime-factor)");
  if (!(o.realtime_factor > 0.0 && o.realtime_factor <= 10000.0))
    throw InputError("--realtime-factor = " + std::to_string(o.realtime_factor) + ": must be in (0, 10000]");
  if (!(o.step_timeout_ms > 0.0)) throw InputError("--step-timeout-ms = " + std::to_string(o.step_timeout_ms) + ": must be > 0");
  auvmap::process::CheckDomain(o.domain);
  const auto transport = auvmap::dds::ParseTransport(o.transport);
  const bool lockstep = o.mode == "lockstep";
  std::FILE* record = nullptr;
  if (!o.record.empty()) {
    record = std::fopen(o.record.c_str(), "w");
    if (!record) throw InputError("--record = " + o.record + ": cannot be written");
  }
  std::FILE* events = nullptr;  // one JSON object per line
  if (!o.events.empty()) {
    events = std::fopen(o.events.c_str(), "a");
    if (!events) throw InputError("--events = " + o.events + ": cannot be written");
  }
  const auto flow = MakeFlow(s);
  World world(s, models, *flow);
  std::vector<int> ids;
  std::vector<const VehicleModel*> limits;
  for (std::size_t i = 0; i < world.size(); ++i) {
    ids.push_back(world.id(i));
    limits.push_back(&world.model(i));
  }
  CommandBoard board(ids, limits, lockstep, o.miss_limit);
  const Grid3 map_grid = s.grid.ToGrid();
  const bool truth_fits = map_grid.size() <= 1048576;
  if (!truth_fits) spdlog::warn("the map grid has {} cells, more than a TruthSnapshot holds; none are sent", map_grid.size());

  auvmap::dds::Participant participant(o.domain, "auvmap-sim", transport, 0.0, 0, auvmap::dds::Security{o.security, auvmap::security::kSimIdentity});
  auto clock_w = participant.MakeWriter<::auvmap::Clock>();
  auto nav_w = participant.MakeWriter<::auvmap::NavEstimate>();
  auto sample_w = participant.MakeWriter<::auvmap::SensorSample>();
  auto truth_w = participant.MakeWriter<::auvmap::TruthSnapshot>();
  std::optional<auvmap::dds::Writer<::auvmap::CommsLinks>> links_w;
  if (s.comms.enabled) links_w.emplace(participant.MakeWriter<::auvmap::CommsLinks>());
  // The comms model, from the true positions: published every step, and
  // written to --links for a launcher that sets it as network rules.
  bool links_warned = false;  // a --links file that cannot be written is reported once
  auto publish_links = [&](std::uint64_t k) {
    if (!links_w) return;
    std::vector<std::pair<std::uint16_t, auvmap::Vector3>> at;
    for (std::size_t i = 0; i < world.size(); ++i)
      at.emplace_back(static_cast<std::uint16_t>(world.id(i)), world.truth(i).eta.head<3>());
    const auvmap::LinkTable table = auvmap::LinkTable::Compute(at, s.comms, k, world.t());
    links_w->Write(auvmap::dds::ToIdl(table));
    if (o.links.empty()) return;
    std::string j = "{\"step\": " + std::to_string(k) + ", \"t_s\": " + std::to_string(world.t()) +
                    ", \"bandwidth_bytes_s\": " + std::to_string(table.bandwidth_bytes_s) + ", \"links\": [";
    bool first = true;
    for (const auto& [pair, share] : table.loss) {
      j += (first ? "" : ", ") + std::string("[") + std::to_string(pair.first) + ", " + std::to_string(pair.second) +
           ", " + std::to_string(share) + "]";
      first = false;
    }
    j += "]}\n";
    std::string why;
    if (!auvmap::WriteFileAtomically(o.links, j, &why) && !links_warned) {
      spdlog::warn("auvmap-sim: --links: {} (the link table is still published)", why);
      links_warned = true;
    }
  };
  auto cmd_r = participant.MakeReader<::auvmap::ActuatorCommand>();
  spdlog::info("auvmap-sim: scenario {} ({} vehicles, {} s, step {} s), seed {}, domain {}, {} mode", s.name,
               world.size(), s.duration_s, s.time_step_s, s.seed, o.domain, o.mode);

  const auto wall0 = Clock::now();
  const double truth_every = s.simulator.truth_snapshot_interval_s;
  double next_truth = 0.0;
  std::uint64_t missed_total = 0, events_total = 0, samples_total = 0;
  StepReport last;
  std::vector<::auvmap::ActuatorCommand> inbox;
  auto drain = [&]() {
    inbox.clear();
    cmd_r.TakeAll(inbox);
    for (const auto& c : inbox) {
      const auto i = world.IndexOf(c.vehicle_id());
      const bool was_live = i && board.live(*i);
      const CommandResult r = board.Offer(simulator::dds::FromIdl(c), world.step());
      if (!r.message.empty()) LogVerdict(r);
      if (i && !was_live && board.live(*i)) spdlog::info("vehicle {} is back at step {}", c.vehicle_id(), world.step());
    }
  };
  // Takes commands until the end of this step on the wall clock at `speed`
  // simulated seconds per wall second.
  auto wait_for_wall_time = [&](double speed) {
    const auto due = wall0 + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>((world.t() + world.dt()) / speed));
    while (Clock::now() < due && !auvmap::process::StopRequested()) {
      cmd_r.Wait(std::min(Seconds(due - Clock::now()), 0.05));
      drain();
    }
  };
  while (!auvmap::process::StopRequested()) {
    const std::uint64_t k = world.step();
    const auto clock_msg = simulator::dds::MakeClock(k, world.t(), world.dt(), lockstep);
    std::vector<::auvmap::NavEstimate> navs;
    for (std::size_t i = 0; i < world.size(); ++i)
      navs.push_back(simulator::dds::MakeNav(world.id(i), k, world.t(), world.Navigation(i), world.truth(i)));
    // The step's clock and navigation go out again while the world waits:
    // a reader matched in the middle of the first write can miss it, and
    // an agent that joins late needs them. Re-sending the same messages
    // keeps the run deterministic.
    auto announce = [&] {
      clock_w.Write(clock_msg);
      for (const auto& n : navs) nav_w.Write(n);
    };
    // The last step's samples first: an agent plans as soon as its
    // navigation for this step is in, and by then its sample is too.
    for (const SampleRecord& r : last.samples) sample_w.Write(simulator::dds::ToIdl(r, k));
    samples_total += last.samples.size();
    announce();
    publish_links(k);
    if (truth_fits && truth_every > 0.0 && world.t() + 1e-9 >= next_truth) {
      truth_w.Write(simulator::dds::MakeTruth(k, world.t(), map_grid, world.ocean().OnMapGrid()));
      next_truth += truth_every;
    }
    if (world.Finished()) break;

    if (lockstep) {
      const double limit = k == 0 ? o.start_timeout_s : o.step_timeout_ms / 1000.0;
      const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(limit));
      drain();
      auto next_announce = Clock::now() + std::chrono::milliseconds(250);
      while (!board.Complete(k) && !auvmap::process::StopRequested()) {
        const double left = Seconds(deadline - Clock::now());
        if (left <= 0.0) break;
        cmd_r.Wait(std::min(left, 0.05));
        drain();
        if (Clock::now() >= next_announce) {
          announce();
          next_announce += std::chrono::milliseconds(250);
        }
      }
      // Paced: the step ends no sooner than its wall time at the pace.
      if (o.pace > 0.0) wait_for_wall_time(o.pace);
    } else {
      drain();
      wait_for_wall_time(o.realtime_factor);
    }
    if (auvmap::process::StopRequested()) break;
    std::vector<int> missed;
    const std::vector<ActuatorState> cmds = board.Close(k, &missed);
    if (lockstep) {
      for (int id : missed) {
        ++missed_total;
        const auto i = world.IndexOf(id);
        spdlog::warn("vehicle {} sent no command for step {}: holding its last one{}", id, k,
                     i && !board.live(*i) ? "; it is lost and no longer waited for" : "");
      }
      }
    last = world.Step(cmds);
    for (const WorldEvent& e : last.events) {
      ++events_total;
      spdlog::info("event {} vehicle {} at t = {:.2f} s, position [{:.2f}, {:.2f}, {:.2f}]", ToString(e.kind),
                   e.vehicle_id, e.t_s, e.p_W.x(), e.p_W.y(), e.p_W.z());
      if (events) {
        std::fprintf(events, "{\"t_s\": %.3f, \"vehicle\": %d, \"kind\": \"%s\", \"p_W\": [%.3f, %.3f, %.3f]}\n",
                     e.t_s, e.vehicle_id, ToString(e.kind), e.p_W.x(), e.p_W.y(), e.p_W.z());
        std::fflush(events);
      }
    }
    Record(record, world, last);
  }
  if (record) std::fclose(record);
  if (events) std::fclose(events);
  // The last step's messages reach the readers before the participant goes:
  // 8 s in all, shared by the writers, so a reader still repairing a loss
  // (a flooded socket) gets the time the others did not need.
  const auto ack_deadline = Clock::now() + std::chrono::seconds(8);
  auto ack_left = [&] { return std::max(0.0, Seconds(ack_deadline - Clock::now())); };
  bool acked = clock_w.WaitForAcks(ack_left());
  acked = nav_w.WaitForAcks(ack_left()) && acked;
  acked = sample_w.WaitForAcks(ack_left()) && acked;
  acked = truth_w.WaitForAcks(ack_left()) && acked;
  if (!acked) spdlog::warn("some readers did not acknowledge the last messages within 8 s");
  const CommandCounts& c = board.counts();
  const double wall = Seconds(Clock::now() - wall0);
  if (auvmap::process::StopRequested()) spdlog::info("stopping on signal {}", auvmap::process::StopSignal().load());
  spdlog::info(
      "finished at step {} (t = {} s) in {:.2f} s wall: commands accepted {}, clamped {}, rejected {} (unknown vehicle "
      "{}, not finite {}, stale {}, future {}); missed {}; samples {}; events {}",
      world.step(), world.t(), wall, c.accepted, c.clamped, c.rejected(), c.unknown_vehicle, c.not_finite, c.stale,
      c.future, missed_total, samples_total, events_total);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"auvmap-sim: the simulated ocean and vehicles, over DDS"};
  app.set_version_flag("--version", std::string(AUVMAP_VERSION));
  Options o;
  auvmap::process::AddMissionOptions(app, o);
  app.add_option("--vehicles-dir", o.vehicles_dir, "directory of the vehicle files (default: <scenario dir>/../vehicles)");
  app.add_option("--mode", o.mode, "lockstep | realtime");
  app.add_option("--realtime-factor", o.realtime_factor, "real-time mode: simulated seconds per wall second");
  app.add_option("--pace", o.pace, "lockstep: at most this many simulated seconds per wall second (0: no limit)");
  app.add_option("--step-timeout-ms", o.step_timeout_ms, "lockstep: longest wait for a step's commands");
  app.add_option("--start-timeout-s", o.start_timeout_s, "lockstep: longest wait for the first commands");
  app.add_option("--miss-limit", o.miss_limit, "lockstep: missed steps in a row before a vehicle is no longer waited for");
  app.add_option("--seed", o.seed, "overrides the scenario's seed");
  app.add_option("--links", o.links, "with the scenario's comms model on: write its link table here every step (JSON)");
  app.add_option("--events", o.events, "append the world's events (launches, terrain contact, leaving the domain) as JSON lines");
  app.add_option("--record", o.record, "write the true trajectories and samples (hex floats) to this file");
  CLI11_PARSE(app, argc, argv);
  return auvmap::process::Run("auvmap-sim", o.log_level, [&] { return Run(o); });
}
