// auvmap-agent: one vehicle's agent as a DDS participant.
//
// It turns its vehicle's samples into measurements (journal first, then the
// map, then the fleet), applies the peers' measurements and repair answers,
// keeps the anti-entropy going, and each control step plans and commands
// its vehicle. Configuration errors exit with status 2 before any DDS
// entity exists; SIGINT and SIGTERM stop it cleanly with the journal
// closed.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "auvmap/agent/lawnmower.hpp"
#include "auvmap/agent/nmpc.hpp"
#include "auvmap/common/demand.hpp"
#include "auvmap/common/journal.hpp"
#include "auvmap/common/signing.hpp"
#include "auvmap/common/knowledge.hpp"
#include "auvmap/common/percentile.hpp"
#include "auvmap/common/process.hpp"
#include "auvmap/dds/convert.hpp"
#include "auvmap/dds/gossip.hpp"
#include "auvmap/dds/participant.hpp"

namespace {


struct Options : auvmap::process::MissionOptions, auvmap::process::LinkOptions {
  std::string vehicles_dir, journal, planner;
  int id = 0;
  double linger_s = 5.0, lease_s = 3.0, time_budget_ms = 50.0, gone_s = 60.0;
};

using SteadyClock = std::chrono::steady_clock;

int Run(const Options& o) {
  using namespace auvmap;
  using namespace auvmap::agent;
  const Scenario s = o.LoadScenario();
  if (o.id < 1 || o.id >= kFieldServerId)
    throw InputError("--id = " + std::to_string(o.id) + ": must be in [1, 65534]");
  const auto me = std::find_if(s.vehicles.begin(), s.vehicles.end(), [&](const VehicleConfig& v) { return v.id == o.id; });
  if (me == s.vehicles.end()) throw InputError("--id = " + std::to_string(o.id) + ": not a vehicle of scenario " + s.name);
  const std::string planner_kind = o.planner.empty() ? s.planner.kind : o.planner;
  if (planner_kind != "lawnmower" && planner_kind != "nmpc")
    throw InputError("--planner = " + planner_kind + ": must be nmpc or lawnmower");
  if (!(o.time_budget_ms > 0.0 && o.time_budget_ms <= 10000.0))
    throw InputError("--time-budget-ms = " + std::to_string(o.time_budget_ms) + ": must be in (0, 10000]");
  auvmap::process::CheckDomain(o.domain);
  const auto transport = auvmap::dds::ParseTransport(o.transport);
  const std::string vdir = auvmap::process::VehiclesDir(s, o.vehicles_dir);
  const VehicleModel model(FindVehicle(me->model, vdir));
  const auto id = static_cast<std::uint16_t>(o.id);
  const std::string journal_path = o.journal.empty() ? "auvmap-agent-" + std::to_string(o.id) + ".db" : o.journal;
  Journal journal(journal_path);
  const auto flow = MakeFlow(s);
  Knowledge core(s, id, *flow);
  const JournalLoad restored = journal.Load();
  core.Restore(restored.measurements);
  if (restored.skipped > 0) spdlog::warn("journal {}: {} damaged rows skipped", journal_path, restored.skipped);
  if (!restored.measurements.empty())
    spdlog::info("journal {}: {} measurements restored, own seq continues at {}", journal_path,
                 restored.measurements.size(), core.next_seq());
  std::uint64_t last_sample_seq = journal.LastSampleSeq();
  journal.SetMeta("scenario", s.name);
  journal.SetMeta("vehicle_id", std::to_string(o.id));
  std::unique_ptr<Lawnmower> lawnmower;
  std::unique_ptr<NmpcPlanner> nmpc;
  if (planner_kind == "lawnmower") {
    lawnmower = std::make_unique<Lawnmower>(s, id, model);
  } else {
    NmpcConfig nc = NmpcConfig::From(s.planner);
    nc.time_budget_s = o.time_budget_ms / 1000.0;
    nmpc = std::make_unique<NmpcPlanner>(s, model, *flow, nc);
    const ReducedModel& rm = nmpc->reduced();
    spdlog::info("nmpc: reduced model U {:.2f} m/s at {:.0f} rpm, yaw {:.3f}/s per rad (tau {:.2f} s), heave {:.2f} m/s per rad (tau {:.2f} s)",
                 rm.speed_m_s, rm.rpm, rm.yaw_gain, rm.yaw_tau_s, rm.heave_gain, rm.heave_tau_s);
  }
  ActuatorState applied;  // the last command sent
  const std::uint64_t last_step = static_cast<std::uint64_t>(std::llround(s.duration_s / s.time_step_s));

  auvmap::dds::Participant participant(o.domain, "auvmap-agent-" + std::to_string(o.id), transport, o.link_loss,
                                       s.seed * 65536u + static_cast<std::uint64_t>(o.id),
                                       auvmap::dds::Security{o.security, "agent-" + std::to_string(o.id)});
  auto clock_r = participant.MakeReader<::auvmap::Clock>();
  auto nav_r = participant.MakeReader<::auvmap::NavEstimate>();
  auto sample_r = participant.MakeReader<::auvmap::SensorSample>();
  auto plan_r = participant.MakeReader<::auvmap::PlannedPath>();
  auto weights_r = participant.MakeReader<::auvmap::MissionWeights>();
  auvmap::dds::GossipPort gossip(participant, id, auvmap::dds::AntiEntropyFor(s));
  // Security on: this vehicle signs its measurements; every measurement
  // taken from the fleet must carry its origin's signature.
  std::unique_ptr<auvmap::MeasurementSigner> signer;
  std::unique_ptr<auvmap::MeasurementVerifier> verifier;
  if (!o.security.empty()) {
    signer = std::make_unique<auvmap::MeasurementSigner>(id, o.security + "/agent-" + std::to_string(o.id) + ".sign.key");
    verifier = std::make_unique<auvmap::MeasurementVerifier>(o.security);
    gossip.SetVerifier(verifier.get());
  }
  auvmap::dds::CommsGatePort comms(participant, s, id, o.comms_gate == "on", gossip);
  auto plan_w = participant.MakeWriter<::auvmap::PlannedPath>();
  auto status_w = participant.MakeWriter<::auvmap::AgentStatus>();
  auto status_r = participant.MakeReader<::auvmap::AgentStatus>();
  auto cmd_w = participant.MakeWriter<::auvmap::ActuatorCommand>();
  spdlog::info("auvmap-agent {}: scenario {}, planner {}, domain {}, journal {}", o.id, s.name, planner_kind, o.domain,
               journal_path);

  const auto wall0 = SteadyClock::now();
  auto wall = [&] { return std::chrono::duration<double>(SteadyClock::now() - wall0).count(); };
  std::uint64_t rejected = 0, published = 0;
  long long clock_step = -1;
  std::optional<::auvmap::NavEstimate> nav;
  long long commanded_step = -1;
  ::auvmap::ActuatorCommand last_cmd;
  double last_cmd_wall = 0.0, next_status = 0.0, finished_at = -1.0;
  // Each peer's latest plan and when it came (wall time): a peer is live
  // while its plan is younger than the lease.
  struct Peer {
    auvmap::dds::PeerPlan plan;
    double seen = 0.0;
  };
  std::map<std::uint16_t, Peer> peers;
  // Peers that said they left the mission (their last status), until they
  // are heard again: the lawnmower re-splits their lanes.
  std::set<int> left;
  std::vector<::auvmap::AgentStatus> statuses;
  double last_solve_ms = 0.0;
  std::vector<double> solve_ms;  // every solve, for the status's percentiles
  std::uint64_t fallbacks = 0;
  std::string state = "waiting";

  auto reject = [&](const std::string& why) {
    ++rejected;
    auvmap::process::LogReject(why);
  };
  // A converted message's value, or nullopt with the reject counted.
  auto parsed_or_reject = [&](auto parsed) {
    if (!parsed.value) reject(parsed.error);
    return parsed.value;
  };
  auto accept = [&](const PointMeasurement& m, bool persist) {
    const AcceptResult r = core.Accept(m);
    if (r.kind == Accepted::kNew && persist) journal.Append(m);
    if (r.kind == Accepted::kRejected || r.kind == Accepted::kConflict) reject(r.message);
    return r.kind;
  };

  std::vector<::auvmap::Clock> clocks;
  std::vector<::auvmap::NavEstimate> navs;
  std::vector<::auvmap::SensorSample> samples;
  std::vector<::auvmap::PlannedPath> plans;
  std::vector<::auvmap::MissionWeights> weights_in;
  std::uint64_t weights_revision = 0;
  // The status: every second within the sending budget, and a few times
  // more at the end whatever the budget (the last word).
  auto publish_status = [&](double now, bool last_word) {
    int live = 0;
    for (const auto& [peer_id, peer] : peers) live += now - peer.seen <= o.lease_s ? 1 : 0;
    ::auvmap::AgentStatus st;
    st.agent_id(id);
    st.step(core.history().step());
    st.t_s(core.history().t());
    st.measurements_own(core.counters().own);
    st.measurements_peer(core.counters().peer);
    st.rejected(rejected);
    st.last_solve_ms(last_solve_ms);
    st.solves(solve_ms.size());
    if (!solve_ms.empty()) {
      st.solve_ms_median(Percentile(solve_ms, 0.5));
      st.solve_ms_p99(Percentile(solve_ms, 0.99));
      st.solve_ms_max(*std::max_element(solve_ms.begin(), solve_ms.end()));
    }
    st.state((state + ", " + std::to_string(live) + " peers live").substr(0, 64));
    if (last_word || gossip.SpendOn(st)) status_w.Write(st);
  };
  while (!auvmap::process::StopRequested()) {
    // Wake on the next clock, or, when this step's command is still due,
    // on the navigation it needs (the simulator writes it just after the
    // clock; waiting on the clock alone would sleep out the timeout).
    const bool nav_due = clock_step > commanded_step && (!nav || static_cast<long long>(nav->step()) < clock_step);
    if (nav_due)
      nav_r.Wait(0.01);
    else
      clock_r.Wait(0.01);
    const double now = wall();
    clocks.clear();
    clock_r.TakeAll(clocks);
    for (const auto& c : clocks)
      if (static_cast<long long>(c.step()) > clock_step) clock_step = static_cast<long long>(c.step());
    navs.clear();
    nav_r.TakeAll(navs);
    for (const auto& n : navs) {
      if (n.vehicle_id() != id || (nav && n.step() < nav->step())) continue;
      bool finite = std::isfinite(n.t_s());
      for (double v : n.p_W()) finite = finite && std::isfinite(v);
      for (double v : n.p_cov()) finite = finite && std::isfinite(v);
      for (double v : n.euler_rad()) finite = finite && std::isfinite(v);
      for (double v : n.nu_B()) finite = finite && std::isfinite(v);
      if (!finite) {
        reject("nav[vehicle " + std::to_string(o.id) + ", step " + std::to_string(n.step()) +
                  "]: every number must be finite");
        continue;
      }
      nav = n;
    }
    // Own samples: journal, map, fleet.
    samples.clear();
    sample_r.TakeAll(samples);
    for (const auto& smp : samples) {
      if (smp.vehicle_id() != id || smp.seq() <= last_sample_seq) continue;  // made into a measurement already
      last_sample_seq = smp.seq();
      PointMeasurement m;
      m.origin = id;
      m.seq = core.next_seq();
      m.t_s = smp.t_s();
      m.p_W = Vector3(smp.p_W()[0], smp.p_W()[1], smp.p_W()[2]);
      m.p_cov = auvmap::dds::UnpackCovariance(smp.p_cov());
      m.value = smp.value();
      m.noise_variance = smp.noise_variance();
      // Checked before it takes a sequence number: own numbers have no gaps.
      if (auto why = CheckMeasurement(m)) {
        reject("sample of vehicle " + std::to_string(o.id) + ": " + *why);
        continue;
      }
      m = core.MakeOwn(m.t_s, m.p_W, m.p_cov, m.value, m.noise_variance);
      if (signer) signer->Sign(m);
      journal.AppendOwn(m, smp.seq());
      accept(m, false);
      gossip.Publish(m);
      ++published;
    }
    std::vector<std::string> link_rejects;
    comms.Update(clock_step >= 0 ? static_cast<double>(clock_step) * s.time_step_s : 0.0, link_rejects);
    for (const auto& why : link_rejects) reject(why);
    auvmap::dds::GossipArrivals arrived = gossip.Take();
    for (const auto& m : arrived.live) accept(m, true);
    for (const auto& batch : arrived.batches) {
      // A repair batch goes to the journal in one transaction.
      std::vector<PointMeasurement> fresh;
      for (const auto& m : batch)
        if (accept(m, false) == Accepted::kNew) fresh.push_back(m);
      if (!fresh.empty()) journal.Append(fresh);
    }
    gossip.Answer(core.log(), now, arrived.rejects);
    for (const auto& why : arrived.rejects) reject(why);
    plans.clear();
    plan_r.TakeAll(plans);
    for (const auto& p : plans) {
      if (p.agent_id() == id || !gossip.Admit(p.agent_id(), p)) continue;
      if (auto plan = parsed_or_reject(auvmap::dds::FromIdl(p))) peers[p.agent_id()] = Peer{*plan, now};
    }

    statuses.clear();
    status_r.TakeAll(statuses);
    for (const auto& st : statuses) {
      if (st.agent_id() == id || !gossip.Admit(st.agent_id(), st)) continue;
      if (st.state().to_string().rfind("left", 0) == 0) {
        if (left.insert(st.agent_id()).second) spdlog::info("vehicle {} left the mission", st.agent_id());
      } else {
        left.erase(st.agent_id());
      }
    }

    // The operator's weights and zones, picked up at the next plan.
    weights_in.clear();
    weights_r.TakeAll(weights_in);
    for (const auto& w : weights_in) {
      if (w.revision() <= weights_revision) continue;
      const auto parsed = auvmap::dds::FromIdl(w);
      std::optional<std::string> why = parsed.value ? mission::CheckWeights(*parsed.value) : parsed.error;
      if (!why && nmpc) why = nmpc->SetWeights(*parsed.value);
      if (why) {
        reject(*why);
        continue;
      }
      weights_revision = w.revision();
      spdlog::info("weights revision {} applied: alpha_info {}, alpha_coll {}, alpha_zone {}, {} zones{}", w.revision(),
                   w.alpha_info(), w.alpha_coll(), w.alpha_zone(), w.zones().size(),
                   nmpc ? "" : " (the lawnmower follows its lanes regardless)");
    }

    // The map follows the clock; the command for step k needs nav of step k.
    if (clock_step >= 0) core.AdvanceTo(static_cast<std::uint64_t>(clock_step));
    if (clock_step > commanded_step && nav && static_cast<long long>(nav->step()) == clock_step &&
        static_cast<std::uint64_t>(clock_step) < last_step) {
      const Vector3 p(nav->p_W()[0], nav->p_W()[1], nav->p_W()[2]);
      const Vector3 euler(nav->euler_rad()[0], nav->euler_rad()[1], nav->euler_rad()[2]);
      Vector6 nu;
      for (int i = 0; i < 6; ++i) nu[i] = nav->nu_B()[static_cast<std::size_t>(i)];
      PlanOutput out;
      if (lawnmower) {
        // The layer's vehicles gone: those that left, and those not heard
        // for gone_s after they had been.
        std::vector<int> gone(left.begin(), left.end());
        for (const auto& [peer_id, peer] : peers)
          if (now - peer.seen > o.gone_s && !left.count(peer_id)) gone.push_back(peer_id);
        if (lawnmower->SetLive(gone, p)) {
          std::string who;
          for (int v : lawnmower->live()) who += (who.empty() ? "" : ", ") + std::to_string(v);
          spdlog::info("lanes re-split among vehicles {} at t = {:.0f} s", who, nav->t_s());
        }
        out = lawnmower->Step(p, euler, nu);
      } else {
        NmpcInput in;
        in.t_s = nav->t_s();
        in.p_W = p;
        in.psi = euler[2];
        in.yaw_rate = nu[5];
        in.heave_rate = (RotationZyx(euler[0], euler[1], euler[2]) * nu.head<3>()).z();
        const auto& c6 = nav->p_cov();
        in.position_sigma_m = std::sqrt(std::max(0.0, 0.5 * (c6[0] + c6[3])));
        in.last_command = applied;
        for (const auto& [peer_id, peer] : peers)
          if (now - peer.seen <= o.lease_s)  // a lapsed peer no longer counts
            in.peers.push_back(PeerPath{peer_id, peer.plan.t0_s, peer.plan.ts_s, peer.plan.path});
        const NmpcResult r = nmpc->Plan(in, core.map());
        last_solve_ms = r.solve_ms;
        solve_ms.push_back(r.solve_ms);
        if (r.fallback) {
          ++fallbacks;
          spdlog::warn("step {}: planner {}", clock_step, r.status);
        }
        out.command = r.command;
        out.path = r.path;
        out.state = std::string(r.fallback ? "fallback" : "planning") + (r.attracted ? ", attracted" : "");
      }
      applied = out.command;
      last_cmd = auvmap::dds::MakeCommand(id, static_cast<std::uint64_t>(clock_step), out.command);
      cmd_w.Write(last_cmd);
      last_cmd_wall = now;
      commanded_step = clock_step;
      state = out.state;
      const auto plan = auvmap::dds::MakePlan(id, static_cast<std::uint64_t>(clock_step), nav->t_s() + s.planner.sample_time_s,
                                              s.planner.sample_time_s, planner_kind, out.path);
      if (gossip.SpendOn(plan)) plan_w.Write(plan);  // else the next plan goes
    } else if (commanded_step == clock_step && commanded_step >= 0 && now - last_cmd_wall > 0.2) {
      cmd_w.Write(last_cmd);  // until the clock moves: a write before matching is lost
      last_cmd_wall = now;
    }
    gossip.DigestIfDue(now, core.history().step(), core.map().Checksum(), core.log());
    if (now >= next_status) {
      next_status = now + 1.0;
      publish_status(now, false);
    }
    if (clock_step >= 0 && static_cast<std::uint64_t>(clock_step) >= last_step && finished_at < 0) {
      finished_at = now;
      spdlog::info("mission end at step {}: gossiping {} s more", clock_step, o.linger_s);
    }
    if (finished_at >= 0 && now - finished_at >= o.linger_s) break;
  }
  if (auvmap::process::StopRequested()) {
    spdlog::info("stopping on signal {}", auvmap::process::StopSignal().load());
    if (finished_at < 0) state = "left";  // before the mission's end: the others take over
  }
  // The last word: status and digest (best effort, so a few times), then
  // the reliable writers' acknowledgements.
  for (int i = 0; i < 5; ++i) {
    publish_status(wall(), true);
    gossip.DigestNow(core.history().step(), core.map().Checksum(), core.log());
    std::this_thread::sleep_for(std::chrono::milliseconds(40));
  }
  gossip.Flush(2.0);
  const auto& c = core.counters();
  for (const auto& line : auvmap::dds::LinkFigures(participant, gossip, comms)) spdlog::info("{}", line);
  spdlog::info(
      "agent {} finished: held {} measurements (own {}, peers {}), map checksum {:016x} at step {}; published {}, "
      "rejected {}, duplicates {}, conflicts {}, repair requests {}, repair answers {}, replays {}, planner fallbacks {}",
      o.id, core.log().size(), c.own, c.peer, core.map().Checksum(), core.history().step(), published, rejected,
      c.duplicates, c.conflicts, gossip.anti_entropy().requests_sent(), gossip.anti_entropy().measurements_answered(), core.history().replays(),
      fallbacks);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"auvmap-agent: one vehicle's mapping agent over DDS"};
  app.set_version_flag("--version", std::string(AUVMAP_VERSION));
  Options o;
  auvmap::process::AddMissionOptions(app, o);
  auvmap::process::AddLinkOptions(app, o);
  app.add_option("--id", o.id, "this vehicle's id in the scenario")->required();
  app.add_option("--planner", o.planner, "nmpc | lawnmower (default: the scenario's planner.kind)");
  app.add_option("--time-budget-ms", o.time_budget_ms, "nmpc: wall time per solve");
  app.add_option("--journal", o.journal, "journal file (default: auvmap-agent-<id>.db here)");
  app.add_option("--vehicles-dir", o.vehicles_dir, "directory of the vehicle files (default: <scenario dir>/../vehicles)");
  app.add_option("--linger-s", o.linger_s, "seconds of gossip after the mission's last step");
  app.add_option("--lease-s", o.lease_s, "a peer without a plan for this long is not live");
  app.add_option("--gone-s", o.gone_s, "lawnmower: a peer not heard for this long (wall s) has its lanes taken over");
  CLI11_PARSE(app, argc, argv);
  return auvmap::process::Run("auvmap-agent", o.log_level, [&] { return Run(o); });
}
