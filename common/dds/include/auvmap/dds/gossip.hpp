#pragma once
/// \file
/// GossipPort: the DDS half of the gossip that every participant holding
/// measurements runs, the agents and the field server alike. Each loop:
///
///   1. Take(wall): the measurements and repair batches that arrived, converted
///      (malformed messages come back as reject reasons); the caller checks
///      and holds them, persisting before or after as it must;
///   2. Answer(log, wall): answers the repair requests addressed to this
///      participant (or to anyone) from its log, asks for what a peer's
///      digest shows it lacks (AntiEntropy decides, within its traffic
///      bounds), and returns the peers' digests for whoever records them;
///   3. Publish() its own measurements, DigestIfDue() its own digest.
///
/// The anti-entropy keeps the mission's time (SetMissionTime, a
/// GossipClock) where a clock runs, so its intervals are simulated seconds
/// at any pace; the times the calls take are wall seconds.
///
/// Thread safety: none; one port per participant and thread.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "auvmap/common/anti_entropy.hpp"
#include "auvmap/common/comms.hpp"
#include "auvmap/common/field_map.hpp"
#include "auvmap/common/measurement_log.hpp"
#include "auvmap/common/scenario.hpp"
#include "auvmap/common/signing.hpp"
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

/// The anti-entropy settings for a scenario: the defaults, except that
/// beyond 16 vehicles the digest interval grows with the fleet (the
/// fleet's digests a second stay those of 16), and under the comms model's
/// sending budget a repair answer is kept to a quarter of a second's
/// budget (a long batch would silence the sender on a slow acoustic
/// channel).
AntiEntropyConfig AntiEntropyFor(const Scenario& s);

class GossipPort {
 public:
  GossipPort(Participant& participant, std::uint16_t self, AntiEntropyConfig config = {});

  /// The comms model's receive gate (single-host runs): what the gate
  /// loses at simulated time sim_t_s is dropped here, before anything
  /// sees it, and counted by the gate. Null: everything passes.
  void SetGate(ReceiveGate* gate, double sim_t_s) {
    gate_ = gate;
    gate_t_ = sim_t_s;
  }
  /// Whether the gate (if any) lets this sample of `from` through.
  template <typename T>
  bool Admit(std::uint16_t from, const T& sample) {
    return gate_ == nullptr || !gate_->active() || gate_->Admit(from, WireBytes(sample), gate_t_);
  }

  /// This participant's sending budget (the comms model's bandwidth, bytes
  /// per simulated second; 0: none), paced by the simulated time of
  /// SetGate. Own measurements always go (they overdraw the budget: the
  /// fleet must not lose them); digests, repair answers and what the owner
  /// sends through SpendOn go only while the budget is not spent, and are
  /// skipped otherwise (a later digest, plan or status replaces them; a
  /// requester asks again).
  void SetBudget(double bytes_s) { budget_ = bytes_s; }
  double budget() const { return budget_; }
  /// False (and nothing spent) when the budget is spent, unless `always`;
  /// else spends.
  bool Spend(std::size_t bytes, bool always = false);
  template <typename T>
  bool SpendOn(const T& sample) {
    return budget_ <= 0.0 || Spend(WireBytes(sample));
  }
  std::uint64_t skipped_for_budget() const { return skipped_; }
  /// Bytes sent within the budget (its samples' serialized sizes).
  std::uint64_t bytes_spent() const { return spent_; }

  /// With a verifier (security on), every measurement taken, live or in a
  /// repair batch, must carry its origin's valid signature; any other is
  /// dropped here, before a map, a journal or the store sees it, counted
  /// and reported in the arrivals' rejects. \pre the verifier outlives
  /// the port.
  void SetVerifier(const MeasurementVerifier* v) { verifier_ = v; }
  std::uint64_t forged() const { return forged_; }
  /// Measurements dropped for a key the fleet's authority withdrew.
  std::uint64_t withdrawn() const { return withdrawn_; }

  /// The mission's clock read t_s at wall time wall_s (see GossipClock).
  void SetMissionTime(double t_s, double wall_s) { clock_.Mission(t_s, wall_s); }

  /// What arrived, at wall time wall_s.
  GossipArrivals Take(double wall_s);
  /// Answers requests and digests at wall time wall_s; appends malformed
  /// ones to `rejects`.
  std::vector<PeerDigest> Answer(const MeasurementLog& log, double wall_s, std::vector<std::string>& rejects);
  void Publish(const PointMeasurement& own);
  /// Publishes this participant's digest when one is due at wall time wall_s
  /// (the map's checksum, a pass over every cell, only then).
  void DigestIfDue(double wall_s, std::uint64_t step, const FieldMap& map, const MeasurementLog& log);
  /// Publishes it now (the last one before leaving: digests are best
  /// effort, so send it a few times).
  void DigestNow(std::uint64_t step, std::uint64_t checksum, const MeasurementLog& log);
  /// Waits (at most `seconds` each) for the readers to acknowledge the last
  /// measurements and answers.
  void Flush(double seconds);

  const AntiEntropy& anti_entropy() const { return gossip_; }

 private:
  std::uint16_t self_;
  ReceiveGate* gate_ = nullptr;
  const MeasurementVerifier* verifier_ = nullptr;
  std::uint64_t forged_ = 0, withdrawn_ = 0;
  /// False (counted, the reason in rejects) for a measurement that fails
  /// the verifier.
  bool Authentic(const PointMeasurement& m, std::uint16_t from, std::vector<std::string>& rejects);
  double gate_t_ = 0.0;
  void Refill();
  double budget_ = 0.0, tokens_ = 0.0, tokens_t_ = -1.0;
  std::uint64_t skipped_ = 0, spent_ = 0;
  GossipClock clock_;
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

/// The comms model for one participant: its sending budget on `gossip`
/// (set once), and the receiving end, which follows auvmap/links and gates
/// `gossip` by it. The gate is off (nothing subscribed, nothing lost)
/// unless the scenario's comms model is on and the gate is wanted
/// (single-host runs; on netns hosts the network rules apply the same
/// table instead).
class CommsGatePort {
 public:
  CommsGatePort(Participant& participant, const Scenario& s, std::uint16_t self, bool wanted, GossipPort& gossip);
  /// Takes the latest table and gates the port at simulated time t_s (the
  /// budget's clock too); appends malformed tables to `rejects`.
  void Update(double t_s, std::vector<std::string>& rejects);
  bool on() const { return reader_.has_value(); }
  /// "admitted N, lost to range M, lost to bandwidth K".
  std::string Summary() const;

 private:
  GossipPort& gossip_;
  ReceiveGate gate_;
  std::optional<Reader<::auvmap::CommsLinks>> reader_;
  std::vector<::auvmap::CommsLinks> in_;
};

/// How a process on the fleet's links (an agent, the field server) opens
/// its participant: the domain, the transport, the test transport's loss,
/// whether the scenario's comms model gates what it takes, and DDS Security.
struct PortOptions {
  int domain = 0;
  std::string transport = "default";
  double link_loss = 0.0;
  bool comms_gate = true;
  std::string security;  ///< the directory `auvmap certs` wrote (empty: off)
};

/// The lines a process logs at its end about its links: what the comms
/// model's gate lost, what the budget made it skip, what the test transport
/// dropped (only those that apply).
std::vector<std::string> LinkFigures(const Participant& participant, const GossipPort& gossip,
                                     const CommsGatePort& comms);

}  // namespace auvmap::dds
