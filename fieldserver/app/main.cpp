// auvmap-fieldserver: the fleet's record as a DDS participant. Wiring only:
// what it decides is FieldServerCore's (fieldserver/core), what crosses
// DDS is FieldServerPort's (fieldserver/dds), the files are the store's
// (the SQLite store and record, map.nc, progress.json, metrics.json), the
// page is the live view's. A restarted field server continues from its
// store. Configuration errors exit with status 2 before any DDS entity
// exists; SIGINT and SIGTERM stop it cleanly, results written.
#include <chrono>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "auvmap/common/config_files.hpp"
#include "auvmap/common/atomic_file.hpp"
#include "auvmap/common/journal.hpp"
#include "auvmap/common/process.hpp"
#include "auvmap/common/security_files.hpp"
#include "auvmap/common/signing.hpp"
#include "auvmap/fieldserver/dds/field_port.hpp"
#include "auvmap/fieldserver/field_server_core.hpp"
#include "auvmap/fieldserver/live_feed.hpp"
#include "auvmap/fieldserver/map_archive.hpp"
#include "auvmap/fieldserver/record.hpp"

namespace {

using namespace auvmap;
using namespace auvmap::fieldserver;
using nlohmann::json;

struct Options : process::MissionOptions, process::LinkOptions {
  std::string out = ".", store;
  std::string http = "127.0.0.1:0";
  HttpFiles http_files;
  FieldServerConfig core;
};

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
  if (!WriteFileAtomically(path, text, &why)) throw std::runtime_error(why);
}

/// The store's mission: a new store is stamped with this one; a store of
/// another mission is refused.
void StampOrCheck(Journal& store, const Scenario& s, const std::string& path) {
  if (store.Meta("scenario").empty()) {
    store.SetMeta("scenario", s.name);
    store.SetMeta("started_utc", UtcNow());
    store.SetMeta("vehicles", std::to_string(s.vehicles.size()));
    store.SetMeta("duration_s", std::to_string(s.duration_s));
    store.SetMeta("time_step_s", std::to_string(s.time_step_s));
    store.SetMeta("seed", std::to_string(s.seed));
  } else if (store.Meta("scenario") != s.name) {
    throw InputError("store " + path + ": holds mission '" + store.Meta("scenario") + "', not '" + s.name +
                     "': use another --out or --store");
  }
}

ArchiveInfo InfoFor(const Scenario& s, const Journal& store) {
  ArchiveInfo info;
  info.title = s.name;
  info.units = s.field.units;
  info.variable = s.field.units == "degC" ? "sea water temperature" : "the mapped variable";
  info.standard_name = StandardNameFor(s.field.units);
  info.start_utc = store.Meta("started_utc");
  info.with_truth = s.simulator.truth_snapshot_interval_s > 0.0;
  info.geodetic_origin = s.geodetic_origin;
  return info;
}

/// The last weights published, kept in the store's metadata (so a
/// restarted field server numbers on), else the scenario's.
void RestoreWeights(FieldServerCore& core, const Journal& store, const std::string& path) {
  const std::string kept = store.Meta("weights");
  if (kept.empty()) return;
  const json j = json::parse(kept, nullptr, false);
  mission::MissionWeights base = core.weights();
  base.revision = j.is_object() ? j.value("revision", std::uint64_t{1}) - 1 : 0;
  const WeightsParse p = WeightsFromJson(j.is_object() ? j : json::object(), base);
  if (p.weights)
    core.AdoptWeights(*p.weights);
  else
    spdlog::warn("store {}: the kept weights are not usable ({}): the scenario's apply", path, p.error);
}

/// Each evaluated step into the record's series and map.nc, with the flow.
class Results : public EvaluationSink {
 public:
  Results(MissionRecord& record, MapArchive& archive, CellVelocities& flow)
      : record_(record), archive_(archive), flow_(flow) {}
  void OnEvaluated(const MapMetrics& m, const FieldMap& map, const std::vector<float>* truth) override {
    record_.PutMetrics(m);
    archive_.Write(m.t_s, map, truth, &flow_.At(m.t_s));
  }

 private:
  MissionRecord& record_;
  MapArchive& archive_;
  CellVelocities& flow_;
};

/// What one pass took, carried to the store, the record and the view.
void Keep(const fieldserver::dds::Taken& t, const FieldServerCore& core, Journal& store, MissionRecord& record, ViewModel& view,
          LiveFeed* live, double now) {
  if (!t.fresh.empty()) store.Append(t.fresh, core.clock_t_s());  // one transaction, received at the clock's time
  for (const auto& m : t.fresh) view.OnMeasurement(m, now);
  record.PutPlans(t.plans);
  for (const auto& p : t.plans) view.OnPlan(p, now);
  for (const auto& a : t.statuses) view.OnStatus(a, now);
  if (t.weights_adopted) {
    store.SetMeta("weights", WeightsToJson(core.weights()).dump());
    if (live) live->SetWeights(core.weights());
  }
  for (const auto& list : t.withdrawals) {
    record.PutWithdrawals(list, UtcNow());
    store.SetMeta(kWithdrawalsMeta, FormatWithdrawals(list));
  }
}

