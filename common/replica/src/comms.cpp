#include "auvmap/common/comms.hpp"

#include <algorithm>
#include <cmath>

namespace auvmap {

double LinkLoss(double distance_m, const CommsConfig& c) {
  if (!(distance_m < c.range_m)) return 1.0;
  const double x = distance_m / c.range_m;
  return std::clamp(c.loss_at_range * x * x, 0.0, 1.0);
}

LinkTable LinkTable::Compute(const std::vector<std::pair<std::uint16_t, Vector3>>& vehicles, const CommsConfig& c,
                             std::uint64_t step, double t_s) {
  LinkTable t;
  t.step = step;
  t.t_s = t_s;
  t.bandwidth_bytes_s = c.bandwidth_bytes_s;
  // With modems, the table is the IP path's: up or down (the acoustic
  // channel carries the rest, with its own losses).
  auto link = [&](std::uint16_t a, std::uint16_t b, const Vector3& pa, const Vector3& pb) {
    const double share = c.modem.enabled ? (c.IpUp(t_s, a, pa.z(), b, pb.z()) ? 0.0 : 1.0) : LinkLoss((pa - pb).norm(), c);
    t.loss[{a, b}] = share;
    t.loss[{b, a}] = share;
  };
  for (std::size_t i = 0; i < vehicles.size(); ++i) {
    for (std::size_t j = i + 1; j < vehicles.size(); ++j)
      link(vehicles[i].first, vehicles[j].first, vehicles[i].second, vehicles[j].second);
    if (c.has_shore) link(vehicles[i].first, kFieldServerId, vehicles[i].second, c.shore_m);
  }
  return t;
}

double LinkTable::Loss(std::uint16_t from, std::uint16_t to) const {
  const auto it = loss.find({from, to});
  return it == loss.end() ? 0.0 : it->second;
}

bool ReceiveGate::Admit(std::uint16_t from, std::size_t bytes, double t_s) {
  if (from == self_) return true;
  const double share = table_.Loss(from, self_);
  if (share > 0.0 && (share >= 1.0 || std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < share)) {
    ++lost_range_;
    return false;
  }
  const double rate = table_.bandwidth_bytes_s;
  if (rate > 0.0) {
    Bucket& b = buckets_[from];
    if (!b.started) {
      b = Bucket{rate, t_s, true};  // one second's burst to begin with
    } else if (t_s > b.t_s) {
      b.tokens = std::min(rate, b.tokens + rate * (t_s - b.t_s));
      b.t_s = t_s;
    }
    // A message is heard while the budget is not spent; a long one may
    // overdraw it (it takes its time on the channel), which keeps the
    // sender silent until the budget has refilled.
    if (b.tokens <= 0.0) {
      ++lost_bandwidth_;
      return false;
    }
    b.tokens -= static_cast<double>(bytes);
  }
  ++admitted_;
  return true;
}

}  // namespace auvmap
