#pragma once
/// \file
/// GpsdSource: the payload computer's GNSS receiver through gpsd (libgps,
/// gpsd's JSON watch protocol on TCP). Each TPV report with a position
/// becomes a GnssReading (UTC time of day, latitude, longitude, the fix's
/// mode); its sigma is the receiver's own per-axis deviation from its
/// latest GST report (NMEA GST: at most 1.5 s older; gpsd sends it after
/// the epoch's TPV), when the receiver sends them, else unknown (the
/// navigation's gnss_sigma_m is used). It connects, and after gpsd goes
/// away connects again every reconnect_period_s.
///
/// Thread safety: none; the agent's loop owns it.

#include <memory>
#include <string>
#include <vector>

#include "auvmap/agent/vehicle_link.hpp"

namespace auvmap::agent::vehicle {

class GpsdSource {
 public:
  /// `HOST:PORT` of gpsd (port 2947 by convention). \throws InputError
  /// naming `option` for a malformed address.
  GpsdSource(const std::string& option, const std::string& address, double reconnect_period_s = 1.0);
  ~GpsdSource();
  GpsdSource(const GpsdSource&) = delete;
  GpsdSource& operator=(const GpsdSource&) = delete;

  /// Every fix gpsd reported since the last call, at wall time now_s;
  /// `events` gets what changed with the link (connected, lost).
  std::vector<GnssReading> Poll(double now_s, std::vector<std::string>& events);
  /// gpsd's socket while connected, else -1 (for waiting).
  int fd() const;
  std::string Describe() const { return "gpsd " + host_ + ":" + port_; }
  std::uint64_t reports() const { return reports_; }

 private:
  struct Link;
  void Connect(double now_s, std::vector<std::string>& events);
  std::string host_, port_;
  double reconnect_period_s_;
  double next_attempt_s_ = -1e9;
  bool said_failure_ = false;
  std::unique_ptr<Link> link_;
  std::uint64_t reports_ = 0;
};

}  // namespace auvmap::agent::vehicle
