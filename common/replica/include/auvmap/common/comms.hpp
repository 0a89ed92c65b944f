#pragma once
/// \file
/// The comms model: which messages a link between two vehicles (or a
/// vehicle and the shore station) loses, as users of marine simulators
/// expect of acoustic links: limited by range, with loss growing with
/// distance, and a sending budget per vehicle.
///
/// - Loss of a link of length d: loss_at_range * (d / range_m)^2 within
///   range, everything beyond it (an acoustic modem's packet error rate
///   grows with the spreading and absorption loss; the square is a simple,
///   smooth stand-in with a hard edge at the modem's range). Links are
///   symmetric. Without a shore position the shore's links are lossless.
/// - Bandwidth: each vehicle may send bandwidth_bytes_s per simulated
///   second, with one second's worth of burst; what a receiver hears beyond
///   that budget is lost (the channel is shared, so every receiver sees the
///   same budget of the sender). A message longer than the budget left
///   still goes through, overdrawing it: it takes its time on the channel
///   and the sender is silent until the budget has refilled.
///
/// With acoustic modems (comms.modem) the table describes the IP path
/// only: a link's share is 0 while CommsConfig::IpUp holds for its ends
/// (both at the surface, or a full-link window) and 1 otherwise, when the
/// acoustic channel (simulator acoustic_channel.hpp) carries what the
/// fleet shares at the modems' rate.
///
/// The simulator computes the link table from the true positions every step
/// (LinkTable::Compute) and publishes it; in a single-host run each
/// receiver's ReceiveGate applies it to what it takes from DDS, and on
/// netns hosts the launcher turns it into nftables rules. The anti-entropy
/// repairs what is lost once the vehicles are in range again.
///
/// Thread safety: none.

#include <cstddef>
#include <cstdint>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "auvmap/common/frames.hpp"
#include "auvmap/common/scenario.hpp"

namespace auvmap {

/// The share of messages lost on a link of this length.
double LinkLoss(double distance_m, const CommsConfig& c);

struct LinkTable {
  std::uint64_t step = 0;
  double t_s = 0.0;
  double bandwidth_bytes_s = 0.0;  ///< 0: unlimited
  std::map<std::pair<std::uint16_t, std::uint16_t>, double> loss;  ///< (from, to) -> share

  /// Every ordered pair of the vehicles, and of each vehicle and the shore
  /// (id kFieldServerId) when the config places it.
  static LinkTable Compute(const std::vector<std::pair<std::uint16_t, Vector3>>& vehicles, const CommsConfig& c,
                           std::uint64_t step, double t_s);
  /// The share from -> to loses; 0 for a pair the table does not hold.
  double Loss(std::uint16_t from, std::uint16_t to) const;
};

/// One receiver's gate: admits or loses each message it takes.
class ReceiveGate {
 public:
  ReceiveGate(std::uint16_t self, std::uint64_t seed) : self_(self), rng_(seed) {}

  void SetLinks(LinkTable table) { table_ = std::move(table); }
  const LinkTable& links() const { return table_; }
  bool active() const { return !table_.loss.empty() || table_.bandwidth_bytes_s > 0.0; }

  /// True to deliver a message of `bytes` from `from` at simulated time
  /// t_s; false when the link loses it (at random, by its share) or the
  /// sender is over its budget. Messages from itself always pass.
  bool Admit(std::uint16_t from, std::size_t bytes, double t_s);

  std::uint64_t admitted() const { return admitted_; }
  std::uint64_t lost_to_range() const { return lost_range_; }
  std::uint64_t lost_to_bandwidth() const { return lost_bandwidth_; }

 private:
  struct Bucket {
    double tokens = 0.0, t_s = 0.0;
    bool started = false;
  };
  std::uint16_t self_;
  std::mt19937_64 rng_;
  LinkTable table_;
  std::map<std::uint16_t, Bucket> buckets_;
  std::uint64_t admitted_ = 0, lost_range_ = 0, lost_bandwidth_ = 0;
};

}  // namespace auvmap
