#pragma once
/// \file
/// The backseat's side of Bluefin's payload interface (Huxley), pure: lines
/// in, what the vehicle said out as VehicleArrivals, and the lines to send.
/// The TCP client is the huxley driver's (agent/vehicle).
///
/// In: BFNVG becomes the navigation (latitude and longitude to NED on the
/// scenario's geodetic origin, the pressure depth), completed by the BFNVR
/// of the same time (world velocities into body axes, the rates); its
/// covariance is the backseat's dead-reckoning covariance over the track,
/// fixed where the frontseat reports a GNSS position. The mission's time is
/// the sentences' time of day less mission_start_s, and the clock's step
/// follows it (floor(t / time_step_s)). A BFNVG older than the last is out
/// of order and rejected. Each BFCTD is a sample of its own time, placed
/// between the navigations around it (linear in position, the later one's
/// covariance) and numbered on from the last sample seq; one farther than
/// max_sample_gap_s from any navigation is rejected, never placed at a
/// guess. The payload's own GNSS fixes (gpsd) are fused like the
/// simulator's: each one near a navigation of the vehicle at the surface
/// (within gnss_max_depth_m; the navigation nearest in time among the last
/// 10 s) updates the backseat's estimate of the
/// frontseat's error, and later navigations are corrected by it; a fix
/// without a 2D or 3D solution, far in time from any navigation, or while
/// the vehicle is deeper is a reject naming why. BFCTL, BFMIS and BFSHT make the frontseat's status; a BFACK that
/// did not take the setpoints is an event. A line that is not a valid
/// sentence is a reject naming why; sentences of other types are ignored.
///
/// Out: on connecting, BPLOG for each sentence it reads and a heartbeat;
/// then BPSTS every heartbeat_period_s of wall time or of the vehicle's
/// time, whichever comes first (a simulated vehicle may run faster than
/// real time), and BPRMB (heading, depth, speed)
/// for each command given.
///
/// Thread safety: none.

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "auvmap/agent/agent_step.hpp"
#include "auvmap/agent/vehicle_driver.hpp"
#include "auvmap/agent/vehicle_link.hpp"
#include "auvmap/backseat/nmea.hpp"
#include "auvmap/common/local_frame.hpp"
#include "auvmap/common/navigation.hpp"

namespace auvmap::agent {

struct HuxleyLinkConfig {
  int vehicle_id = 1;
  double time_step_s = 1.0;        ///< the scenario's control step
  double mission_start_s = 0.0;    ///< time of day (UTC s) of the mission's t = 0
  NavigationConfig navigation;     ///< the vehicle's navigation error, for the covariance
  double noise_variance = 0.01;    ///< the CTD temperature's R
  double heartbeat_period_s = 1.0; ///< wall s
  double max_sample_gap_s = 2.0;   ///< mission s
  /// The samples are the frontseat's BFCTD; false: the payload's own CTD
  /// (ReceiveSample), and BFCTD is ignored.
  bool frontseat_ctd = true;
};

struct HuxleyCounters {
  std::uint64_t lines = 0, navs = 0, samples = 0, rejected = 0, connects = 0, setpoints_sent = 0, heartbeats = 0;
  std::uint64_t gnss_fused = 0;
};

class HuxleyLink {
 public:
  /// Samples are numbered from last_sample_seq + 1 (after a restart: the
  /// journal's last). \pre the frame outlives the link.
  HuxleyLink(const LocalFrame& frame, HuxleyLinkConfig config, std::uint64_t last_sample_seq);

  /// The link came up: the lines to send first.
  std::vector<std::string> Connected(double now_s);
  void Disconnected(double now_s);
  /// One line from the frontseat at wall time now_s.
  void Receive(std::string_view line, double now_s);
  /// One fix of the payload's GNSS receiver.
  void ReceiveGnss(const GnssReading& fix);
  /// One sample of the payload's own CTD, read at wall time arrival_s: its
  /// mission time is the latest navigation's plus the wall time since that
  /// navigation came, in the vehicle's time (its rate from the last two
  /// navigations: 1 on a vehicle); a sample before any navigation is a
  /// reject.
  void ReceiveSample(double value, double arrival_s);
  /// What arrived since the last call (the frontseat's status always).
  VehicleArrivals Take();
  /// The heartbeat when due, and the setpoints when given.
  std::vector<std::string> Outgoing(double now_s, const std::optional<Setpoints>& setpoints, bool ok,
                                    const std::string& status);

  const FrontseatStatus& status() const { return status_; }
  const HuxleyCounters& counters() const { return counters_; }
  /// The mission time of the latest navigation (-1 before any).
  double mission_t_s() const { return last_nav_ ? last_nav_->t_s : -1.0; }

 private:
  struct PendingSample {
    double t_s;
    double value;
  };
  double MissionTime(double time_of_day_s) const;
  void Reject(const std::string& why);
  void OnNavigation(const backseat::Sentence& s);
  void OnVelocities(const backseat::Sentence& s);
  void OnSample(const backseat::Sentence& s);
  void OnStatus(const backseat::Sentence& s);
  void Finish(NavMessage n);
  void PlaceSamples(bool all);

  const LocalFrame& frame_;
  HuxleyLinkConfig c_;
  std::uint64_t next_seq_;
  FrontseatStatus status_;
  std::optional<NavMessage> pending_, last_nav_, previous_nav_;
  struct RawNav {
    double t_s;
    Vector3 p_W, v_W;  // the frontseat's own position and world velocity
  };
  std::deque<RawNav> recent_;  // the last 10 s, for the GNSS fixes' times
  double last_nav_wall_s_ = 0.0;             // wall time the latest navigation came
  double clock_rate_ = 1.0;                  // the vehicle's seconds per wall second
  int pending_quality_ = 0;
  Vector6 last_nu_ = Vector6::Zero();
  std::optional<DeadReckoningCovariance> covariance_;
  std::deque<PendingSample> samples_;
  double next_heartbeat_s_ = -1e9;  // wall s
  double next_heartbeat_t_ = -1e9;  // mission s
  VehicleArrivals out_;
  HuxleyCounters counters_;
};

}  // namespace auvmap::agent
