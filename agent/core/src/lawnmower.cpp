#include "auvmap/agent/lawnmower.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "auvmap/common/demand.hpp"

namespace auvmap::agent {
Lawnmower::Lawnmower(const Scenario& s, std::uint16_t id, const VehicleModel& model, GuidanceConfig g,
                     const FlowField* flow)
    : autopilot_(model), g_(g), id_(id), flow_(flow), ts_(s.planner.sample_time_s), horizon_(s.planner.horizon_steps) {
  const Grid3 grid = s.grid.ToGrid();
  step_n_ = grid.spacing().x();
  auto layer_of = [&](double z) {
    return std::clamp(static_cast<int>(std::floor((z - grid.origin().z()) / grid.spacing().z())), 0, grid.nz() - 1);
  };
  int my_layer = -1;
  for (const auto& v : s.vehicles)
    if (v.id == id) my_layer = layer_of(v.start_m.z());
  if (my_layer < 0) throw InputError("vehicle id " + std::to_string(id) + ": not a vehicle of the scenario");
  for (const auto& v : s.vehicles)
    if (layer_of(v.start_m.z()) == my_layer) mates_.push_back(v.id);
  std::sort(mates_.begin(), mates_.end());
  lo_ = grid.origin();
  hi_ = grid.max_corner();
  spacing_ = s.planner.lane_spacing_m;
  depth_ = grid.origin().z() + (my_layer + 0.5) * grid.spacing().z();
  speed_ = s.planner.cruise_speed_m_s;
  rpm_ = autopilot_.RpmFor(speed_);
  turn_diameter_ = TurningDiameter(model, rpm_);
  Build(mates_, nullptr);
}

void Lawnmower::Build(const std::vector<int>& live, const Vector3* from) {
  live_ = live;
  const auto rank = static_cast<double>(std::find(live.begin(), live.end(), id_) - live.begin());
  const double n = static_cast<double>(live.size());
  const double e0 = lo_.y() + (hi_.y() - lo_.y()) * rank / n, e1 = lo_.y() + (hi_.y() - lo_.y()) * (rank + 1.0) / n;
  const double n0 = lo_.x() + spacing_ / 2, n1 = hi_.x() - spacing_ / 2;
  std::vector<double> lanes;
  for (double e = e0 + spacing_ / 2; e < e1; e += spacing_) lanes.push_back(e);
  if (lanes.empty()) lanes.push_back(0.5 * (e0 + e1));
  // From a position (a re-split in mid-mission): the nearest lane first,
  // flown from its nearer end. Else the strip's first lane, northward.
  std::size_t cur = 0;
  bool north = true;
  if (from != nullptr) {
    for (std::size_t j = 1; j < lanes.size(); ++j)
      if (std::abs(lanes[j] - from->y()) < std::abs(lanes[cur] - from->y())) cur = j;
    north = std::abs(from->x() - n0) <= std::abs(from->x() - n1);
  }
  // Lane order: the nearest unflown lane at least a turning circle away
  // (a U-turn into the next lane would overshoot), else the farthest one.
  route_.clear();
  std::vector<bool> flown(lanes.size(), false);
  for (std::size_t lane = 0; lane < lanes.size(); ++lane) {
    flown[cur] = true;
    if (const auto span = WaterSpan(lanes[cur], n0, n1)) {
      route_.push_back(Vector3(north ? span->first : span->second, lanes[cur], depth_));
      route_.push_back(Vector3(north ? span->second : span->first, lanes[cur], depth_));
    }
    north = !north;
    std::size_t best = lanes.size(), far = lanes.size();
    for (std::size_t j = 0; j < lanes.size(); ++j) {
      if (flown[j]) continue;
      const double d = std::abs(lanes[j] - lanes[cur]);
      if (d >= 0.9 * turn_diameter_ && (best == lanes.size() || d < std::abs(lanes[best] - lanes[cur]))) best = j;
      if (far == lanes.size() || d > std::abs(lanes[far] - lanes[cur])) far = j;
    }
    if (best == lanes.size()) best = far;
    if (best == lanes.size()) break;
    cur = best;
  }
  if (route_.empty()) {  // the whole strip is land: its first lane as it is (the coast will stop the vehicle)
    route_.push_back(Vector3(n0, lanes.front(), depth_));
    route_.push_back(Vector3(n1, lanes.front(), depth_));
  }
  next_ = from != nullptr ? 0 : 1;
}

std::optional<std::pair<double, double>> Lawnmower::WaterSpan(double east, double n0, double n1) const {
  if (flow_ == nullptr) return std::make_pair(n0, n1);
  // The longest run of water along the lane, tested every grid cell, its
  // ends kept half a lane spacing off the coast.
  double best_lo = 0.0, best_hi = -1.0, run_lo = 0.0;
  bool in_run = false;
  const int n = std::max(1, static_cast<int>(std::ceil((n1 - n0) / step_n_)));
  for (int k = 0; k <= n; ++k) {
    const double x = n0 + (n1 - n0) * k / n;
    const bool water = flow_->IsWater(Vector3(x, east, depth_));
    if (water && !in_run) run_lo = x;
    if (water) {
      in_run = true;
      if (x - run_lo > best_hi - best_lo) best_lo = run_lo, best_hi = x;
    } else {
      in_run = false;
    }
  }
  const double lo = best_lo == n0 ? n0 : best_lo + spacing_ / 2;
  const double hi = best_hi == n1 ? n1 : best_hi - spacing_ / 2;
  if (!(hi > lo)) return std::nullopt;
  return std::make_pair(lo, hi);
}

bool Lawnmower::SetLive(const std::vector<int>& gone, const Vector3& p_W) {
  std::vector<int> live;
  for (int m : mates_)
    if (m == id_ || std::find(gone.begin(), gone.end(), m) == gone.end()) live.push_back(m);
  if (live == live_) return false;
  Build(live, &p_W);
  return true;
}

PlanOutput Lawnmower::Step(const Vector3& p, const Vector3& euler, const Vector6& nu) {
  PlanOutput out;
  // Advance to the next waypoint within acceptance or once passed.
  for (int guard = 0; guard < 4; ++guard) {
    const Vector3& a = route_[(next_ + route_.size() - 1) % route_.size()];
    const Vector3& b = route_[next_];
    const Eigen::Vector2d leg = (b - a).head<2>(), rel = (p - a).head<2>();
    const double len = leg.norm();
    const double along = len > 0 ? rel.dot(leg) / len : 0.0;
    if ((b - p).head<2>().norm() < g_.acceptance_m || along >= len) {
      next_ = (next_ + 1) % route_.size();
      continue;
    }
    break;
  }
  const Vector3& a = route_[(next_ + route_.size() - 1) % route_.size()];
  const Vector3& b = route_[next_];
  const Eigen::Vector2d leg = (b - a).head<2>();
  const double course = std::atan2(leg.y(), leg.x());
  const Eigen::Vector2d rel = (p - a).head<2>();
  const double cross = -std::sin(course) * rel.x() + std::cos(course) * rel.y();  // starboard of the leg
  const double chi_d = course - std::atan2(cross, g_.lookahead_m);
  out.command = autopilot_.Steer(euler, nu, p.z(), chi_d, b.z(), rpm_);
  out.setpoints = Setpoints{chi_d, b.z(), speed_};  // what it asks of the autopilot

  // The route ahead at cruise speed, for the peers.
  Vector3 q = p;
  std::size_t w = next_;
  for (int k = 0; k < horizon_; ++k) {
    double left = speed_ * ts_;
    while (left > 1e-9) {
      const Vector3 d = route_[w] - q;
      const double dist = d.head<2>().norm();
      if (dist <= left) {
        q = route_[w];
        left -= dist;
        w = (w + 1) % route_.size();
        if (dist < 1e-9 && route_.size() < 2) break;
      } else {
        q += d * (left / dist);
        left = 0.0;
      }
    }
    out.path.push_back(q);
  }
  out.state = "lane " + std::to_string(next_ / 2 + 1) + " of " + std::to_string((route_.size() + 1) / 2);
  return out;
}

PlanDecision Lawnmower::Decide(const PlanRequest& r, const FieldMap& /*map*/) {
  PlanDecision d;
  if (SetLive(r.gone, r.p_W)) {
    std::string who;
    for (int v : live_) who += (who.empty() ? "" : ", ") + std::to_string(v);
    char at[32];
    std::snprintf(at, sizeof at, "%.0f", r.t_s);
    d.events.push_back("lanes re-split among vehicles " + who + " at t = " + at + " s");
  }
  PlanOutput out = Step(r.p_W, r.euler, r.nu_B);
  d.command = out.command;
  d.setpoints = out.setpoints;
  d.path = std::move(out.path);
  d.state = std::move(out.state);
  return d;
}

std::string Lawnmower::Describe() const {
  char line[160];
  std::snprintf(line, sizeof line, "lawnmower: lanes %.1f m apart, %.0f rpm, turning diameter %.1f m", spacing_, rpm_,
                turn_diameter_);
  return line;
}

}  // namespace auvmap::agent
