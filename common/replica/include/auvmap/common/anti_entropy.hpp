#pragma once
/// \file
/// AntiEntropy: the agent's half of the repair protocol, as decisions on
/// data (the DDS adapter sends what it returns).
///
/// Every digest_interval_s a participant publishes a Digest: per origin the
/// highest seq it holds with no gaps (MeasurementLog::Progress). A
/// participant that sees in a peer's digest ranges it lacks asks for them
/// with a RepairRequest addressed to that peer; when a request goes
/// unanswered for answer_timeout_s, the next one for the same gap is
/// addressed to anyone. A participant answers requests addressed to it or to
/// anyone with the measurements it holds, in batches of at most max_batch.
/// So data crosses multi-hop links (A hears B, B hears C: B's digest lists
/// C's measurements and B answers A) and heals after a partition.
///
/// Requests and answers travel to every participant in reach, so repairs
/// are not repeated: a participant does not ask for what it asked for, or
/// heard another ask of a participant it hears (or of anyone), within
/// answer_timeout_s (the answer is on its way to it too); nor does it
/// answer with measurements that it sent within request_interval_s (its
/// answer reached whoever it hears), nor, to a request for anyone, with
/// what it heard another send then. A request addressed to it is answered
/// whatever others sent: in a partition that is not transitive the
/// requester may not hear them.
///
/// What a digest reports is looked for only once it has been reported for
/// settle_s: until then it may be on its way (sent, or held back by a
/// lockstep agent until its plan is made), and asking for it would bring
/// every participant a duplicate of each (a fleet of 32 had received more
/// duplicates than measurements).
///
/// Traffic bounds: at most max_ranges ranges and max_request_count
/// measurements per request; at most one request per request_interval_s; an
/// answer budget of answer_rate_per_s measurements per second (a token
/// bucket holding one second's worth), beyond which requests are answered
/// in part (the requester asks again).
///
/// The intervals and the answer budget run on a GossipClock: the mission's
/// time while its clock moves, so that a simulation at any pace repairs as
/// much per simulated second as a vehicle at sea does per second.
///
/// Thread safety: none.

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <vector>

#include "auvmap/common/measurement_log.hpp"

namespace auvmap {

struct AntiEntropyConfig {
  double digest_interval_s = 2.0;
  double request_interval_s = 1.0;
  double answer_timeout_s = 3.0;
  std::size_t max_ranges = 64;         ///< the IDL bound of RepairRequest
  std::uint64_t max_request_count = 2048;
  std::size_t max_batch = 256;         ///< the IDL bound of MeasurementBatch
  double answer_rate_per_s = 4096.0;
  /// Reported this long before it is missing (0: at once). Between the
  /// request and the digest intervals: what a peer's last digest but one
  /// reported.
  double settle_s = 1.5;
};

struct RepairAsk {
  std::uint16_t target = 0;  ///< 0: anyone
  std::uint64_t request_id = 0;
  std::vector<SeqSpan> ranges;
};

/// The anti-entropy's time: the mission's clock while it moves (a
/// simulation's clock far faster or slower than real time), the wall's
/// where it stands still (before the first step, after the last, a stalled
/// simulator), never going back. At sea, where the mission's clock is the
/// vehicle's, the two agree.
class GossipClock {
 public:
  /// The mission's clock read t_s (simulated seconds) at wall time wall_s
  /// (a reading no later than the last is ignored).
  void Mission(double t_s, double wall_s);
  /// The time at wall time wall_s (seconds since any fixed moment): the
  /// mission's last reading plus the wall time since it came, or wall_s
  /// before any came; at least what it said before.
  double Now(double wall_s);

 private:
  bool mission_ = false;
  double mission_t_ = 0.0;     // the last reading
  double mission_wall_ = 0.0;  // the wall time it came
  double now_ = -1e300;
};

/// The spans of sequence numbers asked for or sent lately, each with the
/// time it was.
class RecentSpans {
 public:
  void Add(const SeqSpan& span, double t_s);
  /// `wanted` without what was added at or after since_s (in order; spans
  /// split where a recent one lies inside). Forgets what is older.
  std::vector<SeqSpan> Without(const std::vector<SeqSpan>& wanted, double since_s);
  std::size_t size() const { return spans_.size(); }

 private:
  std::vector<std::pair<SeqSpan, double>> spans_;
};

/// Consecutive seqs of one origin, in the order given, as spans.
std::vector<SeqSpan> SpansOf(const std::vector<PointMeasurement>& batch);

class AntiEntropy {
 public:
  AntiEntropy(std::uint16_t self, AntiEntropyConfig config = {});

  /// True (once per interval) when a digest is due at t_s.
  bool DigestDue(double t_s);

  /// A peer's digest arrived: a request to send, if this log lacks some of
  /// what it holds and no request went out within request_interval_s.
  std::optional<RepairAsk> OnDigest(const MeasurementLog& log, std::uint16_t peer,
                                    const std::vector<OriginSeq>& progress, double t_s);

  /// A request arrived (for anyone, for us or for another: what it asks
  /// for is on its way): the batches to answer with (empty when it is not
  /// for us, we hold none of it, it was sent lately, or the budget is
  /// spent).
  std::vector<std::vector<PointMeasurement>> OnRequest(const MeasurementLog& log, std::uint16_t requester,
                                                       std::uint16_t target, const std::vector<SeqSpan>& ranges,
                                                       double t_s);

  /// One of our repair answers went out with these measurements.
  void OnBatch(const std::vector<PointMeasurement>& batch, double t_s);
  /// Another's repair answer arrived with these measurements.
  void OnHeardBatch(const std::vector<PointMeasurement>& batch, double t_s);

  std::uint64_t requests_sent() const { return requests_sent_; }
  std::uint64_t measurements_answered() const { return answered_; }

 private:
  std::uint16_t self_;
  AntiEntropyConfig c_;
  double next_digest_ = 0.0;
  double last_request_ = -1e300;
  double unanswered_since_ = -1e300;  // when the current gap was first asked for
  std::uint64_t gap_mark_ = 0;        // total missing when last asked
  std::uint64_t next_request_id_ = 1;
  double tokens_ = 0.0;
  double tokens_t_ = 0.0;
  std::uint64_t requests_sent_ = 0, answered_ = 0;
  RecentSpans asked_;  // asked for by us, or of a participant we hear
  RecentSpans sent_;   // answered by us
  RecentSpans heard_sent_;  // answered by others
  std::map<std::uint16_t, double> heard_;  // participants whose digests came, when last

  /// A peer's progress of one origin, as its digests reported it first.
  struct Reported {
    double t_s;
    std::uint64_t seq, highest;
  };
  /// What `peer` has reported of each origin for settle_s (recording this
  /// digest's progress).
  std::vector<OriginSeq> Settled(std::uint16_t peer, const std::vector<OriginSeq>& progress, double t_s);
  std::map<std::uint16_t, std::map<std::uint16_t, std::deque<Reported>>> reported_;  // by peer, by origin
};

}  // namespace auvmap
