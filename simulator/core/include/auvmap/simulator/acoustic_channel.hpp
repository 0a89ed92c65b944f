#pragma once
/// \file
/// AcousticChannel: the ocean between the fleet's modems (the comms model's
/// ModemConfig). Each member's modem holds up to kQueue frames and sends
/// the first when the schedule lets it (ModemSchedule: its next TDMA slot,
/// or at once with ALOHA while it is idle). A frame sent at t0 by a modem
/// at p_s occupies [t0, t0 + T] on the channel (T = FrameSeconds()) and
/// reaches a member at p_r during
///
///     [t0 + d / c, t0 + T + d / c],    d = |p_r - p_s|, c = sound speed,
///
/// (positions taken when the frame starts: a vehicle moves millimetres
/// while sound crosses a basin). It is heard there unless
///   - the packet is lost on the way: with probability LinkLoss(d) (the
///     comms model's loss, growing with range, all of it beyond range_m);
///   - it collides: another frame's reception from within range_m overlaps
///     it at that member (both are lost there);
///   - the member's own modem is sending during any part of it (half
///     duplex).
/// A frame is delivered when its reception ends, with that time.
///
/// Determinism: one random stream (the scenario seed), draws in start
/// order and then in member order, so the same offers at the same times
/// give the same deliveries.
///
/// Thread safety: none.

#include <cstdint>
#include <deque>
#include <map>
#include <random>
#include <vector>

#include "auvmap/acoustic/schedule.hpp"
#include "auvmap/common/scenario.hpp"

namespace auvmap::simulator {

struct Reception {
  std::uint16_t from = 0, to = 0;
  double sent_s = 0.0;  ///< the frame's start
  double t_s = 0.0;     ///< the end of its reception
  std::vector<std::uint8_t> bytes;
};

struct ChannelCounters {
  std::uint64_t offered = 0, queue_full = 0, sent = 0, delivered = 0;
  std::uint64_t lost_range = 0, lost_collision = 0, lost_half_duplex = 0;
};

class AcousticChannel {
 public:
  static constexpr std::size_t kQueue = 2;

  /// `members` send and hear; `listeners` (a shore gateway) only hear.
  /// \pre comms.modem.enabled; members not empty.
  AcousticChannel(const CommsConfig& comms, std::vector<std::uint16_t> members, std::uint64_t seed,
                  std::vector<std::uint16_t> listeners = {});

  const acoustic::ModemSchedule& schedule() const { return schedule_; }

  /// Queues a frame at t_s; false (counted) when the member is not on the
  /// medium or its queue is full.
  bool Offer(std::uint16_t from, std::vector<std::uint8_t> bytes, double t_s);

  /// Moves the channel to t_s with the modems' positions (a modem without
  /// one neither sends nor hears): starts every queued frame whose
  /// time has come, and returns the receptions that ended by t_s, in time
  /// order.
  std::vector<Reception> Advance(double t_s, const std::map<std::uint16_t, Vector3>& positions);

  const ChannelCounters& counters() const { return counters_; }

 private:
  struct Queued {
    std::vector<std::uint8_t> bytes;
    double offered_s = 0.0;
  };
  struct Transmission {
    std::uint16_t from = 0;
    double start_s = 0.0, end_s = 0.0;
    std::vector<std::uint8_t> bytes;
  };
  struct Arrival {
    std::size_t tx = 0;  // index in transmissions_
    std::uint16_t to = 0;
    double begin_s = 0.0, end_s = 0.0;
    bool lost_range = false;
    bool audible = true;  // within range_m: it can collide with another
    bool judged = false;  // delivered or lost already (kept for later collisions)
  };
  void Start(double t_s, const std::map<std::uint16_t, Vector3>& positions);
  Reception Judge(Arrival& a);

  CommsConfig comms_;
  acoustic::ModemSchedule schedule_;
  std::vector<std::uint16_t> listeners_;
  std::mt19937_64 rng_;
  std::map<std::uint16_t, std::deque<Queued>> queues_;
  std::map<std::uint16_t, double> busy_until_;
  std::deque<Transmission> transmissions_;  // recent ones, oldest first
  std::size_t dropped_transmissions_ = 0;   // how many were forgotten at the front
  std::vector<Arrival> arrivals_;           // not yet judged
  ChannelCounters counters_;
};

}  // namespace auvmap::simulator
