#pragma once
/// \file
/// AcousticLink: one participant's end of the acoustic path, as decisions
/// on data (the adapter hands frames to the modem and back).
///
/// Sending: when the participant's slot comes (ModemSchedule), NextFrame
/// fills one frame, by priority:
///   1. the rest of a message already begun (its fragments are worthless
///      alone);
///   2. the participant's plan summary, when it changed and at most every
///      plan_interval_s, whole in one frame (every other waypoint dropped
///      until it fits);
///   3. its own measurements not sent yet, freshest first: when more wait
///      than one batch holds, the newest run goes and the older ones stay
///      for a later slot (fresh data of cells the peers do not know beats
///      old data, and the old ones remain in the log for the full link);
///      taking turns with
///   4. repairs: first a relay: another origin's batch, as it was heard,
///      beyond all that a neighbour's digest shows it holds of that origin
///      although the batch went out before the digest was made, when it
///      lacks the origin's last two batches so (it is out of the origin's
///      range: a single lost frame is for a repair ask); the batch lacked
///      by the most neighbours, the freshest of
///      those, each batch at most once every digest_interval_s; so
///      measurements cross vehicles out of each other's range; else an
///      answer to a repair ask addressed to it (or to anyone): its own
///      measurements of the range, encoded afresh, or another origin's
///      batches of it as they were heard;
///   5. a repair ask, at most every digest_interval_s, of the neighbour
///      whose digest shows it holds most of the holes in this log (seqs
///      missing below the newest held of an origin: frames lost on the
///      way);
///   6. its digest, every digest_interval_s.
/// Several small messages share one frame. A batch is signed once, by the
/// origin, when a signer is set; relays forward it byte for byte, so the
/// origin's signature still verifies.
///
/// Receiving: Receive decodes a frame (ReplayGuard, Reassembler,
/// DecodeMessage), verifies each batch's signature when a verifier is set,
/// and returns the measurements (flagged quantised unless the batch was
/// exact), plans and digests, with every reject named; it keeps the
/// batches of other origins for relaying (the latest kRelayKept), the
/// neighbours' digests and the asks addressed to it.
///
/// Pure: signing and verifying come in as functions. Thread safety: none.

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "auvmap/acoustic/frame.hpp"
#include "auvmap/acoustic/messages.hpp"
#include "auvmap/common/measurement_log.hpp"
#include "auvmap/common/scenario.hpp"

namespace auvmap::acoustic {

struct LinkConfig {
  std::size_t frame_bytes = 64;
  Quantisation quantisation;
  double plan_interval_s = 30.0;
  double digest_interval_s = 60.0;
  /// A frame's time on the channel and its travel across the modems'
  /// range: a batch heard this long before a neighbour's digest arrived
  /// went out before that digest was made, so the digest tells whether the
  /// neighbour heard it too.
  double heard_margin_s = 2.0;
};

/// The link settings of a scenario's modem config: its frame size and
/// quantisation (position steps from the grid's smallest spacing).
LinkConfig LinkConfigFor(const Scenario& s);

/// The signature of an origin over BatchSigningInput(signed part).
using BatchSigner = std::function<std::array<std::uint8_t, 64>(const std::vector<std::uint8_t>& input)>;
/// Empty when the signature is the origin's over the input, else why not.
using BatchVerifier = std::function<std::string(std::uint16_t origin, const std::vector<std::uint8_t>& input,
                                                const std::array<std::uint8_t, 64>& signature)>;

struct LinkArrivals {
  std::vector<PointMeasurement> measurements;
  std::map<std::uint16_t, PlanSummary> plans;                   ///< by sender
  std::map<std::uint16_t, std::vector<DigestEntry>> digests;    ///< by sender
  std::vector<std::string> rejects;
};

struct LinkCounters {
  std::uint64_t frames_sent = 0, bytes_sent = 0, measurements_sent = 0, batches_sent = 0, plans_sent = 0,
                digests_sent = 0;
  std::uint64_t relays_sent = 0;   ///< other origins' batches forwarded
  std::uint64_t asks_sent = 0, answers_sent = 0;  ///< repair asks, and batches sent to answer one
  std::uint64_t frames_received = 0, frames_rejected = 0, measurements_received = 0, batches_forged = 0;
};

/// Other origins' batches kept for relaying and answers.
inline constexpr std::size_t kRelayKept = 128;

class AcousticLink {
 public:
  /// \throws InputError for a frame size out of range or a bad quantisation.
  AcousticLink(std::uint16_t self, LinkConfig config);

