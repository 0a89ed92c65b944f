#pragma once
/// \file
/// A simulated vehicle's frontseat behind Bluefin's payload interface
/// (Huxley, common backseat/huxley.hpp), as the simulator plays it for a
/// backseat on the other end of a TCP connection. Pure: the TCP server is
/// the simulator's adapter; times are mission seconds, sent on the wire as
/// the time of day from midnight (a mission of at most a day).
///
/// What it sends after each world step: BFNVG (the navigation estimate as
/// latitude and longitude on the scenario's geodetic origin, the pressure
/// depth, the true attitude; position quality 1 while a GNSS fix is
/// possible), BFNVR (the true velocities and rates), a BFCTD for each sample
/// of the step (temperature the sensor's reading; conductivity and pressure
/// derived: 4.29 S/m-class sea water, 10.05 kPa per metre), and BFCTL and
/// BFMIS on a change and every status_period_s. Requested sentences need no
/// BPLOG here: the frontseat sends them all (BPLOG is acknowledged).
///
/// Control. The backseat has control while the link is up, its heartbeat
/// (BPSTS) was heard within heartbeat_timeout_s, and no fault holds control
/// back; BFCTL says so at every change. A BPRMB (heading, depth and speed)
/// is taken while the backseat has control, held within the vehicle's
/// limits, and acknowledged processed; while it has not, it is
/// acknowledged "not processed" and not applied; another mode is "invalid".
/// Without control the vehicle flies its frontseat's own setpoints: it
/// holds the last heading, depth and speed (at the start those of its
/// launch at launch_speed_m_s).
///
/// Faults, on the mission clock (`kind@t` or `kind@t+duration`):
///   refuse@T+D   control is not handed over from T for D seconds;
///   takeback@T+D control is taken back at T (an abort) for D seconds;
///   drop@T       the connection is dropped at T (the backseat reconnects);
///   malformed@T  at T, one BFNVG with a wrong checksum and one with a
///                heading of 400 degrees;
///   stale@T      at T, one BFNVG stamped 5 s in the past (out of order).
///
/// Thread safety: none.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "auvmap/common/autopilot.hpp"
#include "auvmap/common/local_frame.hpp"
#include "auvmap/common/navigation.hpp"
#include "auvmap/simulator/world.hpp"

namespace auvmap::simulator {

struct FrontseatFault {
  enum class Kind { kRefuse, kTakeBack, kDrop, kMalformed, kStale };
  Kind kind = Kind::kDrop;
  double at_s = 0.0;
  double for_s = 0.0;  ///< refuse and takeback
};
const char* ToString(FrontseatFault::Kind k);

/// Parses a comma-separated list of faults. \throws InputError naming
/// `where`, the entry and the rule.
std::vector<FrontseatFault> ParseFrontseatFaults(const std::string& spec, const std::string& where);

struct FrontseatConfig {
  double heartbeat_timeout_s = 5.0;  ///< mission seconds without a BPSTS: control taken back
  double status_period_s = 5.0;      ///< BFCTL and BFMIS repeated this often
  double launch_speed_m_s = 1.5;     ///< the frontseat's own speed before the backseat commands
  std::vector<FrontseatFault> faults;
};

struct FrontseatCounters {
  std::uint64_t received = 0;       ///< lines from the backseat
  std::uint64_t malformed = 0;      ///< of them, not a valid sentence
  std::uint64_t heartbeats = 0;
  std::uint64_t setpoints_taken = 0;
  std::uint64_t setpoints_refused = 0;  ///< while the backseat had no control, or of another mode
  std::uint64_t clamped = 0;            ///< setpoints held within the limits
  std::uint64_t sent = 0;               ///< lines to the backseat
};

class FrontseatEmulator {
 public:
  /// \pre the frame outlives the emulator.
  FrontseatEmulator(int vehicle_id, const LocalFrame& frame, const AutopilotParams& limits, const Setpoints& launch,
                    FrontseatConfig config);

  /// The backseat connected / the connection closed, at mission time t_s.
  void Connected(double t_s);
  void Disconnected(double t_s);
  bool connected() const { return connected_; }

  /// One line from the backseat at mission time t_s; answers (BFACK) are
  /// queued for the next Step.
  void Receive(std::string_view line, double t_s);

  /// What the vehicle sends after a world step at mission time t_s.
  std::vector<std::string> Step(double t_s, const NavFix& nav, const VehicleState& truth,
                                const std::vector<SampleRecord>& samples);

  /// The setpoints the vehicle flies now (the backseat's while it has
  /// control, else the frontseat's own).
  const Setpoints& setpoints() const { return setpoints_; }
  bool backseat_control() const { return control_; }
  /// True once when a drop fault falls due: the adapter closes the link.
  bool TakeDrop();

  const FrontseatCounters& counters() const { return counters_; }
  /// What happened since the last call, for the log.
  std::vector<std::string> TakeLog();

 private:
  bool FaultHolds(FrontseatFault::Kind kind, double t_s) const;
  void UpdateControl(double t_s, std::vector<std::string>& out);
  void TakeSetpoints(const std::string& line, double t_s);
  void FaultLines(double t_s, const std::string& nvg, std::vector<std::string>& out);

  int id_;
  const LocalFrame& frame_;
  AutopilotParams limits_;
  FrontseatConfig c_;
  Setpoints setpoints_;
  bool connected_ = false, control_ = false;
  double last_heartbeat_s_ = -1e9, next_status_s_ = 0.0;
  std::vector<bool> fired_;  // per fault: its one-time action done
  bool drop_due_ = false;
  std::vector<std::string> pending_;  // acknowledgements for the next Step
  std::vector<std::string> log_;
  FrontseatCounters counters_;
};

}  // namespace auvmap::simulator
