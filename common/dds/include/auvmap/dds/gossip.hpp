#pragma once
/// \file
/// GossipPort: the DDS half of the gossip that every participant holding
/// measurements runs, the agents and the field server alike. Each loop:
///
///   1. Take(): the measurements and repair batches that arrived, converted
///      (malformed messages come back as reject reasons); the caller checks
///      and holds them, persisting before or after as it must;
///   2. Answer(log, now): answers the repair requests addressed to this
///      participant (or to anyone) from its log, asks for what a peer's
///      digest shows it lacks (AntiEntropy decides, within its traffic
///      bounds), and returns the peers' digests for whoever records them;
///   3. Publish() its own measurements, DigestIfDue() its own digest.
///
/// Thread safety: none; one port per participant and thread.

#include <cstdint>
#include <string>
#include <vector>

#include "auvmap/common/anti_entropy.hpp"
#include "auvmap/common/field_map.hpp"
#include "auvmap/common/measurement_log.hpp"
#include "auvmap/dds/participant.hpp"

namespace auvmap::dds {

struct GossipArrivals {
  std::vector<PointMeasurement> live;                  ///< from auvmap/measurement
  std::vector<std::vector<PointMeasurement>> batches;  ///< repair answers, one entry per batch
  std::vector<std::string> rejects;                    ///< malformed messages, why
};

/// A peer's digest as it came (for the record of map checksums).
struct PeerDigest {
  std::uint16_t agent = 0;
  std::uint64_t step = 0;
  std::uint64_t checksum = 0;
  std::vector<OriginSeq> progress;  ///< per origin, the highest seq held without gaps
};

class GossipPort {
 public:
  GossipPort(Participant& participant, std::uint16_t self, AntiEntropyConfig config = {});

  GossipArrivals Take();
  /// Answers requests and digests; appends malformed ones to `rejects`.
  std::vector<PeerDigest> Answer(const MeasurementLog& log, double now_s, std::vector<std::string>& rejects);
  void Publish(const PointMeasurement& own);
  /// Publishes this participant's digest when one is due at now_s.
  void DigestIfDue(double now_s, std::uint64_t step, std::uint64_t checksum, const MeasurementLog& log);
  /// Publishes it now (the last one before leaving: digests are best
  /// effort, so send it a few times).
  void DigestNow(std::uint64_t step, std::uint64_t checksum, const MeasurementLog& log);
  /// Waits (at most `seconds` each) for the readers to acknowledge the last
  /// measurements and answers.
  void Flush(double seconds);

  const AntiEntropy& anti_entropy() const { return gossip_; }

 private:
  std::uint16_t self_;
  AntiEntropy gossip_;
  Reader<::auvmap::Measurement> meas_r_;
  Reader<::auvmap::MeasurementBatch> batch_r_;
  Reader<::auvmap::RepairRequest> request_r_;
  Reader<::auvmap::Digest> digest_r_;
  Writer<::auvmap::Measurement> meas_w_;
  Writer<::auvmap::MeasurementBatch> batch_w_;
  Writer<::auvmap::RepairRequest> request_w_;
  Writer<::auvmap::Digest> digest_w_;
  std::vector<::auvmap::Measurement> measurements_;
  std::vector<::auvmap::MeasurementBatch> batches_;
  std::vector<::auvmap::RepairRequest> requests_;
  std::vector<::auvmap::Digest> digests_;
};

}  // namespace auvmap::dds
