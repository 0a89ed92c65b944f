#pragma once
/// \file
/// HuxleyVehicle: the `huxley` vehicle driver, a TCP client of the
/// vehicle's frontseat (Bluefin's payload interface, the vehicle as
/// server) around the pure HuxleyLink (agent/core). It connects, and after
/// the link drops connects again every reconnect_period_s, each attempt
/// bounded by connect_timeout_s so the agent's loop (and its gossip) goes
/// on meanwhile. Lines cut off for their length are rejects like bad
/// sentences. With a gpsd source, the payload's own GNSS fixes are fused
/// into the navigation (HuxleyLink::ReceiveGnss); with a serial CTD, its
/// samples are the vehicle's (HuxleyLink::ReceiveSample), the frontseat's
/// BFCTD ignored.
///
/// Thread safety: none; the agent's loop owns it.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "auvmap/agent/huxley_link.hpp"
#include "auvmap/agent/vehicle/gpsd_source.hpp"
#include "auvmap/agent/vehicle/serial_ctd.hpp"
#include "auvmap/agent/vehicle_driver.hpp"
#include "auvmap/common/line_socket.hpp"
#include "auvmap/common/local_frame.hpp"

namespace auvmap::agent::vehicle {

struct HuxleyEndpoint {
  std::string host = "127.0.0.1";
  int port = 29500;
  double connect_timeout_s = 0.2;
  double reconnect_period_s = 1.0;
};

/// `HOST:PORT` (a numeric IPv6 address in brackets). \throws InputError
/// naming `option`, the value and the rule.
HuxleyEndpoint ParseHuxleyEndpoint(const std::string& option, const std::string& value);

class HuxleyVehicle : public VehicleDriver {
 public:
  HuxleyVehicle(const GeodeticOrigin& origin, HuxleyLinkConfig link, HuxleyEndpoint endpoint,
                std::uint64_t last_sample_seq, std::unique_ptr<GpsdSource> gnss = nullptr,
                std::unique_ptr<SerialCtd> ctd = nullptr);

  std::string Describe() const override;
  void Wait(double timeout_s, bool nav_due) override;
  VehicleArrivals Collect(double now_s) override;
  void Send(const StepActions& a, double now_s, bool ok, const std::string& state) override;
  std::vector<std::string> Figures() const override;

  const HuxleyLink& link() const { return link_; }

 private:
  void ConnectIfDue(double now_s);
  void Write(const std::vector<std::string>& lines, double now_s);
  void Lost(double now_s, const std::string& why);

  LocalFrame frame_;
  HuxleyLink link_;
  HuxleyEndpoint endpoint_;
  std::optional<LineConnection> tcp_;
  std::unique_ptr<GpsdSource> gnss_;
  std::unique_ptr<SerialCtd> ctd_;  // the payload's CTD, in place of the frontseat's
  double next_attempt_s_ = -1e9;
  std::string last_failure_;
  std::vector<std::string> rejects_;  // overlong lines, for the next Collect
  std::vector<LogEvent> events_;
  std::uint64_t attempts_ = 0, overlong_ = 0;
};

}  // namespace auvmap::agent::vehicle
