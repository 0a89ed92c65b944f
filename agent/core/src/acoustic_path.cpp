#include "auvmap/agent/acoustic_path.hpp"

#include <algorithm>
#include <cmath>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/format.hpp"

namespace auvmap::agent {

acoustic::LinkConfig AcousticPath::Paced(acoustic::LinkConfig c, const acoustic::ModemSchedule& schedule) {
  // On a slow channel plans and digests would take every slot: at most one
  // own slot in four for plans and one in eight for digests.
  c.plan_interval_s = std::max(c.plan_interval_s, 4.0 * schedule.cycle_s());
  c.digest_interval_s = std::max(c.digest_interval_s, 8.0 * schedule.cycle_s());
  return c;
}

AcousticPath::AcousticPath(const Scenario& s, std::uint16_t id)
    : id_(id),
      schedule_(s.comms, acoustic::ModemMembers(s)),
      config_(Paced(acoustic::LinkConfigFor(s), schedule_)),
      link_(id, config_) {
  AUVMAP_DEMAND(schedule_.Member(id));
}

void AcousticPath::SetPlan(double t0_s, double ts_s, const std::vector<Vector3>& path) {
  if (path.empty()) return;
  // Up to 8 points evenly along the path, its end among them.
  const std::size_t n = std::min<std::size_t>(8, path.size());
  const std::size_t every = n > 1 ? (path.size() - 1 + (n - 2)) / (n - 1) : 1;
  acoustic::PlanSummary p;
  p.t0_s = t0_s;
  p.spacing_s = ts_s * static_cast<double>(every);
  for (std::size_t i = 0; i < path.size(); i += every) p.waypoints_W.push_back(path[i]);
  plan_ = std::move(p);
}

void AcousticPath::HeardOnIp(std::uint16_t vehicle, double t_s) {
  double& last = ip_heard_s_[vehicle];
  last = std::max(last, t_s);
}

bool AcousticPath::AllOnIp(double t_s) const {
  for (std::uint16_t v : schedule_.members()) {
    if (v == id_) continue;
    const auto heard = ip_heard_s_.find(v);
    if (heard == ip_heard_s_.end() || t_s - heard->second > kIpHeardS) return false;
  }
  return true;
}

std::optional<ModemSend> AcousticPath::SendIfDue(double t_s, double dt_s, const MeasurementLog& log) {
  const double slot = schedule_.NextSlot(id_, std::max(t_s, next_slot_from_));
  if (slot >= t_s + dt_s) return std::nullopt;
  next_slot_from_ = slot + 0.5 * schedule_.slot_s();  // the next one found is the next cycle's
  if (AllOnIp(t_s)) {
    ++counters_.slots_quiet;
    return std::nullopt;
  }
  auto frame = link_.NextFrame(slot, log, plan_);
  if (!frame) return std::nullopt;
  return ModemSend{slot, std::move(*frame)};
}

acoustic::LinkArrivals AcousticPath::Receive(const ModemHeard& heard) { return link_.Receive(heard.bytes, heard.t_s); }

std::optional<std::string> AcousticPath::CheckBound(const PointMeasurement& q, const PointMeasurement& exact) {
  ++counters_.bound_checks;
  const acoustic::QuantisationBounds b = acoustic::BoundsOf(
      config_.quantisation.exact, config_.quantisation.position_step_m(), config_.quantisation.value_shift,
      exact.noise_variance);
  const double dp = (q.p_W - exact.p_W).cwiseAbs().maxCoeff();
  const double dt = std::abs(q.t_s - exact.t_s), dv = std::abs(q.value - exact.value);
  if (dp <= b.position_m && dt <= b.time_s && dv <= b.value) return std::nullopt;
  ++counters_.bound_misses;
  return "measurement[origin " + std::to_string(exact.origin) + ", seq " + std::to_string(exact.seq) +
         "]: its quantised copy was off by " + internal::FormatNumber(dt) + " s, " + internal::FormatNumber(dp) +
         " m and " + internal::FormatNumber(dv) + ": the bounds are " + internal::FormatNumber(b.time_s) + " s, " +
         internal::FormatNumber(b.position_m) + " m and " + internal::FormatNumber(b.value);
}

}  // namespace auvmap::agent
