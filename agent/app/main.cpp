// auvmap-agent: one vehicle's agent as a DDS participant. Wiring only:
// what the agent decides is AgentStep's (agent/core), what crosses DDS is
// AgentPort's (agent/dds), what reaches the vehicle its driver's (sim:
// agent/dds, huxley: agent/vehicle); here the options become their
// configuration, the journal is opened and restored, and the loop hands
// one to the other.
// Configuration errors exit with status 2 before any DDS entity exists;
// SIGINT and SIGTERM stop it cleanly with the journal closed.
#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "auvmap/common/config_files.hpp"
#include "auvmap/agent/agent_step.hpp"
#include "auvmap/agent/dds/agent_port.hpp"
#include "auvmap/agent/dds/sim_modem.hpp"
#include "auvmap/common/journal.hpp"
#include "auvmap/common/process.hpp"
#include "auvmap/common/security_files.hpp"
#include "auvmap/common/signing.hpp"
#include "vehicle_options.hpp"

namespace {

using namespace auvmap;
using namespace auvmap::agent;

struct Options : process::MissionOptions, process::LinkOptions {
  std::string vehicles_dir, journal, planner;
  AgentStepConfig step;
  app::VehicleOptions vehicle;
  double time_budget_ms = 50.0;
  std::string solve_limit = "wall";
};

/// The measurement signer and the fleet's verifier, when security is on.
struct Signing {
  std::unique_ptr<MeasurementSigner> signer;
  std::unique_ptr<MeasurementVerifier> verifier;
};

Signing OpenSigning(const Options& o) {
  Signing g;
  if (o.security.empty()) return g;
  const auto id = static_cast<std::uint16_t>(o.step.id);
  g.signer = std::make_unique<MeasurementSigner>(id, o.security + "/" + security::SigningKeyFile(o.step.id));
  g.verifier = std::make_unique<MeasurementVerifier>(o.security);
  return g;
}

/// The journal's measurements held again; own seqs and samples continue.
void RestoreFromJournal(AgentStep& core, Journal& journal, const std::string& path) {
  const JournalLoad restored = journal.Load();
  core.Restore(restored.measurements, journal.LastSampleSeq());
  if (restored.skipped > 0) spdlog::warn("journal {}: {} damaged rows skipped", path, restored.skipped);
  if (!restored.measurements.empty())
    spdlog::info("journal {}: {} measurements restored, own seq continues at {}", path, restored.measurements.size(),
                 core.knowledge().next_seq());
}

/// Journal first: own measurements (with their samples), then the fleet's,
/// received at the clock's time.
void Persist(const StepActions& a, double clock_t_s, Journal& journal) {
  for (const auto& own : a.own) journal.AppendOwn(own.measurement, own.sample_seq);
  for (const auto& batch : a.journal) journal.Append(batch, clock_t_s);
  if (a.withdrawals) journal.SetMeta(kWithdrawalsMeta, FormatWithdrawals(*a.withdrawals));
}

void Log(const std::vector<LogEvent>& events) {
  for (const auto& e : events) {
    if (e.level == LogEvent::Level::kWarn)
      spdlog::warn("{}", e.text);
    else
      spdlog::info("{}", e.text);
  }
}

/// The vehicle's arrivals, the fleet's and the modem's, for one step.
Arrivals Collect(VehicleDriver& vehicle, agent::dds::AgentPort& port, agent::dds::SimModem* modem,
                 const AgentStep& core, double now) {
  VehicleArrivals v = vehicle.Collect(now);
  long long clock = core.clock_step();
  for (auto k : v.clock_steps) clock = std::max(clock, static_cast<long long>(k));
  Arrivals in = port.Collect(now, clock);
  Log(Merge(std::move(v), in));
  if (modem) in.acoustic = modem->Take();
  return in;
}

/// The acoustic batches signed with the vehicle's key and checked against
/// the fleet's, as the full-rate path's measurements are.
void SignBatches(AgentStep& core, const Signing& signing) {
  if (!signing.signer) return;
  core.SetBatchSigning(
      [&](const std::vector<std::uint8_t>& in) { return signing.signer->SignBytes(in); },
      [&](std::uint16_t origin, const std::vector<std::uint8_t>& in, const std::array<std::uint8_t, 64>& sig) {
        return signing.verifier->WhyNot(origin, in, sig);
      });
}

int Run(const Options& o) {
  const Scenario s = o.LoadScenario();
  o.step.ValidateOrThrow(s);
  PlannerSetup setup{o.planner.empty() ? s.planner.kind : ParsePlannerKind("--planner", o.planner),
                           static_cast<std::uint16_t>(o.step.id), o.time_budget_ms / 1000.0,
                           ParseSolveLimit("--solve-limit", o.solve_limit)};
  setup.ValidateOrThrow();
  process::CheckDomain(o.domain);
  const VehicleConfig& me = *std::find_if(s.vehicles.begin(), s.vehicles.end(),
                                          [&](const VehicleConfig& v) { return v.id == o.step.id; });
  const VehicleParams params = FindVehicle(me.model, process::VehiclesDir(s, o.vehicles_dir));
  const VehicleModel model(params);
  const std::string journal_path = o.journal.empty() ? "auvmap-agent-" + std::to_string(o.step.id) + ".db" : o.journal;
  Journal journal(journal_path);
  if (s.geodetic_origin) journal.SetGeodeticOrigin(*s.geodetic_origin);
  const auto flow = MakeForecastFlow(s);
  const Signing signing = OpenSigning(o);
  AgentStep::SignHook sign;
  if (signing.signer) sign = [&](PointMeasurement& m) { signing.signer->Sign(m); };
  // A restart honours the withdrawals its journal kept (a vehicle's
  // security directory may be read-only); the port hands them to the core.
  if (signing.verifier && !journal.Meta(kWithdrawalsMeta).empty())
    signing.verifier->Withdraw(ParseWithdrawals(journal.Meta(kWithdrawalsMeta), journal_path + ": withdrawals"));
  agent::dds::AgentPort port(s, setup.vehicle_id, {o.domain, o.transport, o.link_loss, o.comms_gate == "on", o.security},
                      signing.verifier.get());
  AgentStepConfig step = o.step;
  const auto vehicle = app::OpenVehicle(o.vehicle, s, me, params, port, journal.LastSampleSeq(), step);
  setup.command_mode = step.command_mode;
  AgentStep core(s, *flow, step, MakePlanner(setup, s, model, *flow), sign);
  SignBatches(core, signing);
  std::optional<agent::dds::SimModem> modem;
  if (core.acoustic()) modem.emplace(port.participant(), setup.vehicle_id);
  spdlog::info("{}", core.planner().Describe());
  spdlog::info("the flow the map and the planner run on{}: {}", s.forecast.DiffersFromTruth() ? " (the forecast)" : "",
               flow->Describe());
  RestoreFromJournal(core, journal, journal_path);
  journal.SetMeta("scenario", s.name);
  journal.SetMeta("vehicle_id", std::to_string(o.step.id));
  spdlog::info("auvmap-agent {}: scenario {}, planner {}, vehicle {}, {} commands, domain {}, journal {}", o.step.id,
               s.name, ToString(setup.kind), vehicle->Describe(), ToString(step.command_mode), o.domain, journal_path);
  const auto wall0 = std::chrono::steady_clock::now();
  auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count(); };
  while (!process::StopRequested()) {
    vehicle->Wait(0.01, core.NavDue());
    const double now = wall();
    const StepActions a = core.Step(Collect(*vehicle, port, modem ? &*modem : nullptr, core, now));
    Persist(a, core.clock_t_s(), journal);
    // The fleet first: in lockstep the peers' next plans wait for this
    // step's plan and measurements, and the simulator's next step waits
    // for the command.
    port.Send(a);
    vehicle->Send(a, now, true, core.state());
    if (modem && a.modem) modem->Send(*a.modem);
    for (const auto& why : a.rejects) process::LogReject(why);
    Log(a.events);
    const std::vector<std::string> refused = port.Gossip(core.knowledge(), now);
    core.CountRejected(refused.size());
    for (const auto& why : refused) process::LogReject(why);
    if (a.finished) break;
  }
  if (process::StopRequested()) {
    spdlog::info("stopping on signal {}", process::StopSignal().load());
    core.StopRequested();
  }
  port.LastWord(core, wall);
  const Knowledge& k = core.knowledge();
  const auto& c = k.counters();
  for (const auto& line : port.Figures()) spdlog::info("{}", line);
  for (const auto& line : vehicle->Figures()) spdlog::info("{}", line);
  if (const AcousticPath* ac = core.acoustic()) {
    const acoustic::LinkCounters& l = ac->link().counters();
    spdlog::info(
        "acoustic: frames sent {} ({} bytes: {} measurements in {} batches, {} plans, {} digests; {} batches relayed, "
        "{} repair asks, {} batches answering asks), own slots left quiet with every vehicle on IP {}, received {}, "
        "refused {}; peers' measurements held quantised {}, replaced by the exact ones {}, within the bounds {} of {}",
        l.frames_sent, l.bytes_sent, l.measurements_sent, l.batches_sent, l.plans_sent, l.digests_sent, l.relays_sent,
        l.asks_sent, l.answers_sent, ac->counters().slots_quiet, l.frames_received, l.frames_rejected, c.quantised, c.upgraded,
        ac->counters().bound_checks - ac->counters().bound_misses, ac->counters().bound_checks);
    std::string by_origin;
    for (const MeasurementLog::OriginHeld& h : k.log().HeldByOrigin())
      if (h.origin != o.step.id)
        by_origin += (by_origin.empty() ? "" : ", ") + std::to_string(h.origin) + ": " + std::to_string(h.held) + " (" +
                     std::to_string(h.quantised) + ")";
    spdlog::info("peers' measurements held by origin (of them quantised): {}", by_origin.empty() ? "none" : by_origin);
  }
  spdlog::info(
      "agent {} finished: held {} measurements (own {}, peers {}), map checksum {:016x} at step {}; published {}, "
      "rejected {}, duplicates {}, conflicts {}, repair requests {}, repair answers {}, replays {} (checkpoints held {}, "
      "{:.1f} MB), planner fallbacks {}",
      o.step.id, k.log().size(), c.own, c.peer, k.map().Checksum(), k.history().step(), core.counters().published,
      core.counters().rejected, c.duplicates, c.conflicts, port.gossip().anti_entropy().requests_sent(),
      port.gossip().anti_entropy().measurements_answered(), k.history().replays(), k.history().checkpoints(),
      static_cast<double>(k.history().checkpoint_bytes()) / 1e6, core.counters().fallbacks);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"auvmap-agent: one vehicle's mapping agent over DDS"};
  app.set_version_flag("--version", std::string(AUVMAP_VERSION));
  Options o;
  process::AddMissionOptions(app, o);
  process::AddLinkOptions(app, o);
  app.add_option("--id", o.step.id, "this vehicle's id in the scenario")->required();
  app.add_option("--planner", o.planner, "nmpc | lawnmower (default: the scenario's planner.kind)");
  app.add_option("--time-budget-ms", o.time_budget_ms, "nmpc: wall time per solve");
  app.add_option("--solve-limit", o.solve_limit,
                 "nmpc: wall (a solve ends at the time budget) | iterations (only its iteration count ends it: "
                 "plans independent of the machine's load, for lockstep)");
  app.add_option("--journal", o.journal, "journal file (default: auvmap-agent-<id>.db here)");
  app.add_option("--vehicles-dir", o.vehicles_dir, "directory of the vehicle files (default: <scenario dir>/../vehicles)");
  app.add_option("--linger-s", o.step.linger_s, "seconds of gossip after the mission's last step");
  app.add_option("--lease-s", o.step.lease_s, "a peer without a plan for this long is not live");
  app.add_flag("--lockstep", o.step.lockstep,
               "the simulator runs in lockstep: each plan waits for the fleet's step before, so the mission's outcome "
               "depends on its seed alone");
  app.add_option("--leave-at-s", o.step.leave_at_s,
                 "fault injection: leave the mission at this simulated time, as if stopped there (default: never)");
  app.add_option("--gone-s", o.step.gone_s, "lawnmower: a peer not heard for this long (wall s) has its lanes taken over");
  app.add_option("--vehicle-driver", o.vehicle.driver, "sim | huxley (default: the scenario's backseat.driver)");
  app.add_option("--command-mode", o.vehicle.command,
                 "actuators | setpoints (default: the scenario's backseat.command; huxley: setpoints)");
  app.add_option("--huxley", o.vehicle.huxley, "huxley: the frontseat's HOST:PORT (default: the scenario's backseat)");
  app.add_option("--gpsd", o.vehicle.gpsd, "huxley: the payload's gpsd HOST:PORT, for GNSS fixes at the surface");
  app.add_option("--ctd-port", o.vehicle.ctd_port, "huxley: the payload's CTD on this serial device (SBE 49 converted units)");
  app.add_option("--ctd-baud", o.vehicle.ctd_baud, "its baud rate (default: the scenario's backseat.ctd_baud, 9600)");
  app.add_option("--link-timeout-s", o.step.guard.link_timeout_s, "a frontseat silent this long: commands stop");
  app.add_option("--nav-timeout-s", o.step.guard.nav_timeout_s, "no navigation for this long: commands stop");
  CLI11_PARSE(app, argc, argv);
  return process::Run("auvmap-agent", o.log_level, [&] { return Run(o); });
}
