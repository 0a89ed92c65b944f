#include "auvmap/simulator/dds/sim_port.hpp"

#include <algorithm>
#include <chrono>

#include <spdlog/spdlog.h>

#include "auvmap/common/atomic_file.hpp"
#include "auvmap/common/comms.hpp"
#include "auvmap/common/security_files.hpp"
#include "auvmap/dds/convert.hpp"

namespace auvmap::simulator::dds {
namespace {

// A rejected command is logged; a flood of them is thinned so the log stays
// readable (every one is counted).
void LogVerdict(const CommandResult& r) {
  static std::uint64_t n = 0;
  ++n;
  if (n <= 20 || n % 100 == 0) spdlog::warn("{}: {}", ToString(r.verdict), r.message);
}

std::string LinksJson(const LinkTable& table, std::uint64_t k, double t_s) {
  std::string j = "{\"step\": " + std::to_string(k) + ", \"t_s\": " + std::to_string(t_s) +
                  ", \"bandwidth_bytes_s\": " + std::to_string(table.bandwidth_bytes_s) + ", \"links\": [";
  bool first = true;
  for (const auto& [pair, share] : table.loss) {
    j += (first ? "" : ", ") + std::string("[") + std::to_string(pair.first) + ", " + std::to_string(pair.second) + ", " +
         std::to_string(share) + "]";
    first = false;
  }
  return j + "]}\n";
}

}  // namespace

SimulatorPort::SimulatorPort(const Scenario& s, int domain, auvmap::dds::TransportProfile transport,
                             const std::string& security, std::string links_file)
    : participant_(domain, "auvmap-sim", transport, 0.0, 0, auvmap::dds::Security{security, security::kSimIdentity},
                   auvmap::dds::MissionProcesses(s.vehicles.size())),
      clock_w_(participant_.MakeWriter<::auvmap::Clock>()),
      truth_w_(participant_.MakeWriter<::auvmap::TruthSnapshot>()),
      links_w_(s.comms.enabled ? std::make_optional(participant_.MakeWriter<::auvmap::CommsLinks>()) : std::nullopt),
      links_file_(std::move(links_file)) {
  const bool modems = s.comms.enabled && s.comms.modem.enabled;
  for (const VehicleConfig& v : s.vehicles) {
    const auto id = static_cast<std::uint16_t>(v.id);
    const std::string own = auvmap::dds::VehiclePartition(id);
    nav_w_.emplace(id, participant_.MakeWriter<::auvmap::NavEstimate>(own));
    sample_w_.emplace(id, participant_.MakeWriter<::auvmap::SensorSample>(own));
    inbox_.emplace(id, VehicleInbox{participant_.MakeReader<::auvmap::ActuatorCommand>(own),
                                    participant_.MakeReader<::auvmap::SetpointCommand>(own),
                                    modems ? std::make_optional(participant_.MakeReader<::auvmap::ModemFrame>(own))
                                           : std::nullopt});
  }
  if (modems) {
    for (const auto& [id, box] : inbox_)
      modem_w_.emplace(id, participant_.MakeWriter<::auvmap::ModemReception>(auvmap::dds::VehiclePartition(id)));
    if (s.comms.has_shore)
      modem_w_.emplace(kFieldServerId, participant_.MakeWriter<::auvmap::ModemReception>(
                                           auvmap::dds::VehiclePartition(kFieldServerId)));
    frame_bytes_ = static_cast<std::size_t>(s.comms.modem.frame_bytes);
  }
}

bool SimulatorPort::Foreign(std::uint16_t named, std::uint16_t partition, const char* what) {
  const std::string why =
      auvmap::dds::WrongPartition(what, std::string(what) == "modem frame" ? "sender_id" : "vehicle_id", named, partition);
  if (why.empty()) return false;
  ++foreign_commands_;
  if (foreign_commands_ <= 20 || foreign_commands_ % 100 == 0) spdlog::warn("{}", why);
  return true;
}

void SimulatorPort::DrainModems(AcousticChannel& channel, double t_s) {
  std::vector<::auvmap::ModemFrame> in;
  for (auto& [id, box] : inbox_) {
    if (!box.modem) continue;
    std::vector<::auvmap::ModemFrame> frames;
    box.modem->TakeAll(frames);
    for (auto& f : frames)
      if (!Foreign(f.sender_id(), id, "modem frame")) in.push_back(std::move(f));
  }
  for (const auto& f : in) {
    std::string why;
    if (!channel.schedule().Member(f.sender_id()))
      why = "sender_id = " + std::to_string(f.sender_id()) + ": has no modem in the scenario";
    else if (f.data().size() != frame_bytes_)
      why = "data: " + std::to_string(f.data().size()) + " bytes: frames are " + std::to_string(frame_bytes_) + " bytes";
    else if (!channel.Offer(f.sender_id(), f.data(), t_s))
      why = "the modem's queue is full";
    if (why.empty()) continue;
    ++modem_rejects_;
    if (modem_rejects_ <= 20 || modem_rejects_ % 100 == 0)
      spdlog::warn("modem frame {} of {} refused: {}", f.seq(), f.sender_id(), why);
  }
}

void SimulatorPort::PublishReceptions(const std::vector<Reception>& heard) {
  for (const Reception& r : heard) {
    const auto w = modem_w_.find(r.to);
    if (w == modem_w_.end()) continue;  // no modem of the scenario
    ::auvmap::ModemReception m;
    m.receiver_id(r.to);
    m.sender_id(r.from);
    m.sent_s(r.sent_s);
    m.t_s(r.t_s);
    m.data(r.bytes);
    w->second.Write(m);
  }
}

void SimulatorPort::SetStep(const World& world, const std::vector<NavFix>& navs, bool lockstep) {
  const std::uint64_t k = world.step();
  clock_msg_ = MakeClock(k, world.t(), world.dt(), lockstep);
  navs_.clear();
  for (std::size_t i = 0; i < world.size(); ++i) navs_.push_back(MakeNav(world.id(i), k, world.t(), navs[i], world.truth(i)));
}

void SimulatorPort::Announce() {
  clock_w_.Write(clock_msg_);
  for (const auto& n : navs_) nav_w_.at(n.vehicle_id()).Write(n);
}

void SimulatorPort::PublishSamples(const std::vector<SampleRecord>& samples, std::uint64_t step) {
  for (const SampleRecord& r : samples) {
    const ::auvmap::SensorSample m = ToIdl(r, step);
    sample_w_.at(m.vehicle_id()).Write(m);
  }
}

void SimulatorPort::PublishTruth(std::uint64_t step, double t_s, const Grid3& map_grid, const std::vector<double>& truth) {
  truth_w_.Write(MakeTruth(step, t_s, map_grid, truth));
}

void SimulatorPort::PublishLinks(const World& world, const CommsConfig& comms) {
  if (!links_w_) return;
  std::vector<std::pair<std::uint16_t, Vector3>> at;
  for (std::size_t i = 0; i < world.size(); ++i)
    at.emplace_back(static_cast<std::uint16_t>(world.id(i)), world.truth(i).eta.head<3>());
  const LinkTable table = LinkTable::Compute(at, comms, world.step(), world.t());
  links_w_->Write(auvmap::dds::ToIdl(table));
  if (links_file_.empty()) return;
  std::string why;
  if (!WriteFileAtomically(links_file_, LinksJson(table, world.step(), world.t()), &why) && !links_warned_) {
    spdlog::warn("auvmap-sim: --links: {} (the link table is still published)", why);
    links_warned_ = true;
  }
}

void SimulatorPort::Wait(double seconds) {
  // Either topic's command ends the wait: one is waited on in slices of
  // 2 ms, the other looked at between them.
  using Clock = std::chrono::steady_clock;
  const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  if (inbox_.empty()) return;
  for (;;) {
    for (auto& [id, box] : inbox_)
      if (box.setpoints.Wait(0.0) || box.actuators.Wait(0.0)) return;
    const double left = std::chrono::duration<double>(until - Clock::now()).count();
    if (left <= 0.0 || inbox_.begin()->second.actuators.Wait(std::min(left, 0.002))) return;
  }
}

void SimulatorPort::Drain(const World& world, CommandBoard& board) {
  std::vector<ReceivedCommand> inbox;
  for (auto& [id, box] : inbox_) {
    std::vector<::auvmap::ActuatorCommand> actuators;
    box.actuators.TakeAll(actuators);
    for (const auto& c : actuators)
      if (!Foreign(c.vehicle_id(), id, "actuator command")) inbox.push_back(FromIdl(c));
    std::vector<::auvmap::SetpointCommand> setpoints;
    box.setpoints.TakeAll(setpoints);
    for (const auto& c : setpoints)
      if (!Foreign(c.vehicle_id(), id, "setpoint command")) inbox.push_back(FromIdl(c));
  }
  for (const ReceivedCommand& c : inbox) {
    const auto i = world.IndexOf(static_cast<int>(c.vehicle_id));
    const bool was_live = i && board.live(*i);
    const CommandResult r = board.Offer(c, world.step());
    if (!r.message.empty()) LogVerdict(r);
    if (i && !was_live && board.live(*i)) spdlog::info("vehicle {} is back at step {}", c.vehicle_id, world.step());
  }
}

bool SimulatorPort::WaitForAcks(double seconds) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  auto left = [&] { return std::max(0.0, std::chrono::duration<double>(deadline - Clock::now()).count()); };
  bool acked = clock_w_.WaitForAcks(left());
  for (auto& [id, w] : nav_w_) acked = w.WaitForAcks(left()) && acked;
  for (auto& [id, w] : sample_w_) acked = w.WaitForAcks(left()) && acked;
  acked = truth_w_.WaitForAcks(left()) && acked;
  for (auto& [id, w] : modem_w_) acked = w.WaitForAcks(left()) && acked;
  return acked;
}

}  // namespace auvmap::simulator::dds
