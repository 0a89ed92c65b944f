#include "auvmap/simulator/acoustic_channel.hpp"

#include <algorithm>

#include "auvmap/common/comms.hpp"
#include "auvmap/common/demand.hpp"

namespace auvmap::simulator {

AcousticChannel::AcousticChannel(const CommsConfig& comms, std::vector<std::uint16_t> members, std::uint64_t seed,
                                 std::vector<std::uint16_t> listeners)
    : comms_(comms), schedule_(comms, std::move(members)), listeners_(std::move(listeners)), rng_(seed) {}

bool AcousticChannel::Offer(std::uint16_t from, std::vector<std::uint8_t> bytes, double t_s) {
  ++counters_.offered;
  auto& q = queues_[from];
  if (!schedule_.Member(from) || q.size() >= kQueue) {
    ++counters_.queue_full;
    return false;
  }
  q.push_back(Queued{std::move(bytes), t_s});
  return true;
}

void AcousticChannel::Start(double t_s, const std::map<std::uint16_t, Vector3>& positions) {
  // Frames start in time order across the members, so draws and
  // collisions do not depend on the members' order.
  for (;;) {
    std::uint16_t who = 0;
    double first = 0.0;
    bool any = false;
    for (auto& [id, q] : queues_) {
      if (q.empty() || positions.find(id) == positions.end()) continue;
      const double idle = std::max(q.front().offered_s, busy_until_[id]);
      const double start = schedule_.NextSlot(id, idle);
      if (start <= t_s && (!any || start < first)) {
        who = id;
        first = start;
        any = true;
      }
    }
    if (!any) return;
    Transmission tx{who, first, first + schedule_.frame_s(), std::move(queues_[who].front().bytes)};
    queues_[who].pop_front();
    busy_until_[who] = tx.end_s;
    ++counters_.sent;
    const Vector3 p_s = positions.at(who);
    const std::size_t index = dropped_transmissions_ + transmissions_.size();
    for (const auto& [to, p_r] : positions) {
      if (to == who || (!schedule_.Member(to) &&
                        std::find(listeners_.begin(), listeners_.end(), to) == listeners_.end()))
        continue;
      const double d = (p_r - p_s).norm();
      const double delay = d / comms_.modem.sound_speed_m_s;
      const double share = LinkLoss(d, comms_);
      const bool lost = share >= 1.0 || (share > 0.0 && std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < share);
      arrivals_.push_back(Arrival{index, to, tx.start_s + delay, tx.end_s + delay, lost, d < comms_.range_m, false});
    }
    transmissions_.push_back(std::move(tx));
  }
}

Reception AcousticChannel::Judge(Arrival& a) {
  a.judged = true;
  const Transmission& tx = transmissions_[a.tx - dropped_transmissions_];
  Reception r{tx.from, a.to, tx.start_s, a.end_s, {}};
  if (a.lost_range) {
    ++counters_.lost_range;
    return r;
  }
  for (const Arrival& other : arrivals_)
    if (&other != &a && other.audible && other.to == a.to && other.begin_s < a.end_s && a.begin_s < other.end_s) {
      ++counters_.lost_collision;
      return r;
    }
  for (const Transmission& own : transmissions_)
    if (own.from == a.to && own.start_s < a.end_s && a.begin_s < own.end_s) {
      ++counters_.lost_half_duplex;
      return r;
    }
  ++counters_.delivered;
  r.bytes = tx.bytes;
  return r;
}

std::vector<Reception> AcousticChannel::Advance(double t_s, const std::map<std::uint16_t, Vector3>& positions) {
  Start(t_s, positions);
  // A reception that ended by t_s can meet no later frame: later ones
  // start after t_s and arrive later still.
  std::vector<Reception> out;
  std::vector<std::size_t> done;
  for (std::size_t i = 0; i < arrivals_.size(); ++i)
    if (arrivals_[i].end_s <= t_s && !arrivals_[i].judged) done.push_back(i);
  std::sort(done.begin(), done.end(), [&](std::size_t a, std::size_t b) {
    return arrivals_[a].end_s != arrivals_[b].end_s ? arrivals_[a].end_s < arrivals_[b].end_s
                                                    : arrivals_[a].to < arrivals_[b].to;
  });
  for (std::size_t i : done) {
    Reception r = Judge(arrivals_[i]);
    if (!r.bytes.empty()) out.push_back(std::move(r));
  }
  // Judged arrivals still matter to the collisions of those pending: keep
  // each until no pending arrival overlaps it.
  double earliest_pending = t_s;
  for (const Arrival& a : arrivals_)
    if (a.end_s > t_s) earliest_pending = std::min(earliest_pending, a.begin_s);
  arrivals_.erase(std::remove_if(arrivals_.begin(), arrivals_.end(),
                                 [&](const Arrival& a) { return a.end_s <= t_s && a.end_s <= earliest_pending; }),
                  arrivals_.end());
  // Transmissions no arrival refers to and that no pending reception can
  // overlap are forgotten.
  while (!transmissions_.empty()) {
    const std::size_t front = dropped_transmissions_;
    const bool referred = std::any_of(arrivals_.begin(), arrivals_.end(), [&](const Arrival& a) { return a.tx == front; });
    if (referred || transmissions_.front().end_s > earliest_pending) break;
    transmissions_.pop_front();
    ++dropped_transmissions_;
  }
  return out;
}

}  // namespace auvmap::simulator
