#include "auvmap/acoustic/link.hpp"

#include <algorithm>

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

bool AcousticLink::AddOwnBatch(const MeasurementLog& log, std::vector<Record>& records, std::size_t& room) {
  const std::uint64_t highest = log.Highest(self_);
  if (highest <= own_sent_) return false;
  const bool sign = static_cast<bool>(signer_);
  // A whole batch in the room left, or, in an empty frame, one of up to
  // kBatchFrames frames of fragments; the freshest run that fits.
  const std::size_t fit = records.empty()
                              ? kBatchFrames * (RecordRoom(c_.frame_bytes) - kRecordHeader - kFragmentHeader)
                              : WholeRoomLeft(room);
  if (fit <= (sign ? 64u : 0u) + 8u) return false;
  // Estimate how many fit from about 6 bytes a measurement, then take the
  // newest run of that length and let EncodeBatch trim it.
  const std::uint64_t guess = std::max<std::uint64_t>(1, (fit - (sign ? 64 : 0)) / 4);
  const std::uint64_t first = std::max(own_sent_ + 1, highest > guess ? highest - guess + 1 : 1);
  std::vector<PointMeasurement> run = log.Range(SeqSpan{self_, first, highest}, kMaxBatch, Held::kAny);
  if (run.empty()) return false;
  // Newest first: drop from the front until the encoding holds the end.
  EncodedBatch e = EncodeBatch(run, c_.quantisation, fit, sign);
  while (e.count > 0 && e.count < run.size()) {
    run.erase(run.begin(), run.begin() + static_cast<std::ptrdiff_t>(run.size() - e.count));
    e = EncodeBatch(run, c_.quantisation, fit, sign);
  }
  if (e.count == 0) return false;
  std::optional<std::array<std::uint8_t, 64>> sig;
  if (sign) sig = signer_(BatchSigningInput(e.signed_part));
  if (!Place(FinishBatch(e.signed_part, sig), records, room)) return false;
  own_sent_ = run[e.count - 1].seq;
  ++counters_.batches_sent;
  counters_.measurements_sent += e.count;
  return true;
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
    AddOwnBatch(log, records, room);
  }
  if (in_flight_.empty()) AddDigest(t_s, log, records, room);
  if (records.empty()) return std::nullopt;
  Frame f{self_, frame_seq_++, std::move(records)};
  ++counters_.frames_sent;
  counters_.bytes_sent += c_.frame_bytes;
  return EncodeFrame(f, c_.frame_bytes);
}

void AcousticLink::Deliver(const std::vector<std::uint8_t>& bytes, std::uint16_t sender, LinkArrivals& out) {
  Message m = DecodeMessage(bytes);
  if (!m.ok()) {
    out.rejects.push_back(Format("acoustic message from %u: %s", sender, m.error.c_str()));
    return;
  }
  if (m.plan) out.plans[sender] = std::move(*m.plan);
  if (m.digest) out.digests[sender] = std::move(*m.digest);
  if (!m.batch) return;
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
    if (whole) Deliver(*whole, d.frame->sender, out);
  }
  return out;
}

}  // namespace auvmap::acoustic
