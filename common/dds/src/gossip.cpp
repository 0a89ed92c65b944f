#include "auvmap/dds/gossip.hpp"

#include <algorithm>

#include "auvmap/common/format.hpp"
#include "auvmap/dds/convert.hpp"

namespace auvmap::dds {

AntiEntropyConfig AntiEntropyFor(const Scenario& s) {
  AntiEntropyConfig c;
  // Every participant's digest reaches every other: the fleet's digests
  // grow with the square of its size unless their interval grows with it.
  // Up to 16 vehicles every 2 s; beyond, the fleet sends as many digests a
  // second as 16 would (a gap is then seen a few seconds later).
  c.digest_interval_s *= std::max(1.0, static_cast<double>(s.vehicles.size()) / 16.0);
  if (s.comms.enabled && s.comms.bandwidth_bytes_s > 0.0) {
    PointMeasurement probe;
    const double bytes = static_cast<double>(WireBytes(MakeBatch(1, 2, {probe, probe}))) / 2.0;
    c.max_batch = static_cast<std::size_t>(std::clamp(s.comms.bandwidth_bytes_s / (4.0 * bytes), 1.0, 256.0));
  }
  return c;
}

GossipPort::GossipPort(Participant& p, std::uint16_t self, AntiEntropyConfig config)
    : self_(self),
      gossip_(self, config),
      meas_r_(p.MakeReader<::auvmap::Measurement>()),
      batch_r_(p.MakeReader<::auvmap::MeasurementBatch>()),
      request_r_(p.MakeReader<::auvmap::RepairRequest>()),
      digest_r_(p.MakeReader<::auvmap::Digest>()),
      meas_w_(p.MakeWriter<::auvmap::Measurement>()),
      batch_w_(p.MakeWriter<::auvmap::MeasurementBatch>()),
      request_w_(p.MakeWriter<::auvmap::RepairRequest>()),
      digest_w_(p.MakeWriter<::auvmap::Digest>()) {}

void GossipPort::Refill() {
  if (tokens_t_ < 0.0) {
    tokens_ = budget_;  // one second's burst to begin with
  } else if (gate_t_ > tokens_t_) {
    tokens_ = std::min(budget_, tokens_ + budget_ * (gate_t_ - tokens_t_));
  }
  tokens_t_ = std::max(tokens_t_, gate_t_);
}

bool GossipPort::Spend(std::size_t bytes, bool always) {
  if (budget_ <= 0.0) return true;
  Refill();
  if (tokens_ <= 0.0 && !always) {
    ++skipped_;
    return false;
  }
  tokens_ -= static_cast<double>(bytes);
  spent_ += bytes;
  return true;
}

bool GossipPort::Authentic(const PointMeasurement& m, std::uint16_t from, std::vector<std::string>& rejects) {
  if (verifier_ == nullptr) return true;
  const SignatureCheck c = verifier_->Verify(m);
  if (c == SignatureCheck::kValid) return true;
  ++(c == SignatureCheck::kWithdrawn ? withdrawn_ : forged_);
  rejects.push_back("measurement origin " + std::to_string(m.origin) + " seq " + std::to_string(m.seq) + " from " +
                    std::to_string(from) + ": " + ToString(c) + " (dropped: only its origin's signature is accepted)");
  return false;
}

GossipArrivals GossipPort::Take(double wall_s) {
  const double now = clock_.Now(wall_s);
  GossipArrivals a;
  measurements_.clear();
  meas_r_.TakeAll(measurements_);
  for (const auto& m : measurements_) {
    if (m.origin_id() == self_ || !Admit(m.origin_id(), m)) continue;  // our own, back from our reader
    PointMeasurement pm = FromIdl(m);
    if (Authentic(pm, m.origin_id(), a.rejects)) a.live.push_back(std::move(pm));
  }
  batches_.clear();
  batch_r_.TakeAll(batches_);
  for (const auto& b : batches_) {
    if (b.responder_id() == self_ || !Admit(b.responder_id(), b)) continue;
    auto parsed = FromIdl(b);
    if (!parsed.value) {
      a.rejects.push_back(parsed.error);
      continue;
    }
    gossip_.OnHeardBatch(*parsed.value, now);  // not to be repeated to anyone asking anyone
    std::vector<PointMeasurement> kept;
    for (auto& m : *parsed.value)
      if (Authentic(m, b.responder_id(), a.rejects)) kept.push_back(std::move(m));
    if (!kept.empty()) a.batches.push_back(std::move(kept));
  }
  return a;
}

std::vector<PeerDigest> GossipPort::Answer(const MeasurementLog& log, double wall_s, std::vector<std::string>& rejects) {
  const double now = clock_.Now(wall_s);
  requests_.clear();
  request_r_.TakeAll(requests_);
  for (const auto& q : requests_) {
    if (!Admit(q.requester_id(), q)) continue;
    const auto ranges = FromIdl(q);
    if (!ranges.value) {
      rejects.push_back(ranges.error);
      continue;
    }
    for (const auto& batch : gossip_.OnRequest(log, q.requester_id(), q.target_id(), *ranges.value, now)) {
      const auto answer = MakeBatch(q.requester_id(), self_, batch);
      if (!SpendOn(answer)) break;  // the rest when asked again
      batch_w_.Write(answer);
      gossip_.OnBatch(batch, now);
    }
  }
  std::vector<PeerDigest> out;
  digests_.clear();
  digest_r_.TakeAll(digests_);
  for (const auto& d : digests_) {
    if (d.agent_id() == self_ || !Admit(d.agent_id(), d)) continue;
    const auto progress = FromIdl(d);
    if (!progress.value) {
      rejects.push_back(progress.error);
      continue;
    }
    out.push_back(PeerDigest{d.agent_id(), d.step(), d.map_checksum(), *progress.value});
    if (auto ask = gossip_.OnDigest(log, d.agent_id(), *progress.value, now)) request_w_.Write(MakeRequest(self_, *ask));
  }
  return out;
}

void GossipPort::Publish(const PointMeasurement& own) {
  const auto m = ToIdl(own);
  if (budget_ > 0.0) Spend(WireBytes(m), true);  // always sent, overdrawing the budget if need be
  meas_w_.Write(m);
}

void GossipPort::DigestIfDue(double wall_s, std::uint64_t step, const FieldMap& map, const MeasurementLog& log) {
  if (!gossip_.DigestDue(clock_.Now(wall_s))) return;
  const auto d = MakeDigest(self_, step, map.Checksum(), log.Progress());
  if (SpendOn(d)) digest_w_.Write(d);
}

void GossipPort::DigestNow(std::uint64_t step, std::uint64_t checksum, const MeasurementLog& log) {
  digest_w_.Write(MakeDigest(self_, step, checksum, log.Progress()));
}

void GossipPort::Flush(double seconds) {
  meas_w_.WaitForAcks(seconds);
  batch_w_.WaitForAcks(seconds);
}

CommsGatePort::CommsGatePort(Participant& p, const Scenario& s, std::uint16_t self, bool wanted, GossipPort& gossip)
    : gossip_(gossip), gate_(self, s.seed * 65536u + self + 1u) {
  // The sending budget holds whoever applies the losses (gate or network).
  gossip_.SetBudget(s.comms.enabled ? s.comms.bandwidth_bytes_s : 0.0);
  if (s.comms.enabled && wanted) reader_.emplace(p.MakeReader<::auvmap::CommsLinks>());
}

void CommsGatePort::Update(double t_s, std::vector<std::string>& rejects) {
  gossip_.SetGate(reader_ ? &gate_ : nullptr, t_s);
  if (!reader_) return;
  in_.clear();
  reader_->TakeAll(in_);
  for (const auto& l : in_) {
    auto parsed = FromIdl(l);
    if (!parsed.value) {
      rejects.push_back(parsed.error);
      continue;
    }
    if (parsed.value->step >= gate_.links().step) gate_.SetLinks(std::move(*parsed.value));
  }
}

std::string CommsGatePort::Summary() const {
  return "admitted " + std::to_string(gate_.admitted()) + ", lost to range " + std::to_string(gate_.lost_to_range()) +
         ", lost to bandwidth " + std::to_string(gate_.lost_to_bandwidth());
}

std::vector<std::string> LinkFigures(const Participant& participant, const GossipPort& gossip,
                                     const CommsGatePort& comms) {
  std::vector<std::string> out;
  if (comms.on()) out.push_back("comms model: " + comms.Summary());
  if (gossip.budget() > 0.0)
    out.push_back("sending budget " + internal::FormatNumber(gossip.budget()) + " bytes/s: " +
                  std::to_string(gossip.skipped_for_budget()) + " digests, plans, statuses or repair answers skipped; " +
                  std::to_string(gossip.bytes_spent()) + " bytes sent");
  if (participant.secure()) {
    out.push_back("security on: " + std::to_string(gossip.forged()) +
                  " measurements dropped for a missing or invalid origin signature, " +
                  std::to_string(gossip.withdrawn()) + " for a key the fleet's authority withdrew");
    std::uint64_t total = 0;
    std::string by_topic;
    for (const auto& [topic, n] : participant.withdrawn_samples()) {
      total += n;
      by_topic += (by_topic.empty() ? "" : ", ") + topic + " " + std::to_string(n);
    }
    out.push_back("samples written by withdrawn identities' participants, dropped: " + std::to_string(total) +
                  (by_topic.empty() ? "" : " (" + by_topic + ")"));
  }
  if (participant.link_loss() > 0.0) {
    const auto dropped = participant.link_datagrams_dropped();
    out.push_back("link loss " + internal::FormatNumber(participant.link_loss()) + ": dropped " + std::to_string(dropped) + " of " +
                  std::to_string(dropped + participant.link_datagrams_sent()) + " gossip datagrams sent");
  }
  return out;
}

}  // namespace auvmap::dds
