// The agent's knowledge: checks with messages, each measurement held once,
// sequence numbers continued after a restart, and anti-entropy that makes
// three agents on a line (A - B - C, A never hears C) and through a
// partition hold the same measurements and the same map.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "auvmap/common/config_files.hpp"
#include "auvmap/common/knowledge.hpp"
#include "auvmap/common/anti_entropy.hpp"

namespace auvmap {
namespace {

Scenario Small() {
  return ParseScenario(R"(
name: small
duration_s: 60
grid: {cells: [30, 30, 2], origin_m: [0, 0, 2]}
map: {prior_mean: 10, prior_variance: 1, process_noise: 1.0e-4}
flow: {kind: uniform, velocity_m_s: [0.1, 0.05, 0]}
vehicles:
  - {id: 1, start_m: [5, 5, 2.5]}
  - {id: 2, start_m: [5, 15, 2.5]}
  - {id: 3, start_m: [5, 25, 2.5]}
)");
}

PointMeasurement Good(std::uint16_t origin, std::uint64_t seq) {
  PointMeasurement m;
  m.origin = origin;
  m.seq = seq;
  m.t_s = static_cast<double>(seq) - 0.5;
  m.p_W = Vector3(3.0 + 0.4 * static_cast<double>(seq), 5.0 + 10.0 * (origin - 1), 2.5);
  m.p_cov = Matrix3::Identity() * 0.09;
  m.p_cov(0, 1) = m.p_cov(1, 0) = 0.02;
  m.value = 10.0 + 0.1 * std::sin(static_cast<double>(seq));
  m.noise_variance = 0.01;
  return m;
}

TEST(CheckMeasurement, EveryRuleNamesFieldValueAndRule) {
  EXPECT_FALSE(CheckMeasurement(Good(1, 1)));
  auto with = [](auto edit) {
    PointMeasurement m = Good(2, 7);
    edit(m);
    return CheckMeasurement(m).value_or("accepted");
  };
  EXPECT_EQ(with([](PointMeasurement& m) { m.value = NAN; }), "measurement[origin 2, seq 7].value = nan: must be finite");
  EXPECT_EQ(with([](PointMeasurement& m) { m.noise_variance = -1; }),
            "measurement[origin 2, seq 7].noise_variance = -1: must be finite and > 0");
  EXPECT_EQ(with([](PointMeasurement& m) { m.origin = 0; }), "measurement[origin 0, seq 7].origin = 0: must be >= 1");
  EXPECT_EQ(with([](PointMeasurement& m) { m.seq = 0; }), "measurement[origin 2, seq 0].seq = 0: must be >= 1");
  EXPECT_EQ(with([](PointMeasurement& m) { m.t_s = -3; }), "measurement[origin 2, seq 7].t_s = -3: must be finite and >= 0");
  EXPECT_EQ(with([](PointMeasurement& m) { m.p_W.y() = 1e7; }),
            "measurement[origin 2, seq 7].p_W[1] = 1e+07: must be finite and within 100 km");
  EXPECT_EQ(with([](PointMeasurement& m) { m.p_cov(0, 1) = 0.5; }),
            "measurement[origin 2, seq 7].p_cov(0, 1) = 0.5: must equal p_cov(1, 0)");
  EXPECT_EQ(with([](PointMeasurement& m) { m.p_cov(2, 2) = -0.1; }),
            "measurement[origin 2, seq 7].p_cov(0, 0) = 0.09: the covariance must be positive definite");
  EXPECT_EQ(with([](PointMeasurement& m) { m.p_cov(1, 1) = 1e7; }),
            "measurement[origin 2, seq 7].p_cov(1, 1) = 1e+07: must be <= 1e6 m^2");
}

TEST(Knowledge, HoldsEachMeasurementOnceAndCountsConflicts) {
  const Scenario s = Small();
  const auto flow = MakeFlow(s);
  Knowledge a(s, 1, *flow);
  EXPECT_EQ(a.Accept(Good(2, 1)).kind, Accepted::kNew);
  EXPECT_EQ(a.Accept(Good(2, 1)).kind, Accepted::kDuplicate);
  PointMeasurement altered = Good(2, 1);
  altered.value += 0.5;
  EXPECT_EQ(a.Accept(altered).kind, Accepted::kConflict);
  PointMeasurement bad = Good(2, 2);
  bad.noise_variance = 0.0;
  const AcceptResult r = a.Accept(bad);
  EXPECT_EQ(r.kind, Accepted::kRejected);
  EXPECT_NE(r.message.find("noise_variance"), std::string::npos);
  EXPECT_EQ(a.counters().peer, 1u);
  EXPECT_EQ(a.counters().duplicates, 1u);
  EXPECT_EQ(a.counters().conflicts, 1u);
  EXPECT_EQ(a.counters().rejected, 1u);
  EXPECT_EQ(a.log().size(), 1u);
}

// A quantised copy of m, as an acoustic batch decodes it: a little off in
// every field, flagged.
PointMeasurement Coarse(PointMeasurement m, double dt_s = 0.005) {
  m.t_s += dt_s;
  m.p_W += Vector3(0.03, -0.02, 0.01);
  m.value += 0.004;
  m.noise_variance += 1e-5;
  m.quantised = true;
  return m;
}

TEST(Knowledge, ExactMeasurementsReplaceQuantisedOnesAndTheMapEndsAsIfOnlyExactOnesCame) {
  const Scenario s = Small();
  const auto flow = MakeFlow(s);
  Knowledge exact(s, 1, *flow), mixed(s, 1, *flow);
  std::vector<PointMeasurement> all;
  for (std::uint64_t seq = 1; seq <= 40; ++seq) all.push_back(Good(2, seq));
  all[9].t_s = 10.0 - 0.002;  // its quantised copy falls in the next step
  for (std::uint64_t step = 1; step <= 45; ++step) {
    exact.AdvanceTo(step);
    mixed.AdvanceTo(step);
    if (step <= 40) {
      EXPECT_EQ(exact.Accept(all[step - 1]).kind, Accepted::kNew);
      EXPECT_EQ(mixed.Accept(Coarse(all[step - 1], step == 10 ? 0.005 : 0.0)).kind, Accepted::kNew);
    }
    if (step == 30) {  // a surfacing: the exact ones of 1..25 arrive
      for (std::size_t i = 0; i < 25; ++i) EXPECT_EQ(mixed.Accept(all[i]).kind, Accepted::kUpgraded);
      EXPECT_EQ(mixed.log().Contiguous(2), 25u);
      EXPECT_EQ(mixed.log().Contiguous(2, Held::kAny), 30u);
    }
  }
  EXPECT_NE(mixed.map().Checksum(), exact.map().Checksum());
  const auto by_origin = mixed.log().HeldByOrigin();
  ASSERT_EQ(by_origin.size(), 1u);
  EXPECT_EQ(by_origin[0].origin, 2);
  EXPECT_EQ(by_origin[0].held, 40u);
  EXPECT_EQ(by_origin[0].quantised, 15u);  // 26..40
  EXPECT_EQ(mixed.Accept(Coarse(all[3])).kind, Accepted::kDuplicate);  // coarser than the one held
  // The full-rate path asks for exactly what is held quantised, once.
  const auto missing = mixed.log().Missing(exact.log().Progress(), 64, 1000);
  ASSERT_EQ(missing.size(), 1u);
  EXPECT_EQ(missing[0].first, 26u);
  EXPECT_EQ(missing[0].last, 40u);
  EXPECT_TRUE(mixed.log().Range(missing[0], 100).empty());
  EXPECT_EQ(mixed.log().Range(missing[0], 100, Held::kAny).size(), 15u);
  for (const PointMeasurement& m : exact.log().Range(missing[0], 100))
    EXPECT_EQ(mixed.Accept(m).kind, Accepted::kUpgraded);
  EXPECT_EQ(mixed.map().Checksum(), exact.map().Checksum());
  EXPECT_EQ(mixed.log().quantised(), 0u);
  EXPECT_EQ(mixed.counters().upgraded, 40u);
  EXPECT_EQ(mixed.counters().quantised, 40u);
  EXPECT_EQ(mixed.counters().peer, 40u);
}

TEST(Knowledge, AWithdrawnKeysMeasurementsLeaveTheMapAsIfTheyHadNeverCome) {
  const Scenario s = Small();
  const auto flow = MakeFlow(s);
  // `never` holds vehicle 2's measurements and vehicle 3's before 25 s.
  Knowledge withdrawn(s, 1, *flow), never(s, 1, *flow);
  for (std::uint64_t step = 1; step <= 50; ++step) {
    withdrawn.AdvanceTo(step);
    never.AdvanceTo(step);
    if (step > 40) continue;
    for (const int origin : {2, 3}) {
      const PointMeasurement m = Good(static_cast<std::uint16_t>(origin), step);
      EXPECT_EQ(withdrawn.Accept(m).kind, Accepted::kNew);
      if (origin == 2 || m.t_s < 25.0) {
        EXPECT_EQ(never.Accept(m).kind, Accepted::kNew);
      }
    }
  }
  EXPECT_NE(withdrawn.map().Checksum(), never.map().Checksum());
  // Vehicle 3's key withdrawn from t = 25 s: its 15 measurements since go,
  // and the map is bit for bit the one that never held them.
  EXPECT_EQ(withdrawn.Withdraw(3, 25.0), 15u);
  EXPECT_EQ(withdrawn.counters().withdrawn, 15u);
  EXPECT_EQ(withdrawn.log().size(), 65u);
  EXPECT_EQ(withdrawn.log().Contiguous(3), 25u);
  EXPECT_FALSE(withdrawn.log().Has(3, 26));
  EXPECT_EQ(withdrawn.map().Checksum(), never.map().Checksum());
  EXPECT_EQ(withdrawn.Withdraw(3, 25.0), 0u);  // nothing more to remove
  EXPECT_EQ(withdrawn.Withdraw(9, 0.0), 0u);   // an origin never heard
  // Later steps stay equal.
  withdrawn.AdvanceTo(55);
  never.AdvanceTo(55);
  EXPECT_EQ(withdrawn.map().Checksum(), never.map().Checksum());
}

TEST(Knowledge, RestartContinuesItsSequenceAndRebuildsTheSameMap) {
  const Scenario s = Small();
  const auto flow = MakeFlow(s);
  Knowledge a(s, 1, *flow);
  std::vector<PointMeasurement> journal;
  for (int k = 1; k <= 12; ++k) {
    a.AdvanceTo(static_cast<std::uint64_t>(k));
    const PointMeasurement own = a.MakeOwn(k - 0.5, Vector3(5.0 + k, 5.0, 2.5), Matrix3::Identity() * 0.04, 10.2, 0.01);
    journal.push_back(own);
    a.Accept(own);
    journal.push_back(Good(2, static_cast<std::uint64_t>(k)));
    a.Accept(journal.back());
  }
  EXPECT_EQ(a.next_seq(), 13u);
  Knowledge b(s, 1, *flow);  // restarted: the journal first, then catch up with the clock
  b.Restore(journal);
  b.AdvanceTo(12);
  EXPECT_EQ(b.next_seq(), 13u);
  EXPECT_EQ(b.map().Checksum(), a.map().Checksum());
  EXPECT_EQ(b.MakeOwn(12.5, Vector3(18, 5, 2.5), Matrix3::Identity() * 0.04, 10.0, 0.01).seq, 13u);
}

// Three agents on a line of links. Each step every agent takes one own
// measurement and sends it live to its neighbours (when the link is up);
// digests and repairs travel the same links.
struct Net {
  Scenario s = Small();
  std::unique_ptr<FlowField> flow = MakeFlow(s);
  std::vector<std::unique_ptr<Knowledge>> cores;
  std::vector<AntiEntropy> gossip;
  std::set<std::pair<int, int>> links;  // undirected, as index pairs
  std::uint64_t repair_measurements = 0, repair_duplicates = 0;
  Net() {
    for (std::uint16_t id = 1; id <= 3; ++id) {
      cores.push_back(std::make_unique<Knowledge>(s, id, *flow));
      gossip.emplace_back(id);
    }
  }
  bool Up(int a, int b) const { return links.count({std::min(a, b), std::max(a, b)}) > 0; }
  void Step(int k, bool measure = true) {
    const double t = k;
    for (auto& c : cores) c->AdvanceTo(static_cast<std::uint64_t>(k));
    for (int i = 0; i < 3 && measure; ++i) {
      const PointMeasurement own = cores[static_cast<std::size_t>(i)]->MakeOwn(
          t - 0.5, Vector3(2.0 + 0.4 * k, 5.0 + 10.0 * i, 2.5), Matrix3::Identity() * 0.09, 10.0 + 0.01 * k, 0.01);
      cores[static_cast<std::size_t>(i)]->Accept(own);
      for (int j = 0; j < 3; ++j)
        if (j != i && Up(i, j)) cores[static_cast<std::size_t>(j)]->Accept(own);
    }
    for (int i = 0; i < 3; ++i) {
      auto& g = gossip[static_cast<std::size_t>(i)];
      if (!g.DigestDue(t)) continue;
      const auto progress = cores[static_cast<std::size_t>(i)]->log().Progress();
      for (int j = 0; j < 3; ++j) {
        if (j == i || !Up(i, j)) continue;
        auto& peer = *cores[static_cast<std::size_t>(j)];
        const auto ask = gossip[static_cast<std::size_t>(j)].OnDigest(peer.log(), static_cast<std::uint16_t>(i + 1), progress, t);
        if (!ask) continue;
        // The request reaches every neighbour of j; those it is for answer.
        for (int r = 0; r < 3; ++r) {
          if (r == j || !Up(j, r)) continue;
          const auto batches = gossip[static_cast<std::size_t>(r)].OnRequest(
              cores[static_cast<std::size_t>(r)]->log(), static_cast<std::uint16_t>(j + 1), ask->target, ask->ranges, t);
          // An answer reaches every neighbour of r.
          for (const auto& batch : batches) {
            gossip[static_cast<std::size_t>(r)].OnBatch(batch, t);
            for (int n = 0; n < 3; ++n) {
              if (n == r || !Up(r, n)) continue;
              for (const auto& m : batch) {
                if (cores[static_cast<std::size_t>(n)]->Accept(m).kind == Accepted::kDuplicate) ++repair_duplicates;
                ++repair_measurements;
              }
            }
          }
        }
      }
    }
  }
};

TEST(AntiEntropy, DataCrossesAMultiHopLineAndHealsAfterAPartition) {
  Net net;
  net.links = {{0, 1}, {1, 2}};  // A - B - C
  for (int k = 1; k <= 20; ++k) net.Step(k);
  net.links.clear();  // a partition: everyone alone
  for (int k = 21; k <= 35; ++k) net.Step(k);
  net.links = {{0, 1}, {1, 2}};  // healed
  for (int k = 36; k <= 60; ++k) net.Step(k);
  for (int k = 61; k <= 66; ++k) net.Step(k, false);  // the last ones take two digest rounds to reach A and C
  for (const auto& c : net.cores) {
    EXPECT_EQ(c->log().size(), 180u) << "agent " << c->id();
    for (std::uint16_t o = 1; o <= 3; ++o) EXPECT_EQ(c->log().Contiguous(o), 60u);
  }
  EXPECT_EQ(net.cores[0]->map().Checksum(), net.cores[1]->map().Checksum());
  EXPECT_EQ(net.cores[0]->map().Checksum(), net.cores[2]->map().Checksum());
  EXPECT_GT(net.repair_measurements, 40u);  // A learnt C's only through B's repairs
  // Nothing was sent twice to the same place: the only duplicates are an
  // answer's measurements that a bystander held already.
  EXPECT_LT(net.repair_duplicates, net.repair_measurements / 2) << net.repair_measurements;
}

TEST(AntiEntropy, RequestsAndAnswersAreBounded) {
  MeasurementLog log;
  for (std::uint64_t s = 1; s <= 10000; ++s) log.Add(Good(4, s));
  AntiEntropyConfig c;
  c.answer_rate_per_s = 1000;
  c.settle_s = 0.0;  // each digest's report looked for at once
  AntiEntropy responder(9, c), requester(8, c);
  MeasurementLog empty;
  const auto ask = requester.OnDigest(empty, 9, log.Progress(), 0.0);
  ASSERT_TRUE(ask);
  EXPECT_EQ(ask->target, 9);
  std::uint64_t asked = 0;
  for (const auto& r : ask->ranges) asked += r.count();
  EXPECT_EQ(asked, c.max_request_count);
  EXPECT_FALSE(requester.OnDigest(empty, 9, log.Progress(), 0.5));  // one per interval
  const auto batches = responder.OnRequest(log, 8, 9, ask->ranges, 10.0);
  std::size_t sent = 0;
  for (const auto& b : batches) {
    EXPECT_LE(b.size(), c.max_batch);
    sent += b.size();
  }
  EXPECT_EQ(sent, 1000u);  // one second's budget
  EXPECT_TRUE(responder.OnRequest(log, 8, 9, ask->ranges, 10.0).empty());  // spent
  EXPECT_TRUE(responder.OnRequest(log, 8, 5, ask->ranges, 20.0).empty());  // addressed to another
  // Unanswered for longer than the timeout: the next request is for anyone.
  std::optional<RepairAsk> later;
  for (double t = 1.0; t <= 5.0; t += 1.0) later = requester.OnDigest(empty, 9, log.Progress(), t);
  ASSERT_TRUE(later);
  EXPECT_EQ(later->target, 0);
}

}  // namespace
TEST(AntiEntropy, WhatADigestReportsIsAskedForOnlyOnceItHasBeenReportedForTheSettleTime) {
  MeasurementLog held, mine;
  for (std::uint64_t q = 1; q <= 10; ++q) held.Add(Good(4, q));
  for (std::uint64_t q = 1; q <= 6; ++q) mine.Add(Good(4, q));
  AntiEntropyConfig c;  // settle 1.5 s, request interval 1 s
  AntiEntropy a(1, c);
  // Seqs 7 to 10 first reported at 10 s: on their way, perhaps.
  EXPECT_FALSE(a.OnDigest(mine, 3, held.Progress(), 10.0));
  EXPECT_FALSE(a.OnDigest(mine, 3, held.Progress(), 11.0));
  // 7 and 8 came meanwhile; 9 and 10, reported 2 s ago, did not.
  mine.Add(Good(4, 7));
  mine.Add(Good(4, 8));
  for (std::uint64_t q = 11; q <= 12; ++q) held.Add(Good(4, q));
  const auto ask = a.OnDigest(mine, 3, held.Progress(), 12.0);
  ASSERT_TRUE(ask);
  ASSERT_EQ(ask->ranges.size(), 1u);
  EXPECT_EQ(ask->ranges[0].origin, 4);
  EXPECT_EQ(ask->ranges[0].first, 9u);
  EXPECT_EQ(ask->ranges[0].last, 10u);  // not 11 and 12, reported only now
  // Another peer's report settles on its own: new from it, not asked.
  EXPECT_FALSE(a.OnDigest(mine, 5, held.Progress(), 14.0));
}

TEST(AntiEntropy, WhatIsOnItsWayIsNotAskedForOrSentAgain) {
  MeasurementLog full, empty;
  for (std::uint64_t q = 1; q <= 100; ++q) full.Add(Good(4, q));
  AntiEntropyConfig c;  // request interval 1 s, answer timeout 3 s
  c.settle_s = 0.0;     // each digest's report looked for at once
  AntiEntropy a(1, c), b(2, c), holder(3, c), other(5, c), far(6, c);
  b.OnDigest(empty, 3, {}, 9.0);  // b hears the holder (its digest came)
  // a asks holder for all 100; a second digest 1.5 s on (past the request
  // interval) brings no second request while the answer is on its way...
  const auto ask = a.OnDigest(empty, 3, full.Progress(), 10.0);
  ASSERT_TRUE(ask);
  EXPECT_FALSE(a.OnDigest(empty, 3, full.Progress(), 11.5));
  // ...and none from b, which heard a's request of a holder it hears...
  EXPECT_TRUE(b.OnRequest(empty, 1, 3, ask->ranges, 10.0).empty());
  EXPECT_FALSE(b.OnDigest(empty, 3, full.Progress(), 11.5));
  // ...while one that had not heard the holder asks (the answer might not
  // reach it).
  EXPECT_TRUE(far.OnRequest(empty, 1, 3, ask->ranges, 10.0).empty());
  EXPECT_TRUE(far.OnDigest(empty, 3, full.Progress(), 11.5));
  // ...until the answer timeout: then both ask again.
  EXPECT_TRUE(a.OnDigest(empty, 3, full.Progress(), 13.5));
  EXPECT_TRUE(b.OnDigest(empty, 3, full.Progress(), 13.5));
  // The holder answers once; a request for the same within the request
  // interval gets nothing, one for more gets only the rest.
  const auto first = holder.OnRequest(full, 1, 3, ask->ranges, 20.0);
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0].size(), 100u);
  holder.OnBatch(first[0], 20.0);
  EXPECT_TRUE(holder.OnRequest(full, 2, 3, ask->ranges, 20.5).empty());
  // Another holder answers a request addressed to it all the same (in a
  // partition that is not transitive the requester may not hear the
  // first), but not one for anyone with what it heard sent.
  other.OnHeardBatch(first[0], 20.0);
  EXPECT_FALSE(other.OnRequest(full, 2, 5, ask->ranges, 20.5).empty());
  EXPECT_TRUE(other.OnRequest(full, 2, 0, ask->ranges, 20.6).empty());
  // After the interval (the answer may have been lost) it answers again.
  const auto again = holder.OnRequest(full, 2, 3, {SeqSpan{4, 41, 60}}, 21.5);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].size(), 20u);
  EXPECT_EQ(again[0].front().seq, 41u);
}

