#include "auvmap/common/map_history.hpp"

#include <algorithm>
#include <cmath>

#include "auvmap/common/demand.hpp"

namespace auvmap {

MapHistory::MapHistory(const Grid3& grid, const FieldMapConfig& config, const FlowField& flow, double dt_s,
                       MapHistoryConfig history)
    : config_(config), dt_(dt_s), hc_(history), map_(grid, config), stepper_(flow, grid, dt_s, map_.config()) {
  AUVMAP_DEMAND(hc_.checkpoint_every >= 1 && hc_.recent >= 2);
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
  if (step_ % spacing_unit() != 0) return;
  checkpoints_[step_] = base_;
  Thin();
}

bool MapHistory::Kept(std::uint64_t c) const {
  if (c == 0) return true;
  const std::uint64_t unit = spacing_unit(), age = step_ - c, band = hc_.recent * unit;
  int level = 0;
  if (age >= band) {
    level = 1;
    while (level < 62 && age / band >= (std::uint64_t{1} << level)) ++level;  // floor(log2(age / band)) + 1
  }
  return level < 62 && c % (unit << level) == 0;
}

void MapHistory::Thin() {
  for (;;) {
    for (auto it = checkpoints_.begin(); it != checkpoints_.end();) it = Kept(it->first) ? std::next(it) : checkpoints_.erase(it);
    if (checkpoints_.size() <= 1 || checkpoint_bytes() <= hc_.max_bytes || widened_ >= 40) return;
    ++widened_;
  }
}

std::vector<std::uint64_t> MapHistory::checkpoint_steps() const {
  std::vector<std::uint64_t> out;
  for (const auto& [step, state] : checkpoints_) out.push_back(step);
  return out;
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
    map_.SaveState(base_);
    if (const auto kept = checkpoints_.find(k); kept != checkpoints_.end()) kept->second = base_;
    ApplyBatch(k);
  }
  ++replays_;
  return c->first;
}

HistoryResult MapHistory::Add(const PointMeasurement& m) {
  HistoryResult r;
  const std::uint64_t k = r.step = StepOf(m.t_s);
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
    if (k < step_) r.kind = HistoryAdd::kReplayed;
    return r;
  }
  if (k == step_) {
    map_.RestoreState(base_);
    ApplyBatch(k);
    return r;
  }
  r.replayed_steps = step_ - Rebuild(k);
  r.kind = HistoryAdd::kReplayed;
  return r;
}

HistoryResult MapHistory::Replace(const PointMeasurement& old, const PointMeasurement& m) {
  HistoryResult r;
  const auto same = [&](const PointMeasurement& x) { return x.origin == old.origin && x.seq == old.seq; };
  const std::uint64_t k_old = StepOf(old.t_s);
  auto bucket = steps_.find(k_old);
  AUVMAP_DEMAND(bucket != steps_.end());
  auto at = std::find_if(bucket->second.begin(), bucket->second.end(), same);
  AUVMAP_DEMAND(at != bucket->second.end());
  bucket->second.erase(at);
  const std::uint64_t k_new = r.step = StepOf(m.t_s);
  std::vector<PointMeasurement>& into = steps_[k_new];
  into.insert(std::upper_bound(into.begin(), into.end(), m, CanonicalBefore), m);
  return Refresh(std::min(k_old, k_new), r);
}

HistoryResult MapHistory::Remove(const PointMeasurement& m) {
  HistoryResult r;
  const std::uint64_t k = r.step = StepOf(m.t_s);
  auto bucket = steps_.find(k);
  AUVMAP_DEMAND(bucket != steps_.end());
  auto at = std::find_if(bucket->second.begin(), bucket->second.end(),
                         [&](const PointMeasurement& x) { return x.origin == m.origin && x.seq == m.seq; });
  AUVMAP_DEMAND(at != bucket->second.end());
  bucket->second.erase(at);
  return Refresh(k, r);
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
  map_.SaveState(base_);
  SaveCheckpoint();
  ApplyBatch(step_);
}

}  // namespace auvmap
