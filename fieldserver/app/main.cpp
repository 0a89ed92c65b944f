// auvmap-fieldserver: the fleet's record as a DDS participant.
//
// It stores every measurement it hears (live, or from repair answers it
// asks for like any peer) in its SQLite store, keeps the global map with
// the same Knowledge and FieldMap code as the agents, answers repair
// requests, records the agents' plans, statuses and map checksums, and
// computes the metrics series (against the truth in simulation) into the
// store, map.nc and, when it stops, metrics.json. A restarted field server
// continues from its store. It serves the live web view (live_view.hpp)
// and publishes the operator's weights and areas drawn there as
// MissionWeights. Configuration errors exit with status 2 before any DDS
// entity exists; SIGINT and SIGTERM stop it cleanly, results written.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "auvmap/common/atomic_file.hpp"
#include "auvmap/common/journal.hpp"
#include "auvmap/common/signing.hpp"
#include "auvmap/common/knowledge.hpp"
#include "auvmap/common/process.hpp"
#include "auvmap/dds/convert.hpp"
#include "auvmap/dds/gossip.hpp"
#include "auvmap/dds/participant.hpp"
#include "auvmap/fieldserver/live_view.hpp"
#include "auvmap/fieldserver/map_archive.hpp"
#include "auvmap/fieldserver/metrics.hpp"
#include "auvmap/fieldserver/record.hpp"

namespace {

struct Options : auvmap::process::MissionOptions, auvmap::process::LinkOptions {
  std::string out = ".", store;
  std::string http = "127.0.0.1:0", http_token_file;
  int lag_steps = 2;
  double coverage_factor = 2.0, snapshot_interval_s = 0.0;
};

using SteadyClock = std::chrono::steady_clock;
using nlohmann::json;

std::string Hex(std::uint64_t v) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

std::string UtcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%d %H:%M:%S", &tm);
  return b;
}

// Writes text to path through a temporary file and a rename, so a reader
// never sees half of it.
void WriteAtomically(const std::string& path, const std::string& text) {
  std::string why;
  if (!auvmap::WriteFileAtomically(path, text, &why)) throw std::runtime_error(why);
}

// A column of the metrics series ([[t, value], ...], rows without a value
// left out) and its last value; `field` is a double or an optional one.
template <typename Field>
json Series(const std::vector<auvmap::fieldserver::MapMetrics>& rows, Field auvmap::fieldserver::MapMetrics::*field) {
  json out = json::array();
  for (const auto& r : rows)
    if (const std::optional<double> v = r.*field) out.push_back({r.t_s, *v});
  return out;
}

template <typename Field>
json FinalOf(const std::vector<auvmap::fieldserver::MapMetrics>& rows, Field auvmap::fieldserver::MapMetrics::*field) {
  for (auto it = rows.rbegin(); it != rows.rend(); ++it)
    if (const std::optional<double> v = (*it).*field) return *v;
  return nullptr;
}

