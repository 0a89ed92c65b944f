#pragma once
/// \file
/// SimModem: the agent's acoustic modem in simulation, the simulator's
/// acoustic channel over DDS on the agent's participant. Out: the frames of
/// the agent's slots (auvmap/modem_tx); in: what its modem heard
/// (auvmap/modem_rx, the receptions addressed to this vehicle).
///
/// Thread safety: none; the agent's loop owns it.

#include <cstdint>
#include <vector>

#include "auvmap/agent/acoustic_path.hpp"
#include "auvmap/dds/participant.hpp"

namespace auvmap::agent::dds {

class SimModem {
 public:
  /// \pre the participant outlives the modem.
  SimModem(auvmap::dds::Participant& participant, std::uint16_t id);
  /// What this vehicle's modem heard since the last call.
  std::vector<ModemHeard> Take();
  void Send(const ModemSend& m);

 private:
  std::uint16_t id_;
  auvmap::dds::Writer<::auvmap::ModemFrame> tx_;
  auvmap::dds::Reader<::auvmap::ModemReception> rx_;
  std::uint64_t seq_ = 0;
};

}  // namespace auvmap::agent::dds