/// The operator's withdrawals from the page: honoured, marked in the
/// store, published to the fleet.
void TakeOperatorWithdrawals(LiveFeed& live, FieldServerCore& core, fieldserver::dds::FieldServerPort& port,
                             Journal& store, MissionRecord& record) {
  for (const auto& w : live.TakeWithdrawals()) {
    const auto offer = port.PublishWithdrawals(core, w.signed_list, w.crl);
    if (!offer.error.empty()) spdlog::warn("operator withdrawals: {}", offer.error);
    if (!offer.list) continue;
    record.PutWithdrawals(*offer.list, UtcNow());
    store.SetMeta(kWithdrawalsMeta, FormatWithdrawals(*offer.list));
    spdlog::warn("operator withdrawals revision {} published: {} identities withdrawn", offer.list->revision,
                 offer.list->entries.size());
  }
}

/// The operator's weights from the page: published to the fleet, adopted.
void TakeOperatorWeights(LiveFeed& live, FieldServerCore& core, fieldserver::dds::FieldServerPort& port, Journal& store) {
  for (const auto& w : live.TakeWeights()) {
    port.PublishWeights(w);
    core.AdoptWeights(w);
    store.SetMeta("weights", WeightsToJson(w).dump());
    spdlog::info("operator weights revision {} published: alpha_info {}, alpha_coll {}, alpha_zone {}, {} zones, "
                 "alpha_comms {}",
                 w.revision, w.alpha_info, w.alpha_coll, w.alpha_zone, w.zones.size(), w.alpha_comms);
  }
}

// A restart: the store's measurements, metrics rows and agent rows into
// the core; returns the measurements (for the live view).
std::vector<PointMeasurement> RestoreFromStore(FieldServerCore& core, Journal& store, MissionRecord& record,
                                               const std::string& store_path) {
  JournalLoad restored = store.Load();
  core.Restore(restored.measurements, record.Metrics(), record.Agents());
  if (restored.skipped > 0) spdlog::warn("store {}: {} damaged rows skipped", store_path, restored.skipped);
  if (!restored.measurements.empty() || !core.series().empty())
    spdlog::info("store {}: continuing with {} measurements and {} metrics rows", store_path,
                 restored.measurements.size(), core.series().size());
  return std::move(restored.measurements);
}

void LogFinish(const FieldServerCore& core, const Journal& store, const fieldserver::dds::FieldServerPort& port) {
  const Knowledge& k = core.knowledge();
  if (const acoustic::AcousticLink* link = core.acoustic()) {
    const acoustic::LinkCounters& l = link->counters();
    spdlog::info("acoustic gateway: frames received {}, refused {}; measurements held quantised {}, replaced by the "
                 "exact ones {}; batches dropped for their signature {}",
                 l.frames_received, l.frames_rejected, k.counters().quantised, k.counters().upgraded, l.batches_forged);
  }
  spdlog::info("fieldserver finished: {} measurements stored, map checksum {:016x} at step {}, information share {:.3f}, "
               "{} metrics rows, {} rejected, repair requests {}, repair answers {}",
               store.Count(), k.map().Checksum(), k.history().step(),
               core.series().empty() ? 0.0 : core.series().back().information_share, core.series().size(),
               core.rejected(), port.repair_requests(), port.repair_answers());
}

