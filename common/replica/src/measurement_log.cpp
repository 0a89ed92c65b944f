#include "auvmap/common/measurement_log.hpp"

#include <algorithm>
#include <cstring>

namespace auvmap {

bool SameMeasurement(const PointMeasurement& a, const PointMeasurement& b) {
  auto same = [](double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; };
  if (a.origin != b.origin || a.seq != b.seq || !same(a.t_s, b.t_s) || !same(a.value, b.value) ||
      !same(a.noise_variance, b.noise_variance))
    return false;
  for (int i = 0; i < 3; ++i)
    if (!same(a.p_W[i], b.p_W[i])) return false;
  for (int i = 0; i < 9; ++i)
    if (!same(a.p_cov.data()[i], b.p_cov.data()[i])) return false;
  return true;
}

LogInsert MeasurementLog::Add(const PointMeasurement& m, PointMeasurement* replaced) {
  if (m.seq == 0) return LogInsert::kBadSeq;
  Origin& o = origins_[m.origin];
  const auto [it, inserted] = o.by_seq.emplace(m.seq, m);
  LogInsert result = LogInsert::kNew;
  if (!inserted) {
    PointMeasurement& held = it->second;
    if (held.quantised && !m.quantised) {
      if (replaced != nullptr) *replaced = held;
      held = m;
      --quantised_;
      result = LogInsert::kUpgraded;
    } else if (held.quantised != m.quantised) {
      return LogInsert::kDuplicate;  // a coarser copy of one held exact
    } else {
      return SameMeasurement(held, m) ? LogInsert::kDuplicate : LogInsert::kConflict;
    }
  } else {
    ++size_;
    if (m.quantised) ++quantised_;
  }
  // Advance the contiguous marks over the run this one may have closed.
  auto next = o.by_seq.find(o.contiguous + 1);
  while (next != o.by_seq.end() && next->first == o.contiguous + 1) {
    ++o.contiguous;
    ++next;
  }
  next = o.by_seq.find(o.contiguous_exact + 1);
  while (next != o.by_seq.end() && next->first == o.contiguous_exact + 1 && !next->second.quantised) {
    ++o.contiguous_exact;
    ++next;
  }
  return result;
}

bool MeasurementLog::Remove(std::uint16_t origin, std::uint64_t seq) {
  const auto o = origins_.find(origin);
  if (o == origins_.end()) return false;
  const auto m = o->second.by_seq.find(seq);
  if (m == o->second.by_seq.end()) return false;
  --size_;
  if (m->second.quantised) --quantised_;
  o->second.by_seq.erase(m);
  o->second.contiguous = std::min(o->second.contiguous, seq - 1);
  o->second.contiguous_exact = std::min(o->second.contiguous_exact, seq - 1);
  return true;
}

bool MeasurementLog::Has(std::uint16_t origin, std::uint64_t seq) const { return Find(origin, seq) != nullptr; }

const PointMeasurement* MeasurementLog::Find(std::uint16_t origin, std::uint64_t seq) const {
  const auto o = origins_.find(origin);
  if (o == origins_.end()) return nullptr;
  const auto m = o->second.by_seq.find(seq);
  return m == o->second.by_seq.end() ? nullptr : &m->second;
}

std::uint64_t MeasurementLog::Contiguous(std::uint16_t origin, Held held) const {
  const auto o = origins_.find(origin);
  if (o == origins_.end()) return 0;
  return held == Held::kAny ? o->second.contiguous : o->second.contiguous_exact;
}

std::uint64_t MeasurementLog::Highest(std::uint16_t origin) const {
  const auto o = origins_.find(origin);
  return o == origins_.end() || o->second.by_seq.empty() ? 0 : o->second.by_seq.rbegin()->first;
}

std::vector<MeasurementLog::OriginHeld> MeasurementLog::HeldByOrigin() const {
  std::vector<OriginHeld> out;
  for (const auto& [origin, o] : origins_) {
    OriginHeld h{origin, o.by_seq.size(), 0};
    for (const auto& [seq, m] : o.by_seq) h.quantised += m.quantised ? 1 : 0;
    out.push_back(h);
  }
  return out;
}

std::vector<OriginSeq> MeasurementLog::Progress(Held held) const {
  std::vector<OriginSeq> out;
  for (const auto& [origin, o] : origins_) {
    const std::uint64_t contiguous = held == Held::kAny ? o.contiguous : o.contiguous_exact;
    std::uint64_t highest = contiguous;
    for (auto it = o.by_seq.rbegin(); it != o.by_seq.rend() && it->first > contiguous; ++it)
      if (Counts(it->second, held)) {
        highest = it->first;
        break;
      }
    out.push_back({origin, contiguous, highest});
  }
  return out;
}

std::vector<SeqSpan> MeasurementLog::Missing(const std::vector<OriginSeq>& peer, std::size_t max_ranges,
                                             std::uint64_t max_count, Held held_as) const {
  std::vector<SeqSpan> out;
  std::uint64_t total = 0;
  for (const OriginSeq& p : peer) {
    const auto o = origins_.find(p.origin);
    std::uint64_t from = o == origins_.end() ? 1 : Contiguous(p.origin, held_as) + 1;
    // Walk the gaps of [from, last] in this log: up to the highest seq the
    // peer holds, past its own gaps, so a relay need not wait until it has
    // filled them (it answers with what it holds).
    const std::uint64_t last = std::max(p.seq, p.highest);
    while (from <= last && out.size() < max_ranges && total < max_count) {
      std::uint64_t to = last;
      if (o != origins_.end()) {
        auto held = o->second.by_seq.lower_bound(from);
        while (held != o->second.by_seq.end() && !Counts(held->second, held_as)) ++held;
        if (held != o->second.by_seq.end() && held->first == from) {
          // Skip the run held from here.
          std::uint64_t s = from;
          auto it = held;
          while (it != o->second.by_seq.end() && it->first == s && Counts(it->second, held_as)) {
            ++s;
            ++it;
          }
          from = s;
          continue;
        }
        if (held != o->second.by_seq.end() && held->first <= last) to = held->first - 1;
      }
      to = std::min(to, from + (max_count - total) - 1);
      out.push_back({p.origin, from, to});
      total += to - from + 1;
      from = to + 1;
    }
  }
  return out;
}

std::vector<PointMeasurement> MeasurementLog::Range(const SeqSpan& span, std::size_t max_count, Held held) const {
  std::vector<PointMeasurement> out;
  const auto o = origins_.find(span.origin);
  if (o == origins_.end()) return out;
  for (auto it = o->second.by_seq.lower_bound(span.first);
       it != o->second.by_seq.end() && it->first <= span.last && out.size() < max_count; ++it)
    if (Counts(it->second, held)) out.push_back(it->second);
  return out;
}

}  // namespace auvmap
