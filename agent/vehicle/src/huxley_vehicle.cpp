#include "auvmap/agent/vehicle/huxley_vehicle.hpp"

#include <chrono>
#include <thread>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/host_port.hpp"

namespace auvmap::agent::vehicle {

namespace {
// With a payload CTD the frontseat's BFCTD are not the samples.
HuxleyLinkConfig SamplesFrom(HuxleyLinkConfig c, bool payload_ctd) {
  c.frontseat_ctd = !payload_ctd;
  return c;
}
}  // namespace

HuxleyEndpoint ParseHuxleyEndpoint(const std::string& option, const std::string& value) {
  const std::optional<HostPort> hp = ParseHostPort(value);
  if (!hp) throw InputError(option + " = " + value + ": must be HOST:PORT, PORT in [1, 65535]");
  HuxleyEndpoint e;
  e.host = hp->host;
  e.port = hp->port;
  return e;
}

HuxleyVehicle::HuxleyVehicle(const GeodeticOrigin& origin, HuxleyLinkConfig link, HuxleyEndpoint endpoint,
                             std::uint64_t last_sample_seq, std::unique_ptr<GpsdSource> gnss,
                             std::unique_ptr<SerialCtd> ctd)
    : frame_(origin),
      link_(frame_, SamplesFrom(std::move(link), ctd != nullptr), last_sample_seq),
      endpoint_(std::move(endpoint)),
      gnss_(std::move(gnss)),
      ctd_(std::move(ctd)) {}

std::string HuxleyVehicle::Describe() const {
  return "huxley (Bluefin payload interface) to " + endpoint_.host + ":" + std::to_string(endpoint_.port) +
         (gnss_ ? ", GNSS from " + gnss_->Describe() : "") + (ctd_ ? ", " + ctd_->Describe() : "");
}

void HuxleyVehicle::Wait(double timeout_s, bool) {
  std::vector<int> fds;
  if (tcp_ && tcp_->open()) fds.push_back(tcp_->fd());
  if (gnss_ && gnss_->fd() >= 0) fds.push_back(gnss_->fd());
  if (ctd_ && ctd_->fd() >= 0) fds.push_back(ctd_->fd());
  if (!fds.empty())
    WaitReadable(fds, timeout_s);
  else
    std::this_thread::sleep_for(std::chrono::duration<double>(timeout_s));
}

void HuxleyVehicle::ConnectIfDue(double now_s) {
  if ((tcp_ && tcp_->open()) || now_s < next_attempt_s_) return;
  next_attempt_s_ = now_s + endpoint_.reconnect_period_s;
  ++attempts_;
  std::string why;
  tcp_ = LineConnection::Connect(endpoint_.host, endpoint_.port, endpoint_.connect_timeout_s, &why);
  if (!tcp_) {
    if (why != last_failure_)  // said once, not at every attempt
      events_.push_back({LogEvent::Level::kWarn, "frontseat " + endpoint_.host + ":" + std::to_string(endpoint_.port) +
                                                     ": cannot connect (" + why + "); trying every " +
                                                     std::to_string(endpoint_.reconnect_period_s) + " s"});
    last_failure_ = why;
    return;
  }
  last_failure_.clear();
  Write(link_.Connected(now_s), now_s);
}

void HuxleyVehicle::Lost(double now_s, const std::string& why) {
  if (tcp_) tcp_->Close();
  tcp_.reset();
  if (!why.empty()) events_.push_back({LogEvent::Level::kWarn, "frontseat link: " + why});
  link_.Disconnected(now_s);
  next_attempt_s_ = now_s + endpoint_.reconnect_period_s;
}

void HuxleyVehicle::Write(const std::vector<std::string>& lines, double now_s) {
  for (const auto& line : lines)
    if (!tcp_ || !tcp_->Write(line)) return Lost(now_s, "the write failed");
}

VehicleArrivals HuxleyVehicle::Collect(double now_s) {
  ConnectIfDue(now_s);
  if (tcp_) {
    std::string why;
    for (const auto& line : tcp_->ReadLines(&why)) link_.Receive(line, now_s);
    for (const auto& cut : tcp_->TakeOverlong()) {
      ++overlong_;
      rejects_.push_back("frontseat line of more than " + std::to_string(LineConnection::kMaxLine) +
                         " characters cut off (" + cut.substr(0, 20) + "...): not a sentence");
    }
    if (!tcp_->open()) Lost(now_s, why.empty() ? "closed by the frontseat" : why);
  }
  if (gnss_) {
    std::vector<std::string> said;
    for (const GnssReading& fix : gnss_->Poll(now_s, said)) link_.ReceiveGnss(fix);
    for (auto& s : said) events_.push_back({LogEvent::Level::kInfo, std::move(s)});
  }
  if (ctd_) {
    std::vector<std::string> said;
    for (const CtdSample& smp : ctd_->Poll(now_s, rejects_, said)) link_.ReceiveSample(smp.value, smp.arrival_s);
    for (auto& s : said) events_.push_back({LogEvent::Level::kInfo, std::move(s)});
  }
  VehicleArrivals in = link_.Take();
  in.rejects.insert(in.rejects.end(), rejects_.begin(), rejects_.end());
  rejects_.clear();
  in.events.insert(in.events.begin(), events_.begin(), events_.end());
  events_.clear();
  return in;
}

void HuxleyVehicle::Send(const StepActions& a, double now_s, bool ok, const std::string& state) {
  std::optional<Setpoints> sp;
  if (a.command && a.command->setpoints) sp = a.command->setpoints;
  if (tcp_) Write(link_.Outgoing(now_s, sp, ok, state), now_s);
}

std::vector<std::string> HuxleyVehicle::Figures() const {
  const HuxleyCounters& c = link_.counters();
  return {"vehicle (huxley " + endpoint_.host + ":" + std::to_string(endpoint_.port) + "): connections " +
          std::to_string(c.connects) + " of " + std::to_string(attempts_) + " attempts, lines " + std::to_string(c.lines) +
          ", navigations " + std::to_string(c.navs) + ", samples " + std::to_string(c.samples) + ", rejected " +
          std::to_string(c.rejected + overlong_) + ", setpoints sent " + std::to_string(c.setpoints_sent) +
          ", heartbeats " + std::to_string(c.heartbeats) +
          (gnss_ ? "; GNSS reports " + std::to_string(gnss_->reports()) + ", fused " + std::to_string(c.gnss_fused) : "") +
          (ctd_ ? "; CTD lines " + std::to_string(ctd_->counters().lines) + ", samples " +
                      std::to_string(ctd_->counters().samples) + ", bad " + std::to_string(ctd_->counters().bad) +
                      ", partial " + std::to_string(ctd_->counters().partial)
                : "")};
}

}  // namespace auvmap::agent::vehicle