  void SetSigner(BatchSigner signer) { signer_ = std::move(signer); }
  void SetVerifier(BatchVerifier verifier) { verifier_ = std::move(verifier); }

  /// The frame for a slot at t_s, or nullopt when there is nothing to send.
  /// `log` holds the participant's measurements (its own among them);
  /// `plan` is its latest plan summary, if any.
  std::optional<std::vector<std::uint8_t>> NextFrame(double t_s, const MeasurementLog& log,
                                                     const std::optional<PlanSummary>& plan);

  /// A frame the modem heard at t_s.
  LinkArrivals Receive(const std::vector<std::uint8_t>& frame, double t_s);

  const LinkCounters& counters() const { return counters_; }

 private:
  // Messages by priority for the frame being filled; true when one was added.
  bool ContinueMessage(std::vector<Record>& records, std::size_t& room);
  bool AddPlan(double t_s, const std::optional<PlanSummary>& plan, std::vector<Record>& records, std::size_t& room);
  bool AddOwnBatch(const MeasurementLog& log, std::vector<Record>& records, std::size_t& room);
  bool AddDigest(double t_s, const MeasurementLog& log, std::vector<Record>& records, std::size_t& room);
  bool AddRepair(double t_s, const MeasurementLog& log, std::vector<Record>& records, std::size_t& room);
  bool AddAnswer(const MeasurementLog& log, std::vector<Record>& records, std::size_t& room);
  bool AddRelay(double t_s, std::vector<Record>& records, std::size_t& room);
  bool AddAsk(double t_s, const MeasurementLog& log, std::vector<Record>& records, std::size_t& room);
  // A signed batch of own measurements of span (the newest run of them
  // when newest, else the oldest) in up to kBatchFrames frames or the room
  // left; the last seq it holds (0: none fits).
  std::uint64_t PlaceOwn(const MeasurementLog& log, SeqSpan span, bool newest, std::vector<Record>& records,
                         std::size_t& room);
  // The neighbours whose digest came within three digest intervals.
  std::vector<std::uint16_t> Neighbours(double t_s) const;
  void Keep(const Batch& b, const std::vector<std::uint8_t>& message, double t_s);
  // The longest message that still fits whole in a frame with `room`
  // bytes of records left.
  std::size_t WholeRoomLeft(std::size_t room) const;
  // Adds a message whole when it fits the room left, else starts it as
  // fragments (the first now, the rest in later frames) when the frame is
  // still empty; false when it must wait.
  bool Place(const std::vector<std::uint8_t>& message, std::vector<Record>& records, std::size_t& room);
  void Deliver(const std::vector<std::uint8_t>& message, std::uint16_t sender, double t_s, LinkArrivals& out);

  std::uint16_t self_;
  LinkConfig c_;
  BatchSigner signer_;
  BatchVerifier verifier_;
  std::uint16_t frame_seq_ = 0, message_id_ = 0;
  std::vector<Record> in_flight_;  // fragments of the message begun, not yet sent
  std::optional<PlanSummary> plan_sent_;
  double plan_sent_s_ = -1e300, digest_sent_s_ = -1e300;
  std::uint64_t own_sent_ = 0;  // own seqs up to this are sent or given up to the full link
  // Another origin's batch as heard, for relays and answers.
  struct Kept {
    std::uint16_t origin = 0;
    std::uint64_t first = 0, last = 0;
    std::vector<std::uint8_t> message;
    double heard_s = 0.0;
    double relayed_s = -1e300;
  };
  std::vector<Kept> kept_;
  struct Neighbour {
    double heard_s = 0.0;
    std::map<std::uint16_t, DigestEntry> holds;  // by origin
  };
  std::map<std::uint16_t, Neighbour> neighbours_;  // by sender of a digest
  std::vector<RepairAsk::Range> to_answer_;         // asked of us, oldest first
  double asked_s_ = -1e300, relayed_s_ = -1e300;
  bool repair_turn_ = false;
  ReplayGuard replay_;
  Reassembler reassembler_;
  LinkCounters counters_;
};

}  // namespace auvmap::acoustic