TEST(AntiEntropy, RecentSpansSplitWhatIsWanted) {
  RecentSpans r;
  r.Add(SeqSpan{4, 10, 19}, 5.0);
  r.Add(SeqSpan{4, 30, 30}, 6.0);
  r.Add(SeqSpan{7, 1, 100}, 6.0);
  const auto left = r.Without({SeqSpan{4, 1, 40}, SeqSpan{9, 1, 5}}, 5.0);
  const std::vector<SeqSpan> want{{4, 1, 9}, {4, 20, 29}, {4, 31, 40}, {9, 1, 5}};
  EXPECT_EQ(left, want);
  EXPECT_EQ(r.Without({SeqSpan{4, 1, 40}}, 5.5), (std::vector<SeqSpan>{{4, 1, 29}, {4, 31, 40}}));  // the older forgotten
  EXPECT_EQ(r.size(), 2u);
  const std::vector<PointMeasurement> batch{Good(4, 3), Good(4, 4), Good(4, 5), Good(4, 9), Good(2, 10)};
  EXPECT_EQ(SpansOf(batch), (std::vector<SeqSpan>{{4, 3, 5}, {4, 9, 9}, {2, 10, 10}}));
}

TEST(GossipClock, FollowsTheMissionWhileItMovesAndTheWallWhereItStands) {
  GossipClock c;
  EXPECT_DOUBLE_EQ(c.Now(0.5), 0.5);  // no mission clock yet: the wall's
  EXPECT_DOUBLE_EQ(c.Now(2.0), 2.0);
  // A lockstep simulation at 20x: a simulated second every 0.05 wall s.
  for (int k = 0; k <= 100; ++k) c.Mission(k, 3.0 + 0.05 * k);
  EXPECT_DOUBLE_EQ(c.Now(8.0), 100.0);
  EXPECT_DOUBLE_EQ(c.Now(8.02), 100.02);  // plus the wall time since the reading
  c.Mission(100, 9.0);  // the same reading again: the clock stands still
  EXPECT_DOUBLE_EQ(c.Now(13.0), 105.0);  // after the mission's end the wall moves it on
  // A reading behind what it said holds it there (it never goes back)...
  GossipClock slow;
  EXPECT_DOUBLE_EQ(slow.Now(5.0), 5.0);
  slow.Mission(0.0, 5.0);
  EXPECT_DOUBLE_EQ(slow.Now(6.0), 5.0);
  // ...until the mission passes it.
  slow.Mission(7.0, 6.5);
  EXPECT_DOUBLE_EQ(slow.Now(6.5), 7.0);
}

}  // namespace auvmap
