#pragma once
/// \file
/// AgentPort: the agent's fleet side on DDS, around the pure AgentStep. It
/// owns one agent's participant (the sim vehicle driver, SimVehicle, uses
/// it too) and its fleet readers and writers, turns what arrived into
/// Arrivals (the comms gate applied, every sample converted and bounds
/// checked; what fails is handed on as a reject) and carries out a step's
/// StepActions on the topics (the plan and the status within the sending
/// budget); the command is the vehicle driver's. The journal is the app's: it writes own measurements before
/// Send publishes them.
///
/// Thread safety: none; the app's loop owns it.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "auvmap/agent/agent_step.hpp"
#include "auvmap/dds/gossip.hpp"
#include "auvmap/dds/participant.hpp"
#include "auvmap/dds/withdrawal_port.hpp"

namespace auvmap::agent::dds {

/// ::auvmap::NavEstimate -> NavMessage (numbers as they came; the core
/// checks them).
NavMessage FromIdl(const ::auvmap::NavEstimate& n);
OwnSample FromIdl(const ::auvmap::SensorSample& s);
::auvmap::AgentStatus ToIdl(const StatusReport& st);

using auvmap::dds::PortOptions;

class AgentPort {
 public:
  /// \throws InputError for a bad transport or missing security files.
  /// With a verifier (security on) the port also takes the fleet
  /// authority's withdrawals (WithdrawalPort) and hands the verified lists
  /// to the core.
  AgentPort(const Scenario& s, std::uint16_t id, const PortOptions& o, MeasurementVerifier* verifier);

  /// Everything the fleet sent, for the step at wall time now_s
  /// (clock_step: the mission's step, for the comms gate and the
  /// anti-entropy's clock; -1: none yet).
  Arrivals Collect(double now_s, long long clock_step);

  /// Publishes the own measurements (journaled already), the plan and the
  /// status.
  void Send(const StepActions& a);

  /// Answers the peers' repair requests from the log and sends the digest
  /// when due; returns what it refused.
  std::vector<std::string> Gossip(const Knowledge& k, double now_s);

  /// The last word: the status and the digest a few times (best effort),
  /// then the reliable writers' acknowledgements for up to 2 s.
  /// `wall()` is the process's monotonic time, read for each status.
  void LastWord(const AgentStep& core, const std::function<double()>& wall);

  /// The link's figures for the closing log.
  std::vector<std::string> Figures() const;
  const auvmap::dds::GossipPort& gossip() const { return gossip_; }
  auvmap::dds::Participant& participant() { return participant_; }

 private:
  void CollectPlans(Arrivals& in);
  void CollectStatuses(Arrivals& in);
  void CollectWeights(Arrivals& in);

  const Scenario& s_;
  std::uint16_t id_;
  auvmap::dds::Participant participant_;
  auvmap::dds::VehicleReaders<::auvmap::PlannedPath> plan_r_;
  auvmap::dds::Reader<::auvmap::MissionWeights> weights_r_;
  auvmap::dds::GossipPort gossip_;
  auvmap::dds::CommsGatePort comms_;
  std::optional<auvmap::dds::WithdrawalPort> withdrawals_;
  auvmap::dds::Writer<::auvmap::PlannedPath> plan_w_;
  auvmap::dds::Writer<::auvmap::AgentStatus> status_w_;
  auvmap::dds::VehicleReaders<::auvmap::AgentStatus> status_r_;
};

}  // namespace auvmap::agent::dds