int Run(const Options& o) {
  const Scenario s = o.LoadScenario();
  process::CheckDomain(o.domain);
  auvmap::dds::ParseTransport(o.transport);
  o.core.ValidateOrThrow();
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (!std::filesystem::is_directory(o.out)) throw InputError("--out = " + o.out + ": cannot be made a directory");
  const std::string store_path = o.store.empty() ? o.out + "/measurements.sqlite" : o.store;
  const std::optional<HttpOptions> http = ParseHttp(o.http, o.http_files);

  Journal store(store_path);
  if (s.geodetic_origin) store.SetGeodeticOrigin(*s.geodetic_origin);  // rows carry lat and lon
  MissionRecord record(store_path);
  const auto flow = MakeForecastFlow(s);
  FieldServerCore core(s, *flow, o.core);
  const std::vector<PointMeasurement> restored = RestoreFromStore(core, store, record, store_path);
  StampOrCheck(store, s, store_path);
  MapArchive archive(o.out + "/map.nc", s.grid.ToGrid(), InfoFor(s, store));
  RestoreWeights(core, store, store_path);
  ViewModel view(s, core.metrics_config().r_ref);
  for (const auto& m : restored) view.OnMeasurement(m, -1.0);
  CellVelocities velocities(s.grid.ToGrid(), *flow);
  Results results(record, archive, velocities);

  std::unique_ptr<MeasurementVerifier> verifier;  // security on: only signed measurements are stored
  if (!o.security.empty()) verifier = std::make_unique<MeasurementVerifier>(o.security);
  // A restart honours the withdrawals the store holds (they may be newer
  // than the security directory's).
  if (const WithdrawalList stored = record.Withdrawals(); stored.revision > 0) {
    if (verifier) verifier->Withdraw(stored);
    for (const auto& line : core.Withdraw(stored)) spdlog::warn("store {}: {}", store_path, line);
  }
  fieldserver::dds::FieldServerPort port(s, {o.domain, o.transport, o.link_loss, o.comms_gate == "on", o.security}, verifier.get());
  if (verifier)
    core.SetBatchVerifier([&](std::uint16_t origin, const std::vector<std::uint8_t>& in,
                              const std::array<std::uint8_t, 64>& sig) { return verifier->WhyNot(origin, in, sig); });
  if (core.weights().revision > 0) port.PublishWeights(core.weights());  // for agents that join late
  std::unique_ptr<LiveView> page;
  std::unique_ptr<LiveFeed> live;
  if (http) {
    page = std::make_unique<LiveView>(*http, view.Config(), core.weights());
    if (!o.security.empty()) page->AcceptWithdrawals(o.security + "/" + security::kCaFile);
    live = std::make_unique<LiveFeed>(*page, view, velocities);
    spdlog::info("live view: {}", page->url());
  }
  const std::optional<std::string> url = page ? std::optional<std::string>(page->url()) : std::nullopt;
  spdlog::info("auvmap-fieldserver: scenario {}, domain {}, store {}, results in {}, a snapshot every {} steps", s.name,
               o.domain, store_path, o.out, core.snapshot_every_steps());

  const auto wall0 = std::chrono::steady_clock::now();
  auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count(); };
  double next_progress = 0.0, last_progress = 0.0;
  long long progress_step = -1;
  while (!process::StopRequested()) {
    port.Wait();
    const double now = wall();
    Keep(port.Collect(core, now), core, store, record, view, live.get(), now);
    if (live) TakeOperatorWeights(*live, core, port, store);
    if (live) TakeOperatorWithdrawals(*live, core, port, store, record);
    for (const auto& why : core.DrainRejects()) process::LogReject(why);
    core.Advance(results);
    if (live) live->Tick(core, now);
    port.DigestIfDue(core.knowledge(), now);
    // progress.json follows the clock (at most ten times a second): the
    // launcher times its process faults by it; the agent rows every 0.5 s.
    if (now >= next_progress || (core.clock_step() != progress_step && now >= last_progress + 0.1)) {
      if (now >= next_progress) {
        next_progress = now + 0.5;
        for (const auto& [id, a] : core.agents()) record.PutAgent(a);
      }
      last_progress = now;
      progress_step = core.clock_step();
      WriteAtomically(o.out + "/progress.json", core.Progress(now, url).dump() + "\n");
    }
  }
  spdlog::info("stopping on signal {}", process::StopSignal().load());
  port.Flush(1.0);
  core.Finish(results);
  for (const auto& [id, a] : core.agents()) record.PutAgent(a);
  WriteAtomically(o.out + "/progress.json", core.Progress(wall(), url).dump() + "\n");
  WriteAtomically(o.out + "/metrics.json", core.MetricsDocument(o.domain, store.Count()).dump(1) + "\n");
  for (const auto& line : port.Figures()) spdlog::info("{}", line);
  LogFinish(core, store, port);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"auvmap-fieldserver: the fleet's store, global map and metrics over DDS"};
  app.set_version_flag("--version", std::string(AUVMAP_VERSION));
  Options o;
  process::AddMissionOptions(app, o);
  process::AddLinkOptions(app, o);
  app.add_option("--out", o.out, "results directory (map.nc, metrics.json, progress.json)");
  app.add_option("--store", o.store, "SQLite store (default: <out>/measurements.sqlite)");
  app.add_option("--coverage-factor", o.core.coverage_factor, "a cell is covered when its variance <= factor * sensor noise");
  app.add_option("--snapshot-interval-s", o.core.snapshot_interval_s,
                 "metrics and map.nc every this many seconds (default: the truth interval, else 10)");
  app.add_option("--http", o.http,
                 "live web view: HOST:PORT, PORT (on 127.0.0.1) or off; port 0 picks a free one (default 127.0.0.1:0)");
  app.add_option("--http-token-file", o.http_files.token,
                 "the operator's token of the live view (its first line, 16 characters or more); needed beyond localhost");
  app.add_option("--http-viewer-token-file", o.http_files.viewer_token,
                 "a read-only token of the live view beside the operator's");
  app.add_option("--http-cert", o.http_files.cert, "HTTPS: the live view's certificate (PEM; needed beyond localhost)");
  app.add_option("--http-key", o.http_files.key, "HTTPS: the live view's private key (PEM)");
  app.add_option("--lag-steps", o.core.lag_steps, "evaluate step k once the clock is at k + lag (late measurements)");
  CLI11_PARSE(app, argc, argv);
  return process::Run("auvmap-fieldserver", o.log_level, [&] { return Run(o); });
}
