#include "auvmap/agent/dds/sim_modem.hpp"

namespace auvmap::agent::dds {

SimModem::SimModem(auvmap::dds::Participant& participant, std::uint16_t id)
    : id_(id),
      tx_(participant.MakeWriter<::auvmap::ModemFrame>(auvmap::dds::VehiclePartition(id))),
      rx_(participant.MakeReader<::auvmap::ModemReception>(auvmap::dds::VehiclePartition(id))) {}

std::vector<ModemHeard> SimModem::Take() {
  std::vector<::auvmap::ModemReception> in;
  rx_.TakeAll(in);
  std::vector<ModemHeard> out;
  for (const auto& r : in) {
    if (r.receiver_id() != id_) continue;  // another vehicle's modem
    out.push_back(ModemHeard{r.t_s(), r.data()});
  }
  return out;
}

void SimModem::Send(const ModemSend& m) {
  ::auvmap::ModemFrame f;
  f.sender_id(id_);
  f.seq(++seq_);
  f.t_s(m.slot_s);
  f.data(m.frame);
  tx_.Write(f);
}

}  // namespace auvmap::agent::dds