int Run(const Options& o) {
  using namespace auvmap;
  using namespace auvmap::fieldserver;
  const Scenario s = o.LoadScenario();
  auvmap::process::CheckDomain(o.domain);
  const auto transport = auvmap::dds::ParseTransport(o.transport);
  if (o.lag_steps < 0 || o.lag_steps > 1000)
    throw InputError("--lag-steps = " + std::to_string(o.lag_steps) + ": must be in [0, 1000]");
  MetricsConfig mc;
  mc.r_ref = s.sensor.noise_variance;
  mc.coverage_factor = o.coverage_factor;
  mc.ValidateOrThrow();
  double every_s = o.snapshot_interval_s > 0.0 ? o.snapshot_interval_s : s.simulator.truth_snapshot_interval_s;
  if (!(every_s > 0.0)) every_s = 10.0;
  if (!(o.snapshot_interval_s >= 0.0) || std::isinf(o.snapshot_interval_s))
    throw InputError("--snapshot-interval-s = " + std::to_string(o.snapshot_interval_s) + ": must be finite and >= 0");
  const auto every = static_cast<std::uint64_t>(std::max(1.0, std::round(every_s / s.time_step_s)));
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (!std::filesystem::is_directory(o.out)) throw InputError("--out = " + o.out + ": cannot be made a directory");
  const std::string store_path = o.store.empty() ? o.out + "/measurements.sqlite" : o.store;
  const Grid3 grid = s.grid.ToGrid();
  const std::optional<HttpOptions> http = ParseHttp(o.http, o.http_token_file);

  Journal store(store_path);
  MissionRecord record(store_path);
  const auto flow = MakeFlow(s);
  const auto self = static_cast<std::uint16_t>(kFieldServerId);
  Knowledge core(s, self, *flow);
  const JournalLoad restored = store.Load();
  core.Restore(restored.measurements);
  if (restored.skipped > 0) spdlog::warn("store {}: {} damaged rows skipped", store_path, restored.skipped);
  std::vector<MapMetrics> series = record.Metrics();
  std::map<std::uint16_t, AgentRow> agents = record.Agents();
  if (!restored.measurements.empty() || !series.empty())
    spdlog::info("store {}: continuing with {} measurements and {} metrics rows", store_path,
                 restored.measurements.size(), series.size());
  if (store.Meta("scenario").empty()) {
    store.SetMeta("scenario", s.name);
    store.SetMeta("started_utc", UtcNow());
    store.SetMeta("vehicles", std::to_string(s.vehicles.size()));
    store.SetMeta("duration_s", std::to_string(s.duration_s));
    store.SetMeta("time_step_s", std::to_string(s.time_step_s));
    store.SetMeta("seed", std::to_string(s.seed));
  } else if (store.Meta("scenario") != s.name) {
    throw InputError("store " + store_path + ": holds mission '" + store.Meta("scenario") + "', not '" + s.name +
                     "': use another --out or --store");
  }
  ArchiveInfo info;
  info.title = s.name;
  info.units = s.field.units;
  info.variable = s.field.units == "degC" ? "sea water temperature" : "the mapped variable";
  info.standard_name = StandardNameFor(s.field.units);
  info.start_utc = store.Meta("started_utc");
  info.with_truth = s.simulator.truth_snapshot_interval_s > 0.0;
  MapArchive archive(o.out + "/map.nc", grid, info);

  // The operator's weights: the scenario's, or the last ones published
  // (kept in the store's metadata, so a restarted field server numbers on).
  mission::MissionWeights weights;
  weights.alpha_info = s.planner.alpha_info;
  weights.alpha_coll = s.planner.alpha_coll;
  if (const std::string kept = store.Meta("weights"); !kept.empty()) {
    const json j = json::parse(kept, nullptr, false);
    mission::MissionWeights base = weights;
    base.revision = j.is_object() ? j.value("revision", std::uint64_t{1}) - 1 : 0;
    const WeightsParse p = WeightsFromJson(j.is_object() ? j : json::object(), base);
    if (p.weights) weights = *p.weights;
    else spdlog::warn("store {}: the kept weights are not usable ({}): the scenario's apply", store_path, p.error);
  }
  ViewModel view_model(s, mc.r_ref);
  for (const auto& m : restored.measurements) view_model.OnMeasurement(m, -1.0);

  auvmap::dds::Participant participant(o.domain, "auvmap-fieldserver", transport, o.link_loss, s.seed * 65536u + 65535u,
                                       auvmap::dds::Security{o.security, "fieldserver"});
  auto clock_r = participant.MakeReader<::auvmap::Clock>();
  auto plan_r = participant.MakeReader<::auvmap::PlannedPath>();
  auto status_r = participant.MakeReader<::auvmap::AgentStatus>();
  auto truth_r = participant.MakeReader<::auvmap::TruthSnapshot>();
  auvmap::dds::GossipPort gossip(participant, self, auvmap::dds::AntiEntropyFor(s));
  // Security on: only measurements with their origin's signature are stored.
  std::unique_ptr<auvmap::MeasurementVerifier> verifier;
  if (!o.security.empty()) {
    verifier = std::make_unique<auvmap::MeasurementVerifier>(o.security);
    gossip.SetVerifier(verifier.get());
  }
  auvmap::dds::CommsGatePort comms(participant, s, self, o.comms_gate == "on", gossip);
  auto weights_w = participant.MakeWriter<::auvmap::MissionWeights>();
  auto weights_r = participant.MakeReader<::auvmap::MissionWeights>();
  if (weights.revision > 0) weights_w.Write(auvmap::dds::ToIdl(weights));  // for agents that join late
  std::unique_ptr<LiveView> live;
  if (http) {
    live = std::make_unique<LiveView>(*http, view_model.Config(), weights);
    spdlog::info("live view: {}", live->url());
  }
  spdlog::info("auvmap-fieldserver: scenario {}, domain {}, store {}, results in {}, a snapshot every {} steps", s.name,
               o.domain, store_path, o.out, every);

  const auto wall0 = SteadyClock::now();
  auto wall = [&] { return std::chrono::duration<double>(SteadyClock::now() - wall0).count(); };
  std::uint64_t rejected = 0;
  auto reject = [&](const std::string& why) {
    ++rejected;
    auvmap::process::LogReject(why);
  };
  auto parsed_or_reject = [&](auto parsed) {
    if (!parsed.value) reject(parsed.error);
    return parsed.value;
  };
  std::vector<PointMeasurement> fresh;
  auto accept = [&](const PointMeasurement& m) {
    const AcceptResult r = core.Accept(m);
    if (r.kind == Accepted::kNew) {
      fresh.push_back(m);
      view_model.OnMeasurement(m, wall());
    }
    if (r.kind == Accepted::kRejected || r.kind == Accepted::kConflict) reject(r.message);
  };
  const std::uint64_t last_step = static_cast<std::uint64_t>(std::llround(s.duration_s / s.time_step_s));
  std::map<std::uint64_t, std::vector<float>> truths;  // pending, by step
  const std::uint64_t done_through = series.empty() ? 0 : series.back().step;
  bool step0_done = !series.empty();
  long long clock_step = -1;

  // The flow at the cell centres at t, for map.nc and the live view (a
  // steady flow is sampled once).
  std::array<std::vector<float>, 3> velocity;
  auto sample_flow = [&](double t) {
    if (!velocity[0].empty() && flow->IsTimeInvariant()) return;
    for (auto& v : velocity) v.resize(grid.size());
    for (std::size_t i = 0; i < grid.size(); ++i) {
      const Vector3 u = flow->Velocity(grid.CellCenter(i), t);
      for (int a = 0; a < 3; ++a) velocity[static_cast<std::size_t>(a)][i] = static_cast<float>(u[a]);
    }
  };
  // Moves the map step by step to `target`, evaluating every snapshot step
  // on the way (with the truth of that step when it came).
  auto evaluate = [&](std::uint64_t k) {
    auto it = truths.find(k);
    const std::vector<float>* truth = it == truths.end() ? nullptr : &it->second;
    const MapMetrics m = Evaluate(core.map(), mc, k, core.history().t(), truth);
    if (!series.empty() && series.back().step == k)
      series.back() = m;
    else
      series.push_back(m);
    record.PutMetrics(m);
    sample_flow(m.t_s);
    archive.Write(m.t_s, core.map(), truth, &velocity);
  };
  auto advance = [&](std::uint64_t target) {
    if (!step0_done) {
      core.AdvanceTo(0);
      evaluate(0);
      step0_done = true;
    }
    while (core.history().step() < target) {
      const std::uint64_t k = core.history().step() + 1;
      core.AdvanceTo(k);
      if (k > done_through && (k % every == 0 || k == last_step)) evaluate(k);
    }
    truths.erase(truths.begin(), truths.lower_bound(core.history().step()));
  };

  std::vector<::auvmap::Clock> clocks;
  std::vector<::auvmap::PlannedPath> plans;
  std::vector<::auvmap::AgentStatus> statuses;
  std::vector<::auvmap::TruthSnapshot> truth_in;
  std::vector<PlanRow> plan_rows;
  std::vector<::auvmap::MissionWeights> weights_in;
  // The weights now in force, kept in the store for a restart.
  auto adopt = [&](const mission::MissionWeights& w) {
    weights = w;
    store.SetMeta("weights", WeightsToJson(w).dump());
  };
  std::vector<float> latest_truth;
  std::uint64_t latest_truth_step = 0, frame_seq = 0, layers_version = 0;
  std::shared_ptr<const MapLayers> layers;
  double next_frame = 0.0, next_layers = 0.0;
  double next_progress = 0.0, last_progress = 0.0;
  long long progress_step = -1;
  // Each agent's latest digest progress and when it came: the fleet's
  // agreement counts the agents heard from within the last 10 s.
  struct Heard {
    std::vector<OriginSeq> progress;
    double wall = 0.0;
  };
  std::map<std::uint16_t, Heard> progress_of;
  auto write_progress = [&] {
    const double share = series.empty() ? 0.0 : series.back().information_share;
    std::vector<std::vector<OriginSeq>> participants;
    for (const auto& [id, h] : progress_of)
      if (wall() - h.wall <= 10.0) participants.push_back(h.progress);
    const double t_now = clock_step >= 0 ? static_cast<double>(clock_step) * s.time_step_s : 0.0;
    json p = {{"step", core.history().step()},
              {"t_s", core.history().t()},
              {"clock_step", clock_step},
              {"duration_s", s.duration_s},
              {"information_share", share},
              {"measurements", core.log().size()},
              {"agents", agents.size()},
              {"agents_heard", participants.size()},
              {"agreed_through_s", AgreedThrough(core.log(), participants, t_now)},
              {"http_url", live ? json(live->url()) : json(nullptr)}};
    WriteAtomically(o.out + "/progress.json", p.dump() + "\n");
  };
  while (!auvmap::process::StopRequested()) {
    clock_r.Wait(0.02);
    const double now = wall();
    clocks.clear();
    clock_r.TakeAll(clocks);
    for (const auto& c : clocks)
      if (static_cast<long long>(c.step()) > clock_step) clock_step = static_cast<long long>(c.step());
    fresh.clear();
    std::vector<std::string> link_rejects;
    comms.Update(clock_step >= 0 ? static_cast<double>(clock_step) * s.time_step_s : 0.0, link_rejects);
    for (const auto& why : link_rejects) reject(why);
    auvmap::dds::GossipArrivals in = gossip.Take();
    for (const auto& m : in.live) accept(m);
    for (const auto& batch : in.batches)
      for (const auto& m : batch) accept(m);
    if (!fresh.empty()) store.Append(fresh);  // one transaction
    for (const auto& d : gossip.Answer(core.log(), now, in.rejects)) {
      progress_of[d.agent] = {d.progress, now};
      AgentRow& a = agents[d.agent];
      a.agent = d.agent;
      a.has_checksum = true;
      a.checksum_step = d.step;
      a.checksum = d.checksum;
    }
    for (const auto& why : in.rejects) reject(why);
    plans.clear();
    plan_r.TakeAll(plans);
    plan_rows.clear();
    for (const auto& p : plans) {
      if (!gossip.Admit(p.agent_id(), p)) continue;
      if (auto plan = parsed_or_reject(auvmap::dds::FromIdl(p))) {
        plan_rows.push_back(PlanRow{plan->agent, plan->step, plan->t0_s, plan->ts_s, p.planner().to_string(), plan->path});
        view_model.OnPlan(plan_rows.back(), now);
      }
    }
    record.PutPlans(plan_rows);
    statuses.clear();
    status_r.TakeAll(statuses);
    for (const auto& st : statuses) {
      if (!gossip.Admit(st.agent_id(), st)) continue;
      AgentRow& a = agents[st.agent_id()];
      a.agent = st.agent_id();
      a.step = st.step();
      a.t_s = st.t_s();
      a.own = st.measurements_own();
      a.peer = st.measurements_peer();
      a.rejected = st.rejected();
      a.solves = st.solves();
      a.solve_ms_median = st.solve_ms_median();
      a.solve_ms_p99 = st.solve_ms_p99();
      a.solve_ms_max = st.solve_ms_max();
      a.state = st.state().to_string();
      view_model.OnStatus(a, now);
    }
    truth_in.clear();
    truth_r.TakeAll(truth_in);
    for (const auto& t : truth_in) {
      if (t.nx() != static_cast<std::uint32_t>(grid.nx()) || t.ny() != static_cast<std::uint32_t>(grid.ny()) ||
          t.nz() != static_cast<std::uint32_t>(grid.nz()) || t.values().size() != grid.size()) {
        reject("truth[step " + std::to_string(t.step()) + "]: " + std::to_string(t.nx()) + "x" + std::to_string(t.ny()) +
               "x" + std::to_string(t.nz()) + " with " + std::to_string(t.values().size()) +
               " values: must match the map grid " + std::to_string(grid.nx()) + "x" + std::to_string(grid.ny()) + "x" +
               std::to_string(grid.nz()));
        continue;
      }
      truths[t.step()] = t.values();
      if (t.step() >= latest_truth_step || latest_truth.empty()) {
        latest_truth = t.values();
        latest_truth_step = t.step();
      }
    }
    // Weights: the live view's operator, and any other console's.
    weights_in.clear();
    weights_r.TakeAll(weights_in);
    for (const auto& w : weights_in) {
      if (w.revision() <= weights.revision) continue;
      if (auto parsed = parsed_or_reject(auvmap::dds::FromIdl(w))) {
        if (auto why = mission::CheckWeights(*parsed)) {
          reject(*why);
          continue;
        }
        adopt(*parsed);
        if (live) live->SetWeights(weights);
      }
    }
    if (live) {
      for (const auto& w : live->TakeWeights()) {
        weights_w.Write(auvmap::dds::ToIdl(w));
        adopt(w);
        spdlog::info("operator weights revision {} published: alpha_info {}, alpha_coll {}, alpha_zone {}, {} zones",
                     w.revision, w.alpha_info, w.alpha_coll, w.alpha_zone, w.zones.size());
      }
    }
    if (clock_step >= o.lag_steps) advance(static_cast<std::uint64_t>(clock_step - o.lag_steps));
    // The live view: a frame four times a second, a copy of the map's
    // layers when the map moved (at most twice a second).
    if (live && now >= next_frame) {
      next_frame = now + 0.25;
      const std::uint64_t step = core.history().step();
      if ((!layers || layers->step != step) && now >= next_layers) {
        next_layers = now + 0.5;
        if (velocity[0].empty()) sample_flow(core.history().t());  // else the last snapshot's flow
        layers = std::make_shared<const MapLayers>(CopyLayers(core.map(), step, core.history().t(),
                                                              latest_truth.empty() ? nullptr : &latest_truth,
                                                              velocity[0], velocity[1], ++layers_version));
        live->PublishLayers(layers);
      }
      ViewModel::Counts counts;
      counts.step = step;
      counts.clock_step = clock_step;
      counts.t_s = core.history().t();
      counts.measurements = core.log().size();
      counts.rejected = rejected;
      counts.layers_version = layers_version;
      live->PublishFrame(view_model.Frame(++frame_seq, now, counts, series, weights));
    }
    gossip.DigestIfDue(now, core.history().step(), core.map().Checksum(), core.log());
    // progress.json follows the clock (at most ten times a second): the
    // launcher times its process faults by it.
    if (now >= next_progress || (clock_step != progress_step && now >= last_progress + 0.1)) {
      if (now >= next_progress) {
        next_progress = now + 0.5;
        for (const auto& [id, a] : agents) record.PutAgent(a);
      }
      last_progress = now;
      progress_step = clock_step;
      write_progress();
    }
  }
  spdlog::info("stopping on signal {}", auvmap::process::StopSignal().load());
  gossip.Flush(1.0);
  // The final rows with everything held: the map at the clock's step, the
  // last snapshot evaluated again with any late arrivals.
  if (clock_step >= 0) {
    advance(static_cast<std::uint64_t>(clock_step));
    const std::uint64_t k = core.history().step();
    if (k > done_through || truths.count(k)) evaluate(k);
  }
  for (const auto& [id, a] : agents) record.PutAgent(a);
  write_progress();

  // metrics.json: what the launcher folds into summary.json.
  json per_taken = json::object(), per_known = json::object(), sums = json::object(), solve = json::object(),
       rejects = json::object();
  std::uint64_t taken_total = 0;
  double solve_median_of_medians = 0.0, solve_p99 = 0.0, solve_max = 0.0;
  std::vector<double> medians;
  for (const auto& [id, a] : agents) {
    const std::string key = std::to_string(id);
    per_taken[key] = a.own;
    per_known[key] = a.own + a.peer;
    taken_total += a.own;
    rejects[key] = a.rejected;
    if (a.has_checksum) sums[key] = Hex(a.checksum);
    if (a.solves > 0) {
      solve[key] = {{"solves", a.solves}, {"median", a.solve_ms_median}, {"p99", a.solve_ms_p99}, {"max", a.solve_ms_max}};
      medians.push_back(a.solve_ms_median);
      solve_p99 = std::max(solve_p99, a.solve_ms_p99);
      solve_max = std::max(solve_max, a.solve_ms_max);
    }
  }
  if (!medians.empty()) {
    std::sort(medians.begin(), medians.end());
    solve_median_of_medians = medians[medians.size() / 2];
  }
  sums["fieldserver"] = Hex(core.map().Checksum());
  json checksum_steps = json::object();
  for (const auto& [id, a] : agents)
    if (a.has_checksum) checksum_steps[std::to_string(id)] = a.checksum_step;
  checksum_steps["fieldserver"] = core.history().step();
  rejects["fieldserver"] = rejected;
  const double best = static_cast<double>(grid.size()) / mc.r_ref;
  const auto time90 = TimeToShare(series, 0.9);
  const double prior_b = core.map().config().prior_variance;
  auto removed_by = [&](double share) {
    const auto t = TimeToVarianceRemoved(series, prior_b, share);
    return t ? json(*t) : json(nullptr);
  };
  json out = {
      {"scenario", s.name},
      {"dds_domain", o.domain},
      {"sim_time_s", core.history().t()},
      {"information",
       {{"series", Series(series, &MapMetrics::information)},
        {"final", FinalOf(series, &MapMetrics::information)},
        {"best_attainable", best},
        {"share_series", Series(series, &MapMetrics::information_share)},
        {"final_share", FinalOf(series, &MapMetrics::information_share)}}},
      {"time_to_90pct_s", time90 ? json(*time90) : json(nullptr)},
      {"rmse", {{"series", Series(series, &MapMetrics::rmse)},
                {"final", FinalOf(series, &MapMetrics::rmse)}}},
      {"consistency", {{"series", Series(series, &MapMetrics::consistency)},
                       {"final", FinalOf(series, &MapMetrics::consistency)}}},
      {"mean_variance",
       {{"series", Series(series, &MapMetrics::mean_variance)}, {"prior", prior_b}}},
      {"variance_removed",
       {{"final_share", series.empty() ? json(nullptr) : json(1.0 - series.back().mean_variance / prior_b)},
        {"time_to_50pct_s", removed_by(0.5)},
        {"time_to_80pct_s", removed_by(0.8)},
        {"time_to_90pct_s", removed_by(0.9)}}},
      {"coverage", {{"series", Series(series, &MapMetrics::coverage)},
                    {"factor", mc.coverage_factor}}},
      {"coverage_final", FinalOf(series, &MapMetrics::coverage)},
      {"measurements",
       {{"taken_total", taken_total},
        {"per_agent_taken", per_taken},
        {"per_agent_known", per_known},
        {"fieldserver", store.Count()}}},
      {"map_checksums", sums},
      {"map_checksum_steps", checksum_steps},
      {"planner_solve_ms",
       {{"median", solve_median_of_medians}, {"p99", solve_p99}, {"max", solve_max}, {"per_agent", solve}}},
      {"rejects", rejects},
  };
  WriteAtomically(o.out + "/metrics.json", out.dump(1) + "\n");
  for (const auto& line : auvmap::dds::LinkFigures(participant, gossip, comms)) spdlog::info("{}", line);
  spdlog::info("fieldserver finished: {} measurements stored, map checksum {:016x} at step {}, information share {:.3f}, "
               "{} metrics rows, {} rejected",
               store.Count(), core.map().Checksum(), core.history().step(),
               series.empty() ? 0.0 : series.back().information_share, series.size(), rejected);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"auvmap-fieldserver: the fleet's store, global map and metrics over DDS"};
  app.set_version_flag("--version", std::string(AUVMAP_VERSION));
  Options o;
  auvmap::process::AddMissionOptions(app, o);
  auvmap::process::AddLinkOptions(app, o);
  app.add_option("--out", o.out, "results directory (map.nc, metrics.json, progress.json)");
  app.add_option("--store", o.store, "SQLite store (default: <out>/measurements.sqlite)");
  app.add_option("--coverage-factor", o.coverage_factor, "a cell is covered when its variance <= factor * sensor noise");
  app.add_option("--snapshot-interval-s", o.snapshot_interval_s,
                 "metrics and map.nc every this many seconds (default: the truth interval, else 10)");
  app.add_option("--http", o.http,
                 "live web view: HOST:PORT, PORT (on 127.0.0.1) or off; port 0 picks a free one (default 127.0.0.1:0)");
  app.add_option("--http-token-file", o.http_token_file,
                 "access token of the live view (its first line, 16 characters or more); needed beyond localhost");
  app.add_option("--lag-steps", o.lag_steps, "evaluate step k once the clock is at k + lag (late measurements)");
  CLI11_PARSE(app, argc, argv);
  return auvmap::process::Run("auvmap-fieldserver", o.log_level, [&] { return Run(o); });
}
