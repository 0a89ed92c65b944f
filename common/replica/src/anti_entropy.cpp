#include "auvmap/common/anti_entropy.hpp"

#include <algorithm>

namespace auvmap {

void GossipClock::Mission(double t_s, double wall_s) {
  if (mission_ && t_s <= mission_t_) return;
  mission_ = true;
  mission_t_ = t_s;
  mission_wall_ = wall_s;
}

double GossipClock::Now(double wall_s) {
  const double t = mission_ ? mission_t_ + std::max(0.0, wall_s - mission_wall_) : wall_s;
  now_ = std::max(now_, t);
  return now_;
}

AntiEntropy::AntiEntropy(std::uint16_t self, AntiEntropyConfig config)
    : self_(self), c_(config), tokens_(config.answer_rate_per_s) {}

bool AntiEntropy::DigestDue(double t) {
  if (t + 1e-9 < next_digest_) return false;
  next_digest_ = t + c_.digest_interval_s;
  return true;
}

void RecentSpans::Add(const SeqSpan& span, double t_s) { spans_.emplace_back(span, t_s); }

std::vector<SeqSpan> RecentSpans::Without(const std::vector<SeqSpan>& wanted, double since_s) {
  spans_.erase(std::remove_if(spans_.begin(), spans_.end(), [&](const auto& r) { return r.second < since_s; }),
               spans_.end());
  std::vector<SeqSpan> out;
  for (const SeqSpan& w : wanted) {
    std::vector<SeqSpan> pieces{w};
    for (const auto& [r, t] : spans_) {
      if (r.origin != w.origin) continue;
      std::vector<SeqSpan> left;
      for (const SeqSpan& p : pieces) {
        if (r.last < p.first || r.first > p.last) {
          left.push_back(p);
          continue;
        }
        if (r.first > p.first) left.push_back(SeqSpan{p.origin, p.first, r.first - 1});
        if (r.last < p.last) left.push_back(SeqSpan{p.origin, r.last + 1, p.last});
      }
      pieces = std::move(left);
    }
    out.insert(out.end(), pieces.begin(), pieces.end());
  }
  return out;
}

std::vector<SeqSpan> SpansOf(const std::vector<PointMeasurement>& batch) {
  std::vector<SeqSpan> out;
  for (const PointMeasurement& m : batch) {
    if (!out.empty() && out.back().origin == m.origin && out.back().last + 1 == m.seq)
      out.back().last = m.seq;
    else
      out.push_back(SeqSpan{m.origin, m.seq, m.seq});
  }
  return out;
}

namespace {

// The first spans, at most max_ranges of them and max_count seqs in all.
std::vector<SeqSpan> Trim(const std::vector<SeqSpan>& spans, std::size_t max_ranges, std::uint64_t max_count) {
  std::vector<SeqSpan> out;
  std::uint64_t count = 0;
  for (SeqSpan s : spans) {
    if (out.size() == max_ranges || count == max_count) break;
    s.last = std::min(s.last, s.first + (max_count - count) - 1);
    count += s.count();
    out.push_back(s);
  }
  return out;
}

std::uint64_t Count(const std::vector<SeqSpan>& spans) {
  std::uint64_t n = 0;
  for (const SeqSpan& s : spans) n += s.count();
  return n;
}

}  // namespace

std::optional<RepairAsk> AntiEntropy::OnDigest(const MeasurementLog& log, std::uint16_t peer,
                                               const std::vector<OriginSeq>& progress, double t) {
  if (peer == self_) return std::nullopt;
  heard_[peer] = t;
  const std::vector<OriginSeq> settled = Settled(peer, progress, t);
  if (t - last_request_ < c_.request_interval_s) return std::nullopt;
  // Looked for beyond the bounds of one request: what is on its way
  // already is left out before they apply.
  const std::vector<SeqSpan> missing = log.Missing(settled, 4 * c_.max_ranges, 4 * c_.max_request_count);
  RepairAsk ask;
  ask.ranges = Trim(asked_.Without(missing, t - c_.answer_timeout_s), c_.max_ranges, c_.max_request_count);
  if (ask.ranges.empty()) return std::nullopt;
  // A gap that has not shrunk since it was first asked for, for longer than
  // the answer timeout, is asked of anyone.
  const std::uint64_t gap = Count(missing);
  if (gap < gap_mark_ || unanswered_since_ < -1e299) unanswered_since_ = t;
  gap_mark_ = gap;
  ask.target = t - unanswered_since_ > c_.answer_timeout_s ? 0 : peer;
  ask.request_id = next_request_id_++;
  last_request_ = t;
  ++requests_sent_;
  for (const SeqSpan& span : ask.ranges) asked_.Add(span, t);
  return ask;
}

std::vector<OriginSeq> AntiEntropy::Settled(std::uint16_t peer, const std::vector<OriginSeq>& progress, double t) {
  if (c_.settle_s <= 0.0) return progress;
  std::map<std::uint16_t, std::deque<Reported>>& by_origin = reported_[peer];
  const double before = t - c_.settle_s;
  std::vector<OriginSeq> settled;
  for (const OriginSeq& p : progress) {
    std::deque<Reported>& seen = by_origin[p.origin];
    const std::uint64_t highest = std::max(p.seq, p.highest);
    if (!seen.empty() && p.seq < seen.back().seq) seen.clear();  // the peer lost some (a restart): anew
    if (seen.empty() || p.seq > seen.back().seq || highest > seen.back().highest) seen.push_back({t, p.seq, highest});
    while (seen.size() >= 2 && seen[1].t_s <= before) seen.pop_front();
    if (seen.front().t_s <= before) settled.push_back({p.origin, seen.front().seq, seen.front().highest});
  }
  return settled;
}

std::vector<std::vector<PointMeasurement>> AntiEntropy::OnRequest(const MeasurementLog& log, std::uint16_t requester,
                                                                  std::uint16_t target,
                                                                  const std::vector<SeqSpan>& ranges, double t) {
  std::vector<std::vector<PointMeasurement>> out;
  if (requester == self_) return out;
  // Its answer reaches us too when the one asked is one we hear.
  const auto target_heard = heard_.find(target);
  if (target == 0 || (target_heard != heard_.end() && t - target_heard->second <= 3.0 * c_.digest_interval_s))
    for (const SeqSpan& span : ranges) asked_.Add(span, t);
  if (target != 0 && target != self_) return out;
  tokens_ = std::min(c_.answer_rate_per_s, tokens_ + (t - tokens_t_) * c_.answer_rate_per_s);
  tokens_t_ = t;
  std::vector<PointMeasurement> batch;
  std::vector<SeqSpan> wanted = sent_.Without(ranges, t - c_.request_interval_s);
  if (target == 0) wanted = heard_sent_.Without(wanted, t - c_.request_interval_s);
  for (const SeqSpan& span : wanted) {
    if (tokens_ < 1.0) break;
    const auto budget = static_cast<std::size_t>(tokens_);
    for (const PointMeasurement& m : log.Range(span, budget)) {
      batch.push_back(m);
      tokens_ -= 1.0;
      ++answered_;
      if (batch.size() == c_.max_batch) {
        out.push_back(std::move(batch));
        batch.clear();
      }
    }
  }
  if (!batch.empty()) out.push_back(std::move(batch));
  return out;
}

void AntiEntropy::OnBatch(const std::vector<PointMeasurement>& batch, double t) {
  for (const SeqSpan& span : SpansOf(batch)) sent_.Add(span, t);
}

void AntiEntropy::OnHeardBatch(const std::vector<PointMeasurement>& batch, double t) {
  for (const SeqSpan& span : SpansOf(batch)) heard_sent_.Add(span, t);
}

}  // namespace auvmap
