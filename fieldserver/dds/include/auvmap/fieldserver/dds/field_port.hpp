#pragma once
/// \file
/// FieldServerPort: the field server's DDS side around FieldServerCore. It
/// owns the participant's readers and writers, feeds the core what arrived
/// (the comms gate applied, every sample converted and bounds-checked; what
/// fails is counted by the core as a reject), answers the fleet's repair
/// requests and publishes the operator's weights and its digest. With a
/// shore gateway on the acoustic medium it takes what the gateway's modem
/// heard (auvmap/modem_rx).
///
/// Thread safety: none; the app's loop owns it.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "auvmap/dds/gossip.hpp"
#include "auvmap/dds/participant.hpp"
#include "auvmap/dds/withdrawal_port.hpp"
#include "auvmap/fieldserver/field_server_core.hpp"

namespace auvmap::fieldserver::dds {

/// ::auvmap::AgentStatus -> the row the core keeps (checksum fields unset).
AgentRow FromIdl(const ::auvmap::AgentStatus& st);

using auvmap::dds::PortOptions;

/// What the port took this round that the app also passes on (the store,
/// the live view).
struct Taken {
  std::vector<PointMeasurement> fresh;  ///< new measurements, held by the core already
  std::vector<PlanRow> plans;
  std::vector<AgentRow> statuses;       ///< the rows as updated
  bool weights_adopted = false;         ///< the fleet's topic brought newer weights
  /// The fleet authority's withdrawals newly honoured (verified; held by
  /// the core already).
  std::vector<WithdrawalList> withdrawals;
};

class FieldServerPort {
 public:
  /// \throws InputError for a bad transport or missing security files.
  /// With a verifier (security on) it also takes and publishes the fleet
  /// authority's withdrawals (WithdrawalPort).
  FieldServerPort(const Scenario& s, const PortOptions& o, MeasurementVerifier* verifier);

  /// Waits at most 20 ms for the next clock.
  void Wait();
  /// Takes everything that arrived into the core, in the order the map
  /// needs: the clock, the measurements, the repair answers to give (and
  /// the digests they bring), plans, statuses, truth and weights. The
  /// mission's step sets the comms gate and the anti-entropy's clock.
  Taken Collect(FieldServerCore& core, double now_s);
  /// Publishes weights (the operator's, or at the start the kept ones for
  /// agents that join late).
  void PublishWeights(const mission::MissionWeights& w);
  /// The operator's withdrawal files: checked, honoured by the verifier and
  /// the core, published. Needs security on.
  auvmap::dds::WithdrawalPort::Offer PublishWithdrawals(FieldServerCore& core, const std::string& signed_list,
                                                        const std::string& crl);
  /// The digest, when due.
  void DigestIfDue(const Knowledge& k, double now_s);
  /// The reliable writers' acknowledgements, for up to `seconds`.
  void Flush(double seconds) { gossip_.Flush(seconds); }
  std::vector<std::string> Figures() const;
  /// The repair requests this participant sent, and the measurements its
  /// repair answers carried.
  std::uint64_t repair_requests() const { return gossip_.anti_entropy().requests_sent(); }
  std::uint64_t repair_answers() const { return gossip_.anti_entropy().measurements_answered(); }

 private:
  void CollectPlans(FieldServerCore& core, Taken& taken);
  void CollectStatuses(FieldServerCore& core, Taken& taken);
  void CollectTruth(FieldServerCore& core);
  void CollectWeights(FieldServerCore& core, Taken& taken);

  const Scenario& s_;
  auvmap::dds::Participant participant_;
  auvmap::dds::Reader<::auvmap::Clock> clock_r_;
  auvmap::dds::VehicleReaders<::auvmap::PlannedPath> plan_r_;
  auvmap::dds::VehicleReaders<::auvmap::AgentStatus> status_r_;
  auvmap::dds::Reader<::auvmap::TruthSnapshot> truth_r_;
  auvmap::dds::GossipPort gossip_;
  auvmap::dds::CommsGatePort comms_;
  auvmap::dds::Writer<::auvmap::MissionWeights> weights_w_;
  auvmap::dds::Reader<::auvmap::MissionWeights> weights_r_;
  std::optional<auvmap::dds::Reader<::auvmap::ModemReception>> modem_r_;  // the shore gateway's modem
  std::optional<auvmap::dds::WithdrawalPort> withdrawals_;
};

}  // namespace auvmap::fieldserver::dds
