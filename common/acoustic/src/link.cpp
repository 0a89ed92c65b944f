#include "auvmap/acoustic/link.hpp"

#include <algorithm>

#include "auvmap/acoustic/schedule.hpp"
#include "auvmap/common/demand.hpp"
#include "message_format.hpp"

namespace auvmap::acoustic {
namespace {

// A batch fills at most this many frames (fragments of one message).
constexpr std::size_t kBatchFrames = 4;

bool SamePlan(const PlanSummary& a, const PlanSummary& b) {
  return a.t0_s == b.t0_s && a.spacing_s == b.spacing_s && a.waypoints_W == b.waypoints_W;
}

}  // namespace

LinkConfig LinkConfigFor(const Scenario& s) {
  const ModemConfig& m = s.comms.modem;
  LinkConfig c;
  c.frame_bytes = static_cast<std::size_t>(m.frame_bytes);
  c.quantisation = Quantisation::ForSpacing(s.grid.spacing_m.minCoeff(), m.position_shift);
  c.quantisation.exact = m.exact;
  c.quantisation.value_shift = m.value_shift;
  c.heard_margin_s = ModemSchedule(s.comms, ModemMembers(s)).frame_s() + s.comms.range_m / m.sound_speed_m_s;
  return c;
}

AcousticLink::AcousticLink(std::uint16_t self, LinkConfig config) : self_(self), c_(std::move(config)) {
  CheckFrameSize(c_.frame_bytes, "comms.modem.frame_bytes");
  c_.quantisation.ValidateOrThrow("comms.modem");
}

std::size_t AcousticLink::WholeRoomLeft(std::size_t room) const {
  return std::min(room > kRecordHeader ? room - kRecordHeader : 0, WholeMessageRoom(c_.frame_bytes));
}

bool AcousticLink::Place(const std::vector<std::uint8_t>& message, std::vector<Record>& records, std::size_t& room) {
  if (message.size() <= WholeRoomLeft(room)) {
    records.push_back(Record{Record::Kind::kMessage, 0, 0, 0, message});
    room -= kRecordHeader + message.size();
    return true;
  }
  if (!records.empty() || PiecesOf(message.size(), RecordRoom(c_.frame_bytes)) > kMaxFragments) return false;
  std::vector<Record> pieces = Split(message, ++message_id_, RecordRoom(c_.frame_bytes));
  room -= pieces.front().size();
  records.push_back(std::move(pieces.front()));
  in_flight_.assign(std::make_move_iterator(pieces.begin() + 1), std::make_move_iterator(pieces.end()));
  return true;
}

bool AcousticLink::ContinueMessage(std::vector<Record>& records, std::size_t& room) {
  if (in_flight_.empty()) return false;
  room -= in_flight_.front().size();
  records.push_back(std::move(in_flight_.front()));
  in_flight_.erase(in_flight_.begin());
  return true;
}

bool AcousticLink::AddPlan(double t_s, const std::optional<PlanSummary>& plan, std::vector<Record>& records,
                           std::size_t& room) {
  if (!plan || plan->waypoints_W.empty()) return false;
  if (plan_sent_ && (SamePlan(*plan_sent_, *plan) || t_s - plan_sent_s_ < c_.plan_interval_s)) return false;
  // A plan summary goes whole, in one frame: every other waypoint is
  // dropped (twice the spacing) until it fits.
  PlanSummary p = *plan;
  std::vector<std::uint8_t> bytes = EncodePlan(p);
  while (bytes.size() > WholeRoomLeft(room) && p.waypoints_W.size() > 1) {
    std::vector<Vector3> every_other;
    for (std::size_t i = 0; i < p.waypoints_W.size(); i += 2) every_other.push_back(p.waypoints_W[i]);
    p.waypoints_W = std::move(every_other);
    p.spacing_s *= 2.0;
    bytes = EncodePlan(p);
  }
  if (bytes.size() > WholeRoomLeft(room) || !Place(bytes, records, room)) return false;
  plan_sent_ = plan;
  plan_sent_s_ = t_s;
  ++counters_.plans_sent;
  return true;
}

std::uint64_t AcousticLink::PlaceOwn(const MeasurementLog& log, SeqSpan span, bool newest, std::vector<Record>& records,
                                    std::size_t& room) {
  const bool sign = static_cast<bool>(signer_);
  // A whole batch in the room left, or, in an empty frame, one of up to
  // kBatchFrames frames of fragments.
  const std::size_t fit = records.empty()
                              ? kBatchFrames * (RecordRoom(c_.frame_bytes) - kRecordHeader - kFragmentHeader)
                              : WholeRoomLeft(room);
  if (fit <= (sign ? 64u : 0u) + 8u) return 0;
  // Estimate how many fit from about 6 bytes a measurement, take a run of
  // that length from the end wanted and let EncodeBatch trim it.
  const std::uint64_t guess = std::max<std::uint64_t>(1, (fit - (sign ? 64 : 0)) / 4);
  if (newest)
    span.first = std::max(span.first, span.last > guess ? span.last - guess + 1 : 1);
  else
    span.last = std::min(span.last, span.first + guess - 1);
  std::vector<PointMeasurement> run = log.Range(span, kMaxBatch, Held::kAny);
  if (run.empty()) return 0;
  // EncodeBatch keeps the oldest that fit; for the newest, drop from the
  // front until the encoding holds the end.
  EncodedBatch e = EncodeBatch(run, c_.quantisation, fit, sign);
  while (newest && e.count > 0 && e.count < run.size()) {
    run.erase(run.begin(), run.begin() + static_cast<std::ptrdiff_t>(run.size() - e.count));
    e = EncodeBatch(run, c_.quantisation, fit, sign);
  }
  if (e.count == 0) return 0;
  std::optional<std::array<std::uint8_t, 64>> sig;
  if (sign) sig = signer_(BatchSigningInput(e.signed_part));
  if (!Place(FinishBatch(e.signed_part, sig), records, room)) return 0;
  ++counters_.batches_sent;
  counters_.measurements_sent += e.count;
  return run[e.count - 1].seq;
}

bool AcousticLink::AddOwnBatch(const MeasurementLog& log, std::vector<Record>& records, std::size_t& room) {
  const std::uint64_t highest = log.Highest(self_);
  if (highest <= own_sent_) return false;
  const std::uint64_t last = PlaceOwn(log, SeqSpan{self_, own_sent_ + 1, highest}, true, records, room);
  if (last == 0) return false;
  own_sent_ = last;
  return true;
}

bool AcousticLink::AddRepair(double t_s, const MeasurementLog& log, std::vector<Record>& records, std::size_t& room) {
  return AddRelay(t_s, records, room) || AddAnswer(log, records, room);
}

bool AcousticLink::AddAnswer(const MeasurementLog& log, std::vector<Record>& records, std::size_t& room) {
  while (!to_answer_.empty()) {
    RepairAsk::Range& r = to_answer_.front();
    if (r.origin == self_) {
      if (log.Range(SeqSpan{self_, r.first, r.last}, 1, Held::kAny).empty()) {
        to_answer_.erase(to_answer_.begin());  // none of it held
        continue;
      }
      const std::uint64_t last = PlaceOwn(log, SeqSpan{self_, r.first, r.last}, false, records, room);
      if (last == 0) return false;  // no room now
      ++counters_.answers_sent;
      if (last >= r.last)
        to_answer_.erase(to_answer_.begin());
      else
        r.first = last + 1;
      return true;
    }
    // Another origin's: a batch of it as heard (its origin's signature).
    const auto k = std::find_if(kept_.rbegin(), kept_.rend(), [&](const Kept& b) {
      return b.origin == r.origin && b.first <= r.last && b.last >= r.first;
    });
    if (k == kept_.rend()) {
      to_answer_.erase(to_answer_.begin());
      continue;
    }
    if (!Place(k->message, records, room)) return false;
    ++counters_.answers_sent;
    // What is left of the range: both sides of the batch.
    std::vector<RepairAsk::Range> left;
    if (k->first > r.first) left.push_back(RepairAsk::Range{r.origin, r.first, k->first - 1});
    if (k->last < r.last) left.push_back(RepairAsk::Range{r.origin, k->last + 1, r.last});
    to_answer_.erase(to_answer_.begin());
    to_answer_.insert(to_answer_.begin(), left.begin(), left.end());
    return true;
  }
  return false;
}

std::vector<std::uint16_t> AcousticLink::Neighbours(double t_s) const {
  std::vector<std::uint16_t> out;
  for (const auto& [id, n] : neighbours_)
    if (t_s - n.heard_s <= 3.0 * c_.digest_interval_s) out.push_back(id);
  return out;
}

namespace {

// Whether a neighbour whose digest says `holds` lacks a batch of an
// origin beginning at `first`: the batch lies beyond all it holds of it.
// (A batch within its gaps may be held, a digest cannot say; and holes
// from lost frames are for repair asks.)
bool Beyond(const std::map<std::uint16_t, DigestEntry>& holds, std::uint16_t origin, std::uint64_t first) {
  const auto it = holds.find(origin);
  return it == holds.end() || first > std::max(it->second.highest, it->second.contiguous);
}

}  // namespace

bool AcousticLink::AddRelay(double t_s, std::vector<Record>& records, std::size_t& room) {
  // A neighbour out of an origin's range: its digest shows none of the
  // origin's last kMissedInARow batches that went out before the digest
  // was made (one lost frame is for a repair ask; several in a row are
  // range).
  constexpr std::size_t kMissedInARow = 2;
  std::map<std::pair<std::uint16_t, std::uint16_t>, std::size_t> missed;  // (neighbour, origin) -> batches
  const std::vector<std::uint16_t> around = Neighbours(t_s);
  for (std::uint16_t n : around) {
    const Neighbour& nb = neighbours_.at(n);
    for (const Kept& k : kept_)
      if (n != k.origin && k.heard_s <= nb.heard_s - c_.heard_margin_s && Beyond(nb.holds, k.origin, k.first))
        ++missed[{n, k.origin}];
  }
  Kept* best = nullptr;
  std::size_t best_lacking = 0;
  for (Kept& k : kept_) {
    if (t_s - k.relayed_s < c_.digest_interval_s) continue;  // its neighbours' next digests will tell
    std::size_t lacking = 0;
    for (std::uint16_t n : around) {
      const auto m = missed.find({n, k.origin});
      if (m != missed.end() && m->second >= kMissedInARow && Beyond(neighbours_.at(n).holds, k.origin, k.first))
        ++lacking;
    }
    if (lacking > 0 && lacking >= best_lacking) {  // kept_ runs oldest first: the freshest of a tie wins
      best = &k;
      best_lacking = lacking;
    }
  }
  if (best == nullptr || !Place(best->message, records, room)) return false;
  best->relayed_s = t_s;
  ++counters_.relays_sent;
  return true;
}

bool AcousticLink::AddAsk(double t_s, const MeasurementLog& log, std::vector<Record>& records, std::size_t& room) {
  if (t_s - asked_s_ < c_.digest_interval_s) return false;
  RepairAsk best;
  std::uint64_t best_count = 0;
  for (std::uint16_t n : Neighbours(t_s)) {
    // Only the holes below the newest held of an origin (frames lost on
    // the way): what was never heard of it the relays bring, freshest
    // first, and the full link the rest.
    std::vector<OriginSeq> progress;
    for (const auto& [origin, e] : neighbours_.at(n).holds) {
      const std::uint64_t upto = std::min(e.contiguous, log.Highest(origin));  // what it surely holds
      if (origin != self_ && upto > 0) progress.push_back(OriginSeq{origin, upto, upto});
    }
    const std::vector<SeqSpan> missing = log.Missing(progress, kMaxRanges, kMaxBatch, Held::kAny);
    std::uint64_t count = 0;
    for (const SeqSpan& m : missing) count += m.count();
    if (count <= best_count) continue;
    best_count = count;
    best.target = n;
    best.ranges.clear();
    for (const SeqSpan& m : missing) best.ranges.push_back(RepairAsk::Range{m.origin, m.first, m.last});
  }
  if (best_count == 0) return false;
  std::vector<std::uint8_t> bytes = EncodeRepair(best);
  while (bytes.size() > WholeRoomLeft(room) && best.ranges.size() > 1) {
    best.ranges.pop_back();
    bytes = EncodeRepair(best);
  }
  if (bytes.size() > WholeRoomLeft(room) || !Place(bytes, records, room)) return false;
  asked_s_ = t_s;
  ++counters_.asks_sent;
  return true;
}

void AcousticLink::Keep(const Batch& b, const std::vector<std::uint8_t>& message, double t_s) {
  for (const Kept& k : kept_)
    if (k.origin == b.origin && k.first == b.first_seq && k.last == b.last_seq()) return;
  kept_.push_back(Kept{b.origin, b.first_seq, b.last_seq(), message, t_s, -1e300});
  if (kept_.size() > kRelayKept) kept_.erase(kept_.begin());
}

bool AcousticLink::AddDigest(double t_s, const MeasurementLog& log, std::vector<Record>& records, std::size_t& room) {
  if (t_s - digest_sent_s_ < c_.digest_interval_s) return false;
  std::vector<DigestEntry> entries;
  for (const OriginSeq& p : log.Progress(Held::kAny)) {
    if (entries.size() == kMaxOrigins) break;
    entries.push_back(DigestEntry{p.origin, p.seq, std::max(p.seq, p.highest)});
  }
  if (entries.empty() || !Place(EncodeDigest(entries), records, room)) return false;
  digest_sent_s_ = t_s;
  ++counters_.digests_sent;
  return true;
}

std::optional<std::vector<std::uint8_t>> AcousticLink::NextFrame(double t_s, const MeasurementLog& log,
                                                                 const std::optional<PlanSummary>& plan) {
  std::vector<Record> records;
  std::size_t room = RecordRoom(c_.frame_bytes);
  if (!ContinueMessage(records, room)) {
    AddPlan(t_s, plan, records, room);
    // Own fresh measurements and repairs take turns to go first; the other
    // follows when it still fits.
    repair_turn_ = !repair_turn_;
    if (repair_turn_) {
      AddRepair(t_s, log, records, room);
      AddOwnBatch(log, records, room);
    } else {
      AddOwnBatch(log, records, room);
      AddRepair(t_s, log, records, room);
    }
  }
  if (in_flight_.empty()) {
    AddAsk(t_s, log, records, room);
    AddDigest(t_s, log, records, room);
  }
  if (records.empty()) return std::nullopt;
  Frame f{self_, frame_seq_++, std::move(records)};
  ++counters_.frames_sent;
  counters_.bytes_sent += c_.frame_bytes;
  return EncodeFrame(f, c_.frame_bytes);
}

void AcousticLink::Deliver(const std::vector<std::uint8_t>& bytes, std::uint16_t sender, double t_s, LinkArrivals& out) {
  Message m = DecodeMessage(bytes);
  if (!m.ok()) {
    out.rejects.push_back(Format("acoustic message from %u: %s", sender, m.error.c_str()));
    return;
  }
  if (m.plan) out.plans[sender] = std::move(*m.plan);
  if (m.digest) {
    Neighbour& n = neighbours_[sender];
    n.heard_s = t_s;
    n.holds.clear();
    for (const DigestEntry& e : *m.digest) n.holds[e.origin] = e;
    out.digests[sender] = std::move(*m.digest);
  }
  if (m.repair && (m.repair->target == self_ || m.repair->target == 0))
    for (const RepairAsk::Range& r : m.repair->ranges)
      if (to_answer_.size() < 4 * kMaxRanges) to_answer_.push_back(r);
  if (!m.batch || m.batch->origin == self_) return;  // ours, relayed back: nothing new
  Batch& b = *m.batch;
  if (verifier_) {
    const std::string why = b.signature ? verifier_(b.origin, BatchSigningInput(b.signed_part), *b.signature)
                                        : std::string("unsigned");
    if (!why.empty()) {
      ++counters_.batches_forged;
      out.rejects.push_back(Format("acoustic batch of origin %u, seqs %llu to %llu, from %u: %s; dropped", b.origin,
                                   static_cast<unsigned long long>(b.first_seq),
                                   static_cast<unsigned long long>(b.last_seq()), sender, why.c_str()));
      return;
    }
  }
  Keep(b, bytes, t_s);
  for (PointMeasurement& pm : b.measurements) {
    pm.quantised = !b.exact;
    out.measurements.push_back(pm);
  }
  counters_.measurements_received += b.measurements.size();
}

LinkArrivals AcousticLink::Receive(const std::vector<std::uint8_t>& frame, double t_s) {
  LinkArrivals out;
  DecodedFrame d = DecodeFrame(frame, c_.frame_bytes);
  if (d.frame && d.frame->sender == self_) d.error = "a frame of our own";
  if (d.frame && d.error.empty()) d.error = replay_.Check(d.frame->sender, d.frame->seq);
  if (!d.error.empty()) {
    ++counters_.frames_rejected;
    out.rejects.push_back("acoustic " + d.error);
    return out;
  }
  ++counters_.frames_received;
  for (const Record& r : d.frame->records) {
    std::string error;
    auto whole = reassembler_.Add(d.frame->sender, r, t_s, error);
    if (!error.empty()) out.rejects.push_back("acoustic " + error);
    if (whole) Deliver(*whole, d.frame->sender, t_s, out);
  }
  return out;
}

}  // namespace auvmap::acoustic
