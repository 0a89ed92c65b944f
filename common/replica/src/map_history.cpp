#include "auvmap/common/map_history.hpp"

#include <algorithm>
#include <cmath>

#include "auvmap/common/demand.hpp"

namespace auvmap {

MapHistory::MapHistory(const Grid3& grid, const FieldMapConfig& config, const FlowField& flow, double dt_s,
                       MapHistoryConfig history)
    : config_(config), dt_(dt_s), hc_(history), map_(grid, config), stepper_(flow, grid, dt_s, map_.config()) {
  AUVMAP_DEMAND(hc_.checkpoint_every >= 1 && hc_.max_checkpoints >= 1);
  map_.SetLand(LandOf(flow, grid));  // where the flow's file has no water, the map has no cells
  base_ = map_.SaveState();
  checkpoints_[0] = base_;
}

std::uint64_t MapHistory::StepOf(double t) const {
  if (!(t > 0.0)) return 0;
  const double k = std::ceil(t / dt_ - 1e-9 / dt_);
  return static_cast<std::uint64_t>(std::max(0.0, k));
}

void MapHistory::Predict(std::uint64_t to_step) {
  stepper_.Advance(map_, static_cast<double>(to_step - 1) * dt_);
}

void MapHistory::ApplyBatch(std::uint64_t k) {
  const auto it = steps_.find(k);
  if (it == steps_.end()) return;
  for (const PointMeasurement& m : it->second) map_.Update(m);
}

void MapHistory::SaveCheckpoint() {
  if (step_ % hc_.checkpoint_every != 0) return;
  checkpoints_[step_] = base_;
  while (checkpoints_.size() > hc_.max_checkpoints) {
    checkpoints_.erase(checkpoints_.begin());
    // Steps before the oldest checkpoint are baked into it.
    const std::uint64_t oldest = checkpoints_.begin()->first;
    steps_.erase(steps_.begin(), steps_.lower_bound(oldest));
  }
}

std::uint64_t MapHistory::Rebuild(std::uint64_t from_step) {
  // The latest checkpoint at or before from_step.
  auto c = checkpoints_.upper_bound(from_step);
  AUVMAP_DEMAND(c != checkpoints_.begin());
  --c;
  std::uint64_t k = c->first;
  map_.RestoreState(c->second);
  base_ = c->second;
  ApplyBatch(k);
  while (k < step_) {
    ++k;
    Predict(k);
    base_ = map_.SaveState();
    if (k % hc_.checkpoint_every == 0 && checkpoints_.count(k)) checkpoints_[k] = base_;
    ApplyBatch(k);
  }
  ++replays_;
  return c->first;
}

std::uint64_t MapHistory::WindowStep(double t_s, HistoryResult& r) {
  const std::uint64_t k = StepOf(t_s), oldest = checkpoints_.begin()->first;
  r.step = std::max(k, oldest);
  if (k < oldest) {
    ++too_old_;
    r.kind = HistoryAdd::kTooOld;
  }
  return r.step;
}

HistoryResult MapHistory::Add(const PointMeasurement& m) {
  HistoryResult r;
  const std::uint64_t k = WindowStep(m.t_s, r);
  std::vector<PointMeasurement>& bucket = steps_[k];
  const auto at = std::upper_bound(bucket.begin(), bucket.end(), m, CanonicalBefore);
  const bool last = at == bucket.end();
  bucket.insert(at, m);
  if (k == step_ && last) {
    map_.Update(m);  // sorts after everything applied this step
    return r;
  }
  return Refresh(k, r);
}

HistoryResult MapHistory::Refresh(std::uint64_t k, HistoryResult r) {
  if (k > step_) {
    r.kind = HistoryAdd::kPending;
    return r;
  }
  if (deferring_) {
    dirty_from_ = dirty_from_ ? std::min(*dirty_from_, k) : k;
    if (k < step_ && r.kind != HistoryAdd::kTooOld) r.kind = HistoryAdd::kReplayed;
    return r;
  }
  if (k == step_) {
    map_.RestoreState(base_);
    ApplyBatch(k);
    return r;
  }
  r.replayed_steps = step_ - Rebuild(k);
  if (r.kind != HistoryAdd::kTooOld) r.kind = HistoryAdd::kReplayed;
  return r;
}

HistoryResult MapHistory::Replace(const PointMeasurement& old, const PointMeasurement& m) {
  HistoryResult r;
  const std::uint64_t oldest = checkpoints_.begin()->first;
  const auto same = [&](const PointMeasurement& x) { return x.origin == old.origin && x.seq == old.seq; };
  // Where Add put it: its step, or the window's first one when it was late.
  const std::uint64_t k_old = std::max(StepOf(old.t_s), oldest);
  auto bucket = steps_.find(k_old);
  auto at = bucket == steps_.end() ? std::vector<PointMeasurement>::iterator{}
                                   : std::find_if(bucket->second.begin(), bucket->second.end(), same);
  if (bucket == steps_.end() || at == bucket->second.end()) {
    ++too_old_;
    r.kind = HistoryAdd::kTooOld;
    r.step = k_old;
    return r;
  }
  bucket->second.erase(at);
  const std::uint64_t k_new = WindowStep(m.t_s, r);
  std::vector<PointMeasurement>& into = steps_[k_new];
  into.insert(std::upper_bound(into.begin(), into.end(), m, CanonicalBefore), m);
  return Refresh(std::min(k_old, k_new), r);
}

void MapHistory::Settle() {
  deferring_ = false;
  if (!dirty_from_) return;
  const std::uint64_t k = *dirty_from_;
  dirty_from_.reset();
  Refresh(k, HistoryResult{});
}

void MapHistory::Advance() {
  Settle();
  ++step_;
  Predict(step_);
  base_ = map_.SaveState();
  SaveCheckpoint();
  ApplyBatch(step_);
}

}  // namespace auvmap
