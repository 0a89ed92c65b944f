#include "auvmap/fieldserver/field_server_core.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/format.hpp"

namespace auvmap::fieldserver {
namespace {

using nlohmann::json;

std::string Hex(std::uint64_t v) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

// A column of the metrics series ([[t, value], ...], rows without a value
// left out) and its last value; `field` is a double or an optional one.
template <typename Field>
json Series(const std::vector<MapMetrics>& rows, Field MapMetrics::*field) {
  json out = json::array();
  for (const auto& r : rows)
    if (const std::optional<double> v = r.*field) out.push_back({r.t_s, *v});
  return out;
}

template <typename Field>
json FinalOf(const std::vector<MapMetrics>& rows, Field MapMetrics::*field) {
  for (auto it = rows.rbegin(); it != rows.rend(); ++it)
    if (const std::optional<double> v = (*it).*field) return *v;
  return nullptr;
}

// Per agent: what it took, knew, rejected, its checksum and its solves.
json AgentsDocument(const std::map<std::uint16_t, AgentRow>& agents, std::uint64_t& taken_total) {
  json per_taken = json::object(), per_known = json::object(), sums = json::object(), solve = json::object(),
       rejects = json::object(), steps = json::object();
  double p99 = 0.0, max = 0.0;
  std::vector<double> medians;
  taken_total = 0;
  for (const auto& [id, a] : agents) {
    const std::string key = std::to_string(id);
    per_taken[key] = a.own;
    per_known[key] = a.own + a.peer;
    taken_total += a.own;
    rejects[key] = a.rejected;
    if (a.has_checksum) {
      sums[key] = Hex(a.checksum);
      steps[key] = a.checksum_step;
    }
    if (a.solves > 0) {
      solve[key] = {{"solves", a.solves}, {"median", a.solve_ms_median}, {"p99", a.solve_ms_p99}, {"max", a.solve_ms_max}};
      medians.push_back(a.solve_ms_median);
      p99 = std::max(p99, a.solve_ms_p99);
      max = std::max(max, a.solve_ms_max);
    }
  }
  std::sort(medians.begin(), medians.end());
  const double median_of_medians = medians.empty() ? 0.0 : medians[medians.size() / 2];
  return {{"taken", per_taken},
          {"known", per_known},
          {"checksums", sums},
          {"checksum_steps", steps},
          {"rejects", rejects},
          {"solve", {{"median", median_of_medians}, {"p99", p99}, {"max", max}, {"per_agent", solve}}}};
}

}  // namespace

void FieldServerConfig::ValidateOrThrow() const {
  if (lag_steps < 0 || lag_steps > 1000)
    throw InputError("--lag-steps = " + std::to_string(lag_steps) + ": must be in [0, 1000]");
  if (!(snapshot_interval_s >= 0.0) || std::isinf(snapshot_interval_s))
    throw InputError("--snapshot-interval-s = " + internal::FormatNumber(snapshot_interval_s) +
                     ": must be finite and >= 0");
  MetricsConfig mc;
  mc.coverage_factor = coverage_factor;
  mc.ValidateOrThrow();
  if (!(agreement_window_s > 0.0) || std::isinf(agreement_window_s))
    throw InputError("agreement_window_s = " + internal::FormatNumber(agreement_window_s) + ": must be finite and > 0");
  if (snapshot_wait_steps < 0 || snapshot_wait_steps > 100000)
    throw InputError("snapshot_wait_steps = " + std::to_string(snapshot_wait_steps) + ": must be in [0, 100000]");
}

const std::array<std::vector<float>, 3>& CellVelocities::At(double t_s) {
  if (!uvw_[0].empty() && flow_.IsTimeInvariant()) return uvw_;
  for (auto& v : uvw_) v.resize(grid_.size());
  for (std::size_t i = 0; i < grid_.size(); ++i) {
    const Vector3 u = flow_.Velocity(grid_.CellCenter(i), t_s);
    for (int a = 0; a < 3; ++a) uvw_[static_cast<std::size_t>(a)][i] = static_cast<float>(u[a]);
  }
  return uvw_;
}

FieldServerCore::FieldServerCore(const Scenario& s, const FlowField& flow, FieldServerConfig config)
    : s_(s),
      c_((config.ValidateOrThrow(), config)),
      knowledge_(s, static_cast<std::uint16_t>(kFieldServerId), flow),
      last_step_(static_cast<std::uint64_t>(std::llround(s.duration_s / s.time_step_s))) {
  mc_.r_ref = s.sensor.noise_variance;
  mc_.coverage_factor = c_.coverage_factor;
  mc_.ValidateOrThrow();
  double every_s = c_.snapshot_interval_s > 0.0 ? c_.snapshot_interval_s : s.simulator.truth_snapshot_interval_s;
  if (!(every_s > 0.0)) every_s = 10.0;
  every_ = static_cast<std::uint64_t>(std::max(1.0, std::round(every_s / s.time_step_s)));
  if (s.simulator.truth_snapshot_interval_s > 0.0)
    truth_every_ = static_cast<std::uint64_t>(std::max(1.0, std::round(s.simulator.truth_snapshot_interval_s / s.time_step_s)));
  weights_.alpha_info = s.planner.alpha_info;
  weights_.alpha_coll = s.planner.alpha_coll;
  weights_.alpha_comms = s.planner.alpha_comms;
  if (s.comms.enabled && s.comms.modem.enabled && s.comms.has_shore)
    link_.emplace(static_cast<std::uint16_t>(kFieldServerId), acoustic::LinkConfigFor(s));
}

void FieldServerCore::SetBatchVerifier(acoustic::BatchVerifier v) {
  if (link_) link_->SetVerifier(std::move(v));
}

void FieldServerCore::TakeAcoustic(const std::vector<std::pair<double, std::vector<std::uint8_t>>>& heard) {
  if (!link_) return;
  knowledge_.Defer();
  for (const auto& [t_s, frame] : heard) {
    const acoustic::LinkArrivals a = link_->Receive(frame, t_s);
    for (const std::string& why : a.rejects) Reject(why);
    for (const PointMeasurement& m : a.measurements) {
      const AcceptResult r = knowledge_.Accept(m);  // held quantised: the live map, not the store
      if (r.kind == Accepted::kRejected || r.kind == Accepted::kConflict) Reject(r.message);
    }
  }
  knowledge_.Settle();
}

void FieldServerCore::Restore(const std::vector<PointMeasurement>& measurements, std::vector<MapMetrics> series,
                              std::map<std::uint16_t, AgentRow> agents) {
  knowledge_.Restore(measurements);
  series_ = std::move(series);
  agents_ = std::move(agents);
  done_through_ = series_.empty() ? 0 : series_.back().step;
  step0_done_ = !series_.empty();
}

void FieldServerCore::TakeClock(const std::vector<std::uint64_t>& steps) {
  for (std::uint64_t k : steps) clock_step_ = std::max(clock_step_, static_cast<long long>(k));
}

std::vector<PointMeasurement> FieldServerCore::TakeMeasurements(
    const std::vector<PointMeasurement>& live, const std::vector<std::vector<PointMeasurement>>& batches) {
  std::vector<PointMeasurement> fresh;
  auto accept = [&](const PointMeasurement& m) {
    const AcceptResult r = knowledge_.Accept(m);
    if (Durable(r, m)) fresh.push_back(m);  // exact ones only: the acoustic gateway's wait
    if (r.kind == Accepted::kRejected || r.kind == Accepted::kConflict) Reject(r.message);
  };
  knowledge_.Defer();  // one replay of the map for all the late ones
  for (const auto& m : live) accept(m);
  for (const auto& batch : batches)
    for (const auto& m : batch) accept(m);
  knowledge_.Settle();
  return fresh;
}

void FieldServerCore::TakeDigest(std::uint16_t agent, std::uint64_t step, std::uint64_t checksum,
                                 std::vector<OriginSeq> progress, double now_s) {
  for (const OriginSeq& own : progress)
    if (own.origin == agent && step >= knowledge_.history().step()) own_through_[agent].emplace(step, own.seq);
  heard_[agent] = Heard{std::move(progress), now_s, step};
  AgentRow& a = agents_[agent];
  a.agent = agent;
  a.has_checksum = true;
  a.checksum_step = step;
  a.checksum = checksum;
}

const AgentRow& FieldServerCore::TakeStatus(const AgentRow& status) {
  AgentRow& a = agents_[status.agent];
  const AgentRow kept = a;
  a = status;
  a.has_checksum = kept.has_checksum;
  a.checksum_step = kept.checksum_step;
  a.checksum = kept.checksum;
  return a;
}

void FieldServerCore::TakeTruth(std::uint64_t step, std::uint32_t nx, std::uint32_t ny, std::uint32_t nz,
                                std::vector<float> values) {
  if (nx != static_cast<std::uint32_t>(grid().nx()) || ny != static_cast<std::uint32_t>(grid().ny()) ||
      nz != static_cast<std::uint32_t>(grid().nz()) || values.size() != grid().size()) {
    Reject("truth[step " + std::to_string(step) + "]: " + std::to_string(nx) + "x" + std::to_string(ny) + "x" +
           std::to_string(nz) + " with " + std::to_string(values.size()) + " values: must match the map grid " +
           std::to_string(grid().nx()) + "x" + std::to_string(grid().ny()) + "x" + std::to_string(grid().nz()));
    return;
  }
  if (step >= latest_truth_step_ || latest_truth_.empty()) {
    latest_truth_ = values;
    latest_truth_step_ = step;
  }
  truths_[step] = std::move(values);
}

bool FieldServerCore::OfferWeights(const mission::MissionWeights& w) {
  if (w.revision <= weights_.revision) return false;
  if (auto why = mission::CheckWeights(w)) {
    Reject(*why);
    return false;
  }
  weights_ = w;
  return true;
}

std::vector<std::string> FieldServerCore::Withdraw(const WithdrawalList& list) { return ApplyWithdrawals(knowledge_, list); }

void FieldServerCore::Reject(const std::string& why) {
  ++rejected_;
  rejects_.push_back(why);
}

std::vector<std::string> FieldServerCore::DrainRejects() {
  std::vector<std::string> out;
  out.swap(rejects_);
  return out;
}

void FieldServerCore::Evaluate(std::uint64_t k, EvaluationSink& sink) {
  auto it = truths_.find(k);
  const std::vector<float>* truth = it == truths_.end() ? nullptr : &it->second;
  const MapMetrics m = fieldserver::Evaluate(knowledge_.map(), mc_, k, knowledge_.history().t(), truth);
  if (!series_.empty() && series_.back().step == k)
    series_.back() = m;
  else
    series_.push_back(m);
  sink.OnEvaluated(m, knowledge_.map(), truth);
}

bool FieldServerCore::Awaits(std::uint64_t k, bool finishing) const {
  if (finishing || clock_step_ >= static_cast<long long>(k) + c_.snapshot_wait_steps) return false;
  return AwaitsTruth(k) || AwaitsMeasurements(k);
}

bool FieldServerCore::AwaitsTruth(std::uint64_t k) const {
  return truth_every_ > 0 && k % truth_every_ == 0 && truths_.count(k) == 0;
}

bool FieldServerCore::AwaitsMeasurements(std::uint64_t k) const {
  // At the mission's start an agent of the fleet not heard yet may only be
  // still in discovery: its measurements are awaited too (a fast lockstep
  // mission's first snapshots were otherwise scored without them).
  if (clock_step_ < c_.snapshot_wait_steps)
    for (const VehicleConfig& v : s_.vehicles)
      if (heard_.count(static_cast<std::uint16_t>(v.id)) == 0) return true;
  for (const auto& [agent, h] : heard_) {
    if (static_cast<long long>(h.step) + c_.snapshot_wait_steps < clock_step_) continue;  // fell silent
    // Its digests hold none of its own yet: at the start its first
    // measurements may be on the way, so they are awaited (within the
    // wait); later an agent that measures nothing holds nothing back.
    const auto reported = own_through_.find(agent);
    if (reported == own_through_.end()) {
      if (clock_step_ < c_.snapshot_wait_steps) return true;
      continue;
    }
    const auto at = reported->second.lower_bound(k);
    if (at == reported->second.end() || knowledge_.log().Contiguous(agent) < at->second) return true;
  }
  return false;
}

void FieldServerCore::AdvanceTo(std::uint64_t target, EvaluationSink& sink, bool finishing) {
  if (!step0_done_) {  // step 0 is always evaluated, as a held step
    knowledge_.AdvanceTo(0);
    step0_done_ = held_ = true;
  }
  if (held_) {
    if (Awaits(knowledge_.history().step(), finishing)) return;
    Evaluate(knowledge_.history().step(), sink);
    held_ = false;
  }
  while (knowledge_.history().step() < target) {
    const std::uint64_t k = knowledge_.history().step() + 1;
    knowledge_.AdvanceTo(k);
    if (k > done_through_ && (k % every_ == 0 || k == last_step_)) {
      held_ = Awaits(k, finishing);
      if (held_) break;
      Evaluate(k, sink);
    }
  }
  const std::uint64_t at = knowledge_.history().step();
  truths_.erase(truths_.begin(), truths_.lower_bound(at));
  for (auto& [agent, by_step] : own_through_) by_step.erase(by_step.begin(), by_step.lower_bound(at));
}

void FieldServerCore::Advance(EvaluationSink& sink) {
  if (clock_step_ >= c_.lag_steps) AdvanceTo(static_cast<std::uint64_t>(clock_step_ - c_.lag_steps), sink);
}

void FieldServerCore::Finish(EvaluationSink& sink) {
  if (clock_step_ < 0) return;
  AdvanceTo(static_cast<std::uint64_t>(clock_step_), sink, true);
  const std::uint64_t k = knowledge_.history().step();
  if (k > done_through_ || truths_.count(k)) Evaluate(k, sink);
}

nlohmann::json FieldServerCore::Progress(double now_s, const std::optional<std::string>& http_url) const {
  std::vector<std::vector<OriginSeq>> participants;
  for (const auto& [id, h] : heard_)
    if (now_s - h.now_s <= c_.agreement_window_s) participants.push_back(h.progress);
  const double t_now = clock_step_ >= 0 ? static_cast<double>(clock_step_) * s_.time_step_s : 0.0;
  return {{"step", knowledge_.history().step()},
          {"t_s", knowledge_.history().t()},
          {"clock_step", clock_step_},
          {"duration_s", s_.duration_s},
          {"information_share", series_.empty() ? 0.0 : series_.back().information_share},
          {"measurements", knowledge_.log().size()},
          {"agents", agents_.size()},
          {"agents_heard", participants.size()},
          {"agreed_through_s", AgreedThrough(knowledge_.log(), participants, t_now)},
          {"http_url", http_url ? json(*http_url) : json(nullptr)}};
}

nlohmann::json FieldServerCore::MetricsDocument(int dds_domain, std::uint64_t stored) const {
  std::uint64_t taken_total = 0;
  json a = AgentsDocument(agents_, taken_total);
  a["checksums"]["fieldserver"] = Hex(knowledge_.map().Checksum());
  a["checksum_steps"]["fieldserver"] = knowledge_.history().step();
  a["rejects"]["fieldserver"] = rejected_;
  const double best = static_cast<double>(knowledge_.map().WaterCells()) / mc_.r_ref;
  const auto time90 = TimeToShare(series_, 0.9);
  const double prior_b = knowledge_.map().config().prior_variance;
  auto removed_by = [&](double share) {
    const auto t = TimeToVarianceRemoved(series_, prior_b, share);
    return t ? json(*t) : json(nullptr);
  };
  return {
      {"scenario", s_.name},
      {"dds_domain", dds_domain},
      {"sim_time_s", knowledge_.history().t()},
      {"information",
       {{"series", Series(series_, &MapMetrics::information)},
        {"final", FinalOf(series_, &MapMetrics::information)},
        {"best_attainable", best},
        {"share_series", Series(series_, &MapMetrics::information_share)},
        {"final_share", FinalOf(series_, &MapMetrics::information_share)}}},
      {"time_to_90pct_s", time90 ? json(*time90) : json(nullptr)},
      {"rmse", {{"series", Series(series_, &MapMetrics::rmse)}, {"final", FinalOf(series_, &MapMetrics::rmse)}}},
      {"consistency",
       {{"series", Series(series_, &MapMetrics::consistency)}, {"final", FinalOf(series_, &MapMetrics::consistency)}}},
      {"mean_variance", {{"series", Series(series_, &MapMetrics::mean_variance)}, {"prior", prior_b}}},
      {"variance_removed",
       {{"final_share", series_.empty() ? json(nullptr) : json(1.0 - series_.back().mean_variance / prior_b)},
        {"time_to_50pct_s", removed_by(0.5)},
        {"time_to_80pct_s", removed_by(0.8)},
        {"time_to_90pct_s", removed_by(0.9)}}},
      {"coverage", {{"series", Series(series_, &MapMetrics::coverage)}, {"factor", mc_.coverage_factor}}},
      {"coverage_final", FinalOf(series_, &MapMetrics::coverage)},
      {"measurements",
       {{"taken_total", taken_total}, {"per_agent_taken", a["taken"]}, {"per_agent_known", a["known"]}, {"fieldserver", stored}}},
      {"map_checksums", a["checksums"]},
      {"map_checksum_steps", a["checksum_steps"]},
      {"planner_solve_ms", a["solve"]},
      {"rejects", a["rejects"]},
  };
}

}  // namespace auvmap::fieldserver
