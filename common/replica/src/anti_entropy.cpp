#include "auvmap/common/anti_entropy.hpp"

#include <algorithm>

namespace auvmap {

AntiEntropy::AntiEntropy(std::uint16_t self, AntiEntropyConfig config)
    : self_(self), c_(config), tokens_(config.answer_rate_per_s) {}

bool AntiEntropy::DigestDue(double t) {
  if (t + 1e-9 < next_digest_) return false;
  next_digest_ = t + c_.digest_interval_s;
  return true;
}

std::optional<RepairAsk> AntiEntropy::OnDigest(const MeasurementLog& log, std::uint16_t peer,
                                               const std::vector<OriginSeq>& progress, double t) {
  if (peer == self_ || t - last_request_ < c_.request_interval_s) return std::nullopt;
  RepairAsk ask;
  ask.ranges = log.Missing(progress, c_.max_ranges, c_.max_request_count);
  if (ask.ranges.empty()) return std::nullopt;
  std::uint64_t missing = 0;
  for (const SeqSpan& s : ask.ranges) missing += s.count();
  // A gap that has not shrunk since it was first asked for, for longer than
  // the answer timeout, is asked of anyone.
  if (missing < gap_mark_ || unanswered_since_ < -1e299) unanswered_since_ = t;
  gap_mark_ = missing;
  ask.target = t - unanswered_since_ > c_.answer_timeout_s ? 0 : peer;
  ask.request_id = next_request_id_++;
  last_request_ = t;
  ++requests_sent_;
  return ask;
}

std::vector<std::vector<PointMeasurement>> AntiEntropy::OnRequest(const MeasurementLog& log, std::uint16_t requester,
                                                                  std::uint16_t target,
                                                                  const std::vector<SeqSpan>& ranges, double t) {
  std::vector<std::vector<PointMeasurement>> out;
  if (requester == self_ || (target != 0 && target != self_)) return out;
  tokens_ = std::min(c_.answer_rate_per_s, tokens_ + (t - tokens_t_) * c_.answer_rate_per_s);
  tokens_t_ = t;
  std::vector<PointMeasurement> batch;
  for (const SeqSpan& span : ranges) {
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

}  // namespace auvmap
