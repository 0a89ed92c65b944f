#include "auvmap/agent/huxley_link.hpp"

#include <algorithm>
#include <cmath>

#include "auvmap/backseat/huxley.hpp"
#include "auvmap/common/format.hpp"

namespace auvmap::agent {
namespace hx = backseat::huxley;
using internal::FormatNumber;

namespace {
// The sentences the backseat reads, requested with BPLOG on connecting.
const char* const kLogged[] = {"ACK", "NVG", "NVR", "CTD", "CTL", "MIS", "SHT"};
}  // namespace

HuxleyLink::HuxleyLink(const LocalFrame& frame, HuxleyLinkConfig config, std::uint64_t last_sample_seq)
    : frame_(frame), c_(std::move(config)), next_seq_(last_sample_seq + 1) {}

double HuxleyLink::MissionTime(double time_of_day_s) const {
  double t = std::fmod(time_of_day_s - c_.mission_start_s, 86400.0);
  if (t < 0) t += 86400.0;
  return t;
}

void HuxleyLink::Reject(const std::string& why) {
  ++counters_.rejected;
  out_.rejects.push_back("vehicle " + std::to_string(c_.vehicle_id) + " frontseat: " + why);
}

std::vector<std::string> HuxleyLink::Connected(double now_s) {
  status_ = FrontseatStatus{};
  status_.connected = true;
  status_.heard_s = now_s;
  ++counters_.connects;
  out_.events.push_back({LogEvent::Level::kInfo, "frontseat link up (connection " + std::to_string(counters_.connects) + ")"});
  std::vector<std::string> lines;
  for (const char* s : kLogged) lines.push_back(hx::Format(hx::Log{s, true}));
  next_heartbeat_s_ = next_heartbeat_t_ = -1e9;  // a heartbeat at once
  return lines;
}

void HuxleyLink::Disconnected(double now_s) {
  if (!status_.connected) return;
  status_.connected = false;
  status_.backseat_control = false;
  out_.events.push_back({LogEvent::Level::kWarn, "frontseat link down at " + FormatNumber(now_s) + " s (wall)"});
}

void HuxleyLink::Receive(std::string_view line, double now_s) {
  ++counters_.lines;
  const backseat::ParsedSentence p = backseat::ParseSentence(line);
  if (!p.value) {
    Reject(p.error);
    return;
  }
  status_.heard_s = now_s;
  const backseat::Sentence& s = *p.value;
  const std::string a = s.address();
  if (a == "BFNVG") OnNavigation(s);
  else if (a == "BFNVR") OnVelocities(s);
  else if (a == "BFCTD") {
    if (c_.frontseat_ctd) OnSample(s);
  }
  else OnStatus(s);
}

void HuxleyLink::OnNavigation(const backseat::Sentence& s) {
  const auto n = hx::ParseNvg(s);
  if (!n.value) {
    Reject(n.error);
    return;
  }
  const double t = MissionTime(n.value->time_s);
  const double last = pending_ ? pending_->t_s : last_nav_ ? last_nav_->t_s : -1.0;
  if (t < last - 1e-9) {
    Reject("BFNVG at t = " + FormatNumber(t) + " s: before the last navigation (" + FormatNumber(last) +
           " s): out of order");
    return;
  }
  if (pending_) Finish(*pending_);  // no BFNVR came for it: the last velocities
  NavMessage m;
  m.vehicle_id = c_.vehicle_id;
  m.t_s = t;
  m.step = static_cast<std::uint64_t>(std::floor(t / c_.time_step_s + 1e-9));
  m.p_W = frame_.ToNed(n.value->lat_deg, n.value->lon_deg, n.value->depth_m);
  m.euler_rad = Vector3(n.value->roll_rad, n.value->pitch_rad, n.value->heading_rad);
  m.nu_B = last_nu_;
  pending_ = m;
  pending_quality_ = n.value->position_quality;
}

void HuxleyLink::OnVelocities(const backseat::Sentence& s) {
  const auto v = hx::ParseNvr(s);
  if (!v.value) {
    Reject(v.error);
    return;
  }
  const Vector3 v_W(v.value->v_north_m_s, v.value->v_east_m_s, v.value->v_down_m_s);
  const Vector3 e = pending_ ? pending_->euler_rad : last_nav_ ? last_nav_->euler_rad : Vector3::Zero();
  last_nu_.head<3>() = RotationZyx(e[0], e[1], e[2]).transpose() * v_W;
  last_nu_.tail<3>() = Vector3(v.value->roll_rate_rad_s, v.value->pitch_rate_rad_s, v.value->yaw_rate_rad_s);
  if (pending_ && std::abs(MissionTime(v.value->time_s) - pending_->t_s) < 1e-6) {
    pending_->nu_B = last_nu_;
    Finish(*pending_);
    pending_.reset();
  }
}

void HuxleyLink::Finish(NavMessage n) {
  if (!covariance_) covariance_.emplace(c_.navigation, n.p_W, n.t_s);
  covariance_->Advance(n.p_W, n.t_s);
  // A position the frontseat reports as a GNSS fix: its own filter took it.
  if (pending_quality_ == 1) covariance_->Fix(c_.navigation.gnss_sigma_m);
  // The vehicle's time per wall second, from the last two navigations (1
  // on a vehicle; a simulated one may run faster), for the payload CTD's
  // arrival stamps. The line being read came at status_.heard_s.
  const double wall = status_.heard_s;
  if (last_nav_ && wall > last_nav_wall_s_ + 1e-3 && n.t_s > last_nav_->t_s)
    clock_rate_ = std::clamp((n.t_s - last_nav_->t_s) / (wall - last_nav_wall_s_), 0.1, 100.0);
  last_nav_wall_s_ = wall;
  {
    const Vector3& e = n.euler_rad;
    recent_.push_back(RawNav{n.t_s, n.p_W, RotationZyx(e[0], e[1], e[2]) * n.nu_B.head<3>()});
    while (recent_.size() > 1 && recent_.front().t_s < n.t_s - 10.0) recent_.pop_front();
  }
  n.p_W.head<2>() -= covariance_->Correction();  // what our own fixes found of its error
  // Exactly symmetric (the propagation's rounding is not): the upper
  // triangle, as the measurement's check and the IDL's packing take it.
  n.p_cov = covariance_->Covariance().selfadjointView<Eigen::Upper>();
  previous_nav_ = last_nav_;
  last_nav_ = n;
  ++counters_.navs;
  out_.navs.push_back(n);
  if (out_.clock_steps.empty() || out_.clock_steps.back() != n.step) out_.clock_steps.push_back(n.step);
  PlaceSamples(false);
}

void HuxleyLink::OnSample(const backseat::Sentence& s) {
  const auto c = hx::ParseCtd(s);
  if (!c.value) {
    Reject(c.error);
    return;
  }
  samples_.push_back(PendingSample{MissionTime(c.value->sample_s), c.value->temperature_c});
  PlaceSamples(false);
}

// Samples up to the latest navigation are placed between the two
// navigations around them, or at the nearer one within the gap.
void HuxleyLink::PlaceSamples(bool all) {
  while (!samples_.empty() && last_nav_) {
    const PendingSample smp = samples_.front();
    if (!all && smp.t_s > last_nav_->t_s + 1e-9) break;  // wait for the navigation after it
    samples_.pop_front();
    OwnSample o;
    o.vehicle_id = c_.vehicle_id;
    o.t_s = smp.t_s;
    o.value = smp.value;
    o.noise_variance = c_.noise_variance;
    o.p_cov = last_nav_->p_cov;
    if (previous_nav_ && smp.t_s >= previous_nav_->t_s - 1e-9 && smp.t_s <= last_nav_->t_s + 1e-9 &&
        last_nav_->t_s > previous_nav_->t_s) {
      const double w = (smp.t_s - previous_nav_->t_s) / (last_nav_->t_s - previous_nav_->t_s);
      o.p_W = previous_nav_->p_W + w * (last_nav_->p_W - previous_nav_->p_W);
    } else {
      const NavMessage& near =
          previous_nav_ && std::abs(smp.t_s - previous_nav_->t_s) < std::abs(smp.t_s - last_nav_->t_s) ? *previous_nav_
                                                                                                          : *last_nav_;
      if (std::abs(smp.t_s - near.t_s) > c_.max_sample_gap_s) {
        Reject("BFCTD sample at t = " + FormatNumber(smp.t_s) + " s: no navigation within " +
               FormatNumber(c_.max_sample_gap_s) + " s (nearest at " + FormatNumber(near.t_s) + " s): not placed");
        continue;
      }
      o.p_W = near.p_W;
    }
    o.seq = next_seq_++;
    ++counters_.samples;
    out_.samples.push_back(o);
  }
}

void HuxleyLink::OnStatus(const backseat::Sentence& s) {
  const std::string a = s.address();
  if (a == "BFCTL") {
    const auto c = hx::ParseCtl(s);
    if (!c.value) return Reject(c.error);
    if (c.value->backseat_control != status_.backseat_control)
      out_.events.push_back({LogEvent::Level::kInfo, c.value->backseat_control
                                                         ? "the frontseat handed control to the backseat"
                                                         : "the frontseat took control back"});
    status_.backseat_control = c.value->backseat_control;
  } else if (a == "BFMIS") {
    const auto m = hx::ParseMis(s);
    if (!m.value) return Reject(m.error);
    status_.mission_running = m.value->running();
  } else if (a == "BFSHT") {
    status_.fault = "the frontseat shuts the payload down";
    out_.events.push_back({LogEvent::Level::kWarn, status_.fault});
  } else if (a == "BFACK") {
    const auto k = hx::ParseAck(s);
    if (!k.value) return Reject(k.error);
    if (k.value->acknowledged == "BPRMB" && k.value->status != hx::Ack::Status::kProcessed &&
        k.value->status != hx::Ack::Status::kPending)
      out_.events.push_back({LogEvent::Level::kWarn, "the frontseat did not take the setpoints: " + k.value->description});
    else if (k.value->acknowledged == "BPRMB" && !k.value->description.empty())
      out_.events.push_back({LogEvent::Level::kWarn, "the frontseat took the setpoints: " + k.value->description});
  }
}

void HuxleyLink::ReceiveSample(double value, double arrival_s) {
  if (!last_nav_) return Reject("CTD sample at " + FormatNumber(arrival_s) + " s (wall): no navigation yet to place it");
  if (!std::isfinite(value)) return Reject("CTD sample = " + FormatNumber(value) + ": must be a finite number");
  samples_.push_back(PendingSample{last_nav_->t_s + clock_rate_ * std::max(0.0, arrival_s - last_nav_wall_s_), value});
  PlaceSamples(false);
}

void HuxleyLink::ReceiveGnss(const GnssReading& fix) {
  const std::string what = "GNSS fix at " + FormatNumber(fix.time_of_day_s) + " s UTC";
  if (fix.mode < 2) return Reject(what + ": mode " + std::to_string(fix.mode) + ": must be a 2D or 3D fix (2, 3)");
  if (!(std::isfinite(fix.lat_deg) && std::abs(fix.lat_deg) <= 90.0 && std::isfinite(fix.lon_deg) &&
        std::abs(fix.lon_deg) <= 180.0))
    return Reject(what + ": position " + FormatNumber(fix.lat_deg) + ", " + FormatNumber(fix.lon_deg) +
                  ": must be a latitude and a longitude");
  if (recent_.empty() || !covariance_) return Reject(what + ": no navigation of the vehicle yet to fuse it with");
  const double t = MissionTime(fix.time_of_day_s);
  // The navigation nearest in time among the last 10 s (a fix may come a
  // little before or after the navigation of its instant).
  const RawNav* near = &recent_.back();
  for (const RawNav& r : recent_)
    if (std::abs(r.t_s - t) < std::abs(near->t_s - t)) near = &r;
  if (std::abs(t - near->t_s) > c_.max_sample_gap_s)
    return Reject(what + " (t = " + FormatNumber(t) + " s): no navigation within " + FormatNumber(c_.max_sample_gap_s) +
                  " s (nearest at " + FormatNumber(near->t_s) + " s)");
  if (near->p_W.z() > c_.navigation.gnss_max_depth_m)
    return Reject(what + ": the vehicle was at " + FormatNumber(near->p_W.z()) + " m, deeper than the antenna's " +
                  FormatNumber(c_.navigation.gnss_max_depth_m) + " m: not fused");
  // The frontseat's position at the fix's time (that navigation's, moved on
  // by its velocity) less the fix's.
  const Vector3 raw = near->p_W + near->v_W * (t - near->t_s);
  const Vector3 gnss = frame_.ToNed(fix.lat_deg, fix.lon_deg, 0.0);
  const double sigma = std::isfinite(fix.sigma_m) && fix.sigma_m > 0.0 ? fix.sigma_m : c_.navigation.gnss_sigma_m;
  covariance_->Observe((raw - gnss).head<2>(), sigma);
  ++counters_.gnss_fused;
}

VehicleArrivals HuxleyLink::Take() {
  VehicleArrivals out;
  std::swap(out, out_);
  out.frontseat = status_;
  return out;
}

std::vector<std::string> HuxleyLink::Outgoing(double now_s, const std::optional<Setpoints>& sp, bool ok,
                                              const std::string& status) {
  std::vector<std::string> lines;
  if (!status_.connected) return lines;
  const double tod = c_.mission_start_s + std::max(mission_t_s(), 0.0);
  // Due by the wall clock or by the vehicle's: a simulated frontseat
  // faster than real time counts its heartbeat timeout in its own time.
  if (now_s >= next_heartbeat_s_ || mission_t_s() >= next_heartbeat_t_) {
    lines.push_back(hx::Format(hx::Sts{tod, ok, status}));
    next_heartbeat_s_ = now_s + c_.heartbeat_period_s;
    next_heartbeat_t_ = mission_t_s() + c_.heartbeat_period_s;
    ++counters_.heartbeats;
  }
  if (sp) {
    hx::Rmb r;
    r.time_s = tod;
    r.heading_rad = sp->heading_rad;
    r.vertical = sp->depth_m;
    r.speed = sp->speed_m_s;
    lines.push_back(hx::Format(r));
    ++counters_.setpoints_sent;
  }
  return lines;
}

}  // namespace auvmap::agent
