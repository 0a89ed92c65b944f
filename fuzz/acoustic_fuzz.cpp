// The acoustic link layer's decoders on arbitrary bytes: the first byte
// picks the frame size (32, 64 or 256 bytes, or the input's own length),
// the rest is decoded as a frame (its records reassembled and decoded as
// messages, the replay guard consulted) and as one bare message. Truncated,
// oversized, corrupted and replayed inputs are refused with a reason; never
// a crash. Invariants: a decoded plan, digest, repair ask or exact batch
// encodes into one that decodes to the same values; every decoded batch
// measurement passes the checks every map applies. A link of that frame
// size takes the frame too (its kept batches, neighbours' digests and the
// asks addressed to it grow from the inputs) and then sends: every frame it
// makes (relays, answers, asks among them) decodes.
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "auvmap/acoustic/frame.hpp"
#include "auvmap/acoustic/link.hpp"
#include "auvmap/acoustic/messages.hpp"
#include "auvmap/common/knowledge.hpp"

namespace {

namespace ac = auvmap::acoustic;

void Require(bool ok) {
  if (!ok) std::abort();
}

// A message is decoded (one payload, no reason) or refused (a reason, no
// payload).
void Decoded(const ac::Message& m) {
  const int payloads = m.batch.has_value() + m.plan.has_value() + m.digest.has_value() + m.repair.has_value();
  Require(m.ok() ? payloads == 1 : payloads == 0);
}

void Again(const ac::Message& m) {
  if (m.plan) {
    const ac::Message again = ac::DecodeMessage(ac::EncodePlan(*m.plan));
    Require(again.plan && again.plan->waypoints_W == m.plan->waypoints_W && again.plan->t0_s == m.plan->t0_s &&
            again.plan->spacing_s == m.plan->spacing_s);
  } else if (m.digest) {
    const ac::Message again = ac::DecodeMessage(ac::EncodeDigest(*m.digest));
    Require(again.digest && again.digest->size() == m.digest->size());
    for (std::size_t i = 0; i < m.digest->size(); ++i)
      Require((*again.digest)[i].origin == (*m.digest)[i].origin &&
              (*again.digest)[i].highest == (*m.digest)[i].highest);
  } else if (m.repair) {
    const ac::Message again = ac::DecodeMessage(ac::EncodeRepair(*m.repair));
    Require(again.repair && again.repair->ranges.size() == m.repair->ranges.size() &&
            again.repair->target == m.repair->target);
  } else if (m.batch) {
    for (const auto& pm : m.batch->measurements) Require(!auvmap::CheckMeasurement(pm));
    if (!m.batch->exact) return;
    ac::Quantisation q;
    q.exact = true;
    const ac::EncodedBatch e = ac::EncodeBatch(m.batch->measurements, q, 1 << 16, false);
    Require(e.count == m.batch->measurements.size());
    const ac::Message again = ac::DecodeMessage(ac::FinishBatch(e.signed_part, std::nullopt));
    Require(again.batch && again.batch->measurements.size() == e.count);
    for (std::size_t i = 0; i < e.count; ++i)
      Require(auvmap::SameMeasurement(again.batch->measurements[i], m.batch->measurements[i]));
  }
}

// A link of each fuzzed frame size, with a few own measurements to send.
struct Participant {
  explicit Participant(std::size_t frame_bytes) : link(1, Config(frame_bytes)) {
    for (std::uint64_t seq = 1; seq <= 20; ++seq) {
      auvmap::PointMeasurement m;
      m.origin = 1;
      m.seq = seq;
      m.t_s = static_cast<double>(seq);
      m.p_W = auvmap::Vector3(1.0 + 0.1 * static_cast<double>(seq), 2.0, 3.0);
      m.p_cov = auvmap::Matrix3::Identity() * 0.04;
      m.value = 10.0;
      m.noise_variance = 0.01;
      log.Add(m);
    }
  }
  static ac::LinkConfig Config(std::size_t frame_bytes) {
    ac::LinkConfig c;
    c.frame_bytes = frame_bytes;
    c.quantisation = ac::Quantisation::ForSpacing(1.0);
    c.digest_interval_s = 5.0;
    return c;
  }
  ac::AcousticLink link;
  auvmap::MeasurementLog log;
};

void ThroughALink(const std::vector<std::uint8_t>& frame, std::size_t frame_bytes, double t_s) {
  static Participant p32(32), p64(64), p256(256);
  Participant* p = frame_bytes == 32 ? &p32 : frame_bytes == 64 ? &p64 : frame_bytes == 256 ? &p256 : nullptr;
  if (p == nullptr) return;
  for (const auto& m : p->link.Receive(frame, t_s).measurements) p->log.Add(m);
  if (auto out = p->link.NextFrame(t_s + 0.5, p->log, std::nullopt)) {
    const ac::DecodedFrame f = ac::DecodeFrame(*out, frame_bytes);
    Require(f.frame.has_value() && f.error.empty());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static ac::ReplayGuard guard;
  static ac::Reassembler reassembler(60.0);
  static double t_s = 0.0;
  t_s += 1.0;
  const std::vector<std::uint8_t> bytes(data + 1, data + size);
  const std::size_t sizes[] = {32, 64, 256, bytes.size()};
  const std::size_t frame_bytes = sizes[data[0] % 4];
  if (frame_bytes >= ac::kMinFrame && frame_bytes <= ac::kMaxFrame) {
    const ac::DecodedFrame f = ac::DecodeFrame(bytes, frame_bytes);
    Require(f.frame.has_value() != !f.error.empty());
    if (f.frame && guard.Check(f.frame->sender, f.frame->seq).empty()) {
      for (const ac::Record& r : f.frame->records) {
        std::string error;
        if (auto whole = reassembler.Add(f.frame->sender, r, t_s, error)) {
          const ac::Message m = ac::DecodeMessage(*whole);
          Decoded(m);
          Again(m);
        }
      }
    }
  }
  ThroughALink(bytes, frame_bytes, t_s);
  const ac::Message bare = ac::DecodeMessage(bytes);
  Decoded(bare);
  Again(bare);
  return 0;
}
