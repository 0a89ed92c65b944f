// Measurements held once, and a map that depends only on which measurements
// are held: any arrival order and delay gives the same checksum as the
// on-time definition; the anti-entropy bookkeeping of the log.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "auvmap/common/flow_field.hpp"
#include "auvmap/common/map_history.hpp"
#include "auvmap/common/measurement_log.hpp"

namespace auvmap {
namespace {

constexpr std::uint64_t kSeed = 20261214;

Grid3 Basin() { return Grid3({30, 30, 2}, Vector3(1, 1, 1), Vector3(0, 0, 2)); }

// With a flow uncertainty the map also carries the age of each cell's
// knowledge, which a replay must restore as well.
FieldMapConfig Config(double flow_uncertainty_m_s = 0.0) {
  FieldMapConfig c;
  c.prior_mean = 10.0;
  c.prior_variance = 1.0;
  c.process_noise = 1e-4;
  c.flow_uncertainty_m_s = flow_uncertainty_m_s;
  return c;
}

// Three vehicles' measurements over 60 steps of 1 s, at times inside each
// step, along wandering tracks, with correlated position covariances, of a
// field varying by `amplitude` along x.
std::vector<PointMeasurement> Fleet(int steps, double amplitude = 0.5) {
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<PointMeasurement> out;
  for (std::uint16_t origin = 1; origin <= 3; ++origin) {
    Vector3 p(5.0 + 7.0 * origin, 8.0, 2.5 + 0.5 * (origin % 2));
    for (int k = 1; k <= steps; ++k) {
      p += Vector3(0.6 * std::cos(0.1 * k + origin), 0.6 * std::sin(0.07 * k * origin), 0.0);
      PointMeasurement m;
      m.origin = origin;
      m.seq = static_cast<std::uint64_t>(k);
      m.t_s = k - 1 + 0.25 * origin;  // inside step k
      m.p_W = p;
      m.p_cov << 0.3, 0.1, 0.0, 0.1, 0.2, 0.0, 0.0, 0.0, 0.01;
      m.value = 10.0 + amplitude * std::sin(0.2 * p.x()) + 0.1 * (u(rng) - 0.5);
      m.noise_variance = 0.01;
      out.push_back(m);
    }
  }
  return out;
}

// The definition: step by step, each step's batch in canonical order.
std::uint64_t OnTimeChecksum(const std::vector<PointMeasurement>& all, const FlowField& flow, int steps,
                             const FieldMapConfig& config = Config()) {
  FieldMap map(Basin(), config);
  const FlowStep step(flow.OnFaces(Basin(), 0.0), 1.0, map.config());
  for (int k = 1; k <= steps; ++k) {
    map.Predict(step);
    std::vector<PointMeasurement> batch;
    for (const auto& m : all)
      if (m.t_s > k - 1 && m.t_s <= k) batch.push_back(m);
    map.UpdateBatch(batch);
  }
  return map.Checksum();
}

TEST(MapHistory, AnyArrivalOrderAndDelayGivesTheOnTimeMap) {
  // With a flow uncertainty, a field steep enough for it to tell.
  for (const double flow_uncertainty : {0.0, 0.1}) {
    SCOPED_TRACE(flow_uncertainty);
    const FieldMapConfig config = Config(flow_uncertainty);
    const SolidBodyRotation flow(15.0, 15.0, 0.02);
    constexpr int kSteps = 60;
    const std::vector<PointMeasurement> all = Fleet(kSteps, flow_uncertainty > 0.0 ? 5.0 : 0.5);
    const std::uint64_t expected = OnTimeChecksum(all, flow, kSteps, config);
    if (flow_uncertainty > 0.0) {
      EXPECT_NE(expected, OnTimeChecksum(all, flow, kSteps));  // it does tell
    }

    // A: every measurement in the step it was taken.
    // B: its own (origin 1) on time, the peers' 0 to 25 steps late, shuffled.
    // C: nothing until the end, then everything in reverse order.
    MapHistory a(Basin(), config, flow, 1.0), b(Basin(), config, flow, 1.0), c(Basin(), config, flow, 1.0);
    std::mt19937 rng(kSeed + 1);
    std::uniform_int_distribution<int> delay(0, 25);
    std::vector<std::pair<int, PointMeasurement>> b_inbox;
    for (const auto& m : all) {
      const int due = static_cast<int>(a.StepOf(m.t_s));
      b_inbox.push_back({m.origin == 1 ? due : due + delay(rng), m});
    }
    std::shuffle(b_inbox.begin(), b_inbox.end(), rng);
    for (int k = 0; k <= kSteps; ++k) {
      if (k > 0) {
        a.Advance();
        b.Advance();
        c.Advance();
      }
      for (const auto& m : all)
        if (static_cast<int>(a.StepOf(m.t_s)) == k) a.Add(m);
      for (const auto& [when, m] : b_inbox)
        if (when == k || (k == kSteps && when > kSteps)) b.Add(m);
    }
    for (auto it = all.rbegin(); it != all.rend(); ++it) c.Add(*it);
    EXPECT_EQ(a.map().Checksum(), expected);
    EXPECT_EQ(b.map().Checksum(), expected);
    EXPECT_EQ(c.map().Checksum(), expected);
    EXPECT_GT(b.replays(), 10u);
  }
}

// Deferred replays: the late measurements of each step's pass applied with
// one replay give the same map, bit for bit, as one replay each.
TEST(MapHistory, DeferredReplaysGiveTheSameMapWithOneReplayAPass) {
  const SolidBodyRotation flow(15.0, 15.0, 0.02);
  constexpr int kSteps = 60;
  const std::vector<PointMeasurement> all = Fleet(kSteps);
  const std::uint64_t expected = OnTimeChecksum(all, flow, kSteps + 25);
  MapHistory each(Basin(), Config(), flow, 1.0), deferred(Basin(), Config(), flow, 1.0);
  std::mt19937 rng(kSeed + 2);
  std::uniform_int_distribution<int> delay(0, 25);
  std::vector<std::pair<int, PointMeasurement>> inbox;
  for (const auto& m : all) inbox.push_back({static_cast<int>(each.StepOf(m.t_s)) + delay(rng), m});
  std::shuffle(inbox.begin(), inbox.end(), rng);
  for (int k = 0; k <= kSteps + 25; ++k) {
    if (k > 0) {
      each.Advance();
      deferred.Advance();
    }
    deferred.Defer();
    for (const auto& [when, m] : inbox)
      if (when == k) {
        each.Add(m);
        deferred.Add(m);
      }
    deferred.Settle();
    EXPECT_EQ(deferred.map().Checksum(), each.map().Checksum()) << "step " << k;
  }
  EXPECT_EQ(deferred.map().Checksum(), expected);
  EXPECT_LE(deferred.replays(), static_cast<std::uint64_t>(kSteps + 26));  // at most one a pass
  EXPECT_LT(2 * deferred.replays(), each.replays());
}

TEST(MapHistory, FutureMeasurementsWaitForTheirStep) {
  const UniformFlow still(Vector3::Zero());
  MapHistory h(Basin(), Config(), still, 1.0);
  PointMeasurement m;
  m.origin = 1;
  m.seq = 1;
  m.t_s = 2.5;
  m.p_W = Vector3(10.5, 10.5, 2.5);
  m.p_cov = Matrix3::Identity() * 0.01;
  m.value = 12.0;
  m.noise_variance = 0.01;
  const std::uint64_t prior = h.map().Checksum();
  EXPECT_EQ(h.Add(m).kind, HistoryAdd::kPending);
  EXPECT_EQ(h.map().Checksum(), prior);
  h.Advance();
  h.Advance();
  EXPECT_EQ(h.map().Checksum(), prior);  // predictions of a uniform prior in still water
  h.Advance();                            // step 3 holds t = 2.5
  EXPECT_NE(h.map().Checksum(), prior);
  EXPECT_EQ(h.StepOf(0.0), 0u);
  EXPECT_EQ(h.StepOf(3.0), 3u);
  EXPECT_EQ(h.StepOf(3.0 + 1e-12), 3u);
  EXPECT_EQ(h.StepOf(3.01), 4u);
}

// A measurement of any age is replayed at its own step: one arriving
// 10,000 steps late gives the map it would have given on time, bit for bit,
// for the cost of about its lateness in predictions.
TEST(MapHistory, AMeasurementTenThousandStepsLateGivesTheOnTimeMap) {
  const SolidBodyRotation flow(15.0, 15.0, 0.02);
  constexpr int kLate = 10000, kSteps = kLate + 20;
  const std::vector<PointMeasurement> all = Fleet(10);
  const PointMeasurement& late = all[4];  // of step 5
  MapHistory on_time(Basin(), Config(), flow, 1.0), held_back(Basin(), Config(), flow, 1.0);
  HistoryResult r;
  for (int k = 0; k <= kSteps; ++k) {
    if (k > 0) {
      on_time.Advance();
      held_back.Advance();
    }
    for (const auto& m : all) {
      if (static_cast<int>(on_time.StepOf(m.t_s)) != k) continue;
      on_time.Add(m);
      if (&m != &late) held_back.Add(m);
    }
    if (k == 5 + kLate) r = held_back.Add(late);
  }
  EXPECT_EQ(r.kind, HistoryAdd::kReplayed);
  EXPECT_EQ(r.step, 5u);
  EXPECT_GE(r.replayed_steps, static_cast<std::uint64_t>(kLate));
  EXPECT_LE(r.replayed_steps, static_cast<std::uint64_t>(kLate * (1.0 + 4.0 / 16.0) + 10));
  EXPECT_EQ(held_back.map().Checksum(), on_time.map().Checksum());
  EXPECT_NE(held_back.map().Checksum(), MapHistory(Basin(), Config(), flow, 1.0).map().Checksum());
}

// The latest checkpoint at or before step `at`.
std::uint64_t CheckpointBefore(const std::vector<std::uint64_t>& steps, std::uint64_t at) {
  return *std::prev(std::upper_bound(steps.begin(), steps.end(), at));
}

// The checkpoints thin out with age: after 3600 steps about
// 1 + R + (R/2) log2(T / (R u)) of them, step 0's among them, and one
// within about 4 a / R + u steps before any age a; within a memory bound
// fewer and farther apart, with the same maps.
TEST(MapHistory, CheckpointsThinOutWithAgeAndFitTheirMemory) {
  const SolidBodyRotation flow(15.0, 15.0, 0.02);
  constexpr std::uint64_t kSteps = 3600;
  MapHistory h(Basin(), Config(), flow, 1.0);
  for (std::uint64_t k = 0; k < kSteps; ++k) h.Advance();
  const std::vector<std::uint64_t> steps = h.checkpoint_steps();
  EXPECT_EQ(steps.front(), 0u);
  EXPECT_EQ(steps.back(), kSteps);
  EXPECT_LE(h.checkpoints(), 1u + 16u + 8u * 5u);  // log2(3600 / 160) < 5
  EXPECT_GE(h.checkpoints(), 16u + 8u * 4u);
  for (std::uint64_t age = 1; age <= kSteps; ++age) {
    const std::uint64_t at = kSteps - age;
    EXPECT_LE(at - CheckpointBefore(steps, at), 4 * age / 16 + 10) << "age " << age;
  }
  const std::size_t one = h.checkpoint_bytes() / h.checkpoints();
  EXPECT_EQ(one, Basin().size() * 2 * sizeof(double));  // 16 bytes per cell

  // Ten checkpoints' memory: the spacing widens, the maps stay the same.
  MapHistoryConfig tight;
  tight.max_bytes = 10 * one;
  MapHistory small(Basin(), Config(), flow, 1.0, tight), roomy(Basin(), Config(), flow, 1.0);
  const std::vector<PointMeasurement> all = Fleet(40);
  for (std::uint64_t k = 0; k <= 600; ++k) {
    if (k > 0) {
      small.Advance();
      roomy.Advance();
    }
    EXPECT_LE(small.checkpoint_bytes(), tight.max_bytes);
    if (k == 600)
      for (const auto& m : all) {  // every one late, in reverse
        small.Add(m);
        roomy.Add(m);
      }
  }
  EXPECT_LE(small.checkpoints(), 10u);
  EXPECT_GT(small.spacing_unit(), 10u);
  EXPECT_EQ(small.checkpoint_steps().front(), 0u);
  EXPECT_EQ(small.map().Checksum(), roomy.map().Checksum());
}

TEST(MeasurementLog, HoldsEachOnceAndTracksContiguousProgress) {
  MeasurementLog log;
  const auto all = Fleet(10);
  for (const auto& m : all) {
    if (m.seq != 4 || m.origin != 2) {
      EXPECT_EQ(log.Add(m), LogInsert::kNew);
    }
  }
  EXPECT_EQ(log.Add(all[0]), LogInsert::kDuplicate);
  PointMeasurement forged = all[0];
  forged.value += 1.0;
  EXPECT_EQ(log.Add(forged), LogInsert::kConflict);
  EXPECT_EQ(log.Find(all[0].origin, all[0].seq)->value, all[0].value);  // the first stays
  PointMeasurement zero = all[0];
  zero.seq = 0;
  EXPECT_EQ(log.Add(zero), LogInsert::kBadSeq);
  EXPECT_EQ(log.size(), 29u);
  EXPECT_EQ(log.Contiguous(1), 10u);
  EXPECT_EQ(log.Contiguous(2), 3u);
  EXPECT_EQ(log.Highest(2), 10u);
  EXPECT_EQ(log.Contiguous(9), 0u);
  EXPECT_EQ(log.Progress(), (std::vector<OriginSeq>{{1, 10, 10}, {2, 3, 10}, {3, 10, 10}}));
  log.Add(all[10 + 3]);  // origin 2, seq 4 closes the gap
  EXPECT_EQ(log.Contiguous(2), 10u);
}

TEST(MeasurementLog, MissingRangesReachPastAPeersGapsToWhatItHolds) {
  // A relay holding 1-3 and 6-10 of origin 1 (its digest: contiguous 3,
  // highest 10): a log with 1-2 asks for 3-10, and the relay's answer is
  // what it holds of that.
  MeasurementLog relay, log;
  const auto all = Fleet(10);
  for (const auto& m : all)
    if (m.origin == 1 && m.seq != 4 && m.seq != 5) relay.Add(m);
  for (const auto& m : all)
    if (m.origin == 1 && m.seq <= 2) log.Add(m);
  const auto progress = relay.Progress();
  ASSERT_EQ(progress, (std::vector<OriginSeq>{{1, 3, 10}}));
  const auto ask = log.Missing(progress, 64, 2048);
  ASSERT_EQ(ask, (std::vector<SeqSpan>{{1, 3, 10}}));
  EXPECT_EQ(relay.Range(ask[0], 100).size(), 6u);  // 3 and 6-10
  // Without the highest seq (an older digest), only up to the prefix.
  EXPECT_EQ(log.Missing({{1, 3}}, 64, 2048), (std::vector<SeqSpan>{{1, 3, 3}}));
}

TEST(MeasurementLog, MissingRangesAreTheGapsBoundedInCountAndNumber) {
  MeasurementLog log;
  const auto all = Fleet(20);
  for (const auto& m : all)
    if (m.origin == 1 && (m.seq <= 5 || (m.seq >= 9 && m.seq <= 12))) log.Add(m);
  // The peer holds origin 1 to 20 and origin 3 to 4.
  const std::vector<OriginSeq> peer = {{1, 20}, {3, 4}};
  EXPECT_EQ(log.Missing(peer, 10, 1000), (std::vector<SeqSpan>{{1, 6, 8}, {1, 13, 20}, {3, 1, 4}}));
  EXPECT_EQ(log.Missing(peer, 1, 1000), (std::vector<SeqSpan>{{1, 6, 8}}));
  EXPECT_EQ(log.Missing(peer, 10, 5), (std::vector<SeqSpan>{{1, 6, 8}, {1, 13, 14}}));
  EXPECT_TRUE(log.Missing({{1, 5}}, 10, 100).empty());
  const auto got = log.Range({1, 4, 10}, 100);
  ASSERT_EQ(got.size(), 4u);  // 4, 5, 9, 10
  EXPECT_EQ(got[2].seq, 9u);
  EXPECT_EQ(log.Range({1, 1, 20}, 3).size(), 3u);
}

}  // namespace
}  // namespace auvmap
