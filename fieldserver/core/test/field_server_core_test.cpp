// FieldServerCore without DDS or files: the map follows the clock lag
// steps behind and is evaluated at every snapshot step (with the truth of
// that step), a restart continues the series, the agreement counts the
// agents heard lately, statuses keep their digest's checksum, weights are
// adopted only when newer and acceptable, and the documents carry it all.
#include <gtest/gtest.h>

#include <cmath>

#include "auvmap/common/config_files.hpp"
#include "auvmap/common/demand.hpp"
#include "auvmap/fieldserver/field_server_core.hpp"

namespace auvmap::fieldserver {
namespace {

Scenario Small() {
  return ParseScenario(R"(
name: small
duration_s: 30
grid: {cells: [10, 10, 1], origin_m: [0, 0, 2]}
map: {prior_mean: 10, prior_variance: 1, process_noise: 0}
flow: {kind: uniform, velocity_m_s: [0, 0, 0]}
simulator: {truth_snapshot_interval_s: 5}
vehicles:
  - {id: 1, start_m: [2, 2, 2.5]}
  - {id: 2, start_m: [2, 8, 2.5]}
)");
}

/// Records each evaluation and the map's step when it was made.
struct Sink : EvaluationSink {
  const FieldServerCore* core = nullptr;
  std::vector<MapMetrics> rows;
  std::vector<std::uint64_t> map_steps;
  std::vector<bool> with_truth;
  void OnEvaluated(const MapMetrics& m, const FieldMap&, const std::vector<float>* truth) override {
    rows.push_back(m);
    map_steps.push_back(core->knowledge().history().step());
    with_truth.push_back(truth != nullptr);
  }
};

PointMeasurement Measured(std::uint16_t origin, std::uint64_t seq, double t_s) {
  PointMeasurement m;
  m.origin = origin;
  m.seq = seq;
  m.t_s = t_s;
  m.p_W = Vector3(5.5, 5.5, 2.5);
  m.p_cov = Matrix3::Identity() * 0.01;
  m.value = 11.0;
  m.noise_variance = 0.01;
  return m;
}

/// Snapshots wait for nothing unless `snapshot_wait_steps` is given (most
/// tests send no truth).
FieldServerConfig Config(int snapshot_wait_steps = 0) {
  FieldServerConfig c;
  c.snapshot_wait_steps = snapshot_wait_steps;
  return c;
}

struct Fixture {
  explicit Fixture(int snapshot_wait_steps = 0) : core(s, *flow, Config(snapshot_wait_steps)) { sink.core = &core; }
  Scenario s = Small();
  std::unique_ptr<FlowField> flow = MakeFlow(s);
  FieldServerCore core;
  Sink sink;
};

TEST(FieldServerCore, TheMapFollowsTheClockLagStepsBehindAndIsEvaluatedAtSnapshots) {
  Fixture f;  // lag 2, snapshots every 5 s (the truth's interval)
  EXPECT_EQ(f.core.snapshot_every_steps(), 5u);
  f.core.TakeClock({1});
  f.core.Advance(f.sink);
  EXPECT_TRUE(f.sink.rows.empty());  // clock 1 < lag
  f.core.TakeClock({12, 11});
  f.core.Advance(f.sink);
  EXPECT_EQ(f.core.knowledge().history().step(), 10u);
  ASSERT_EQ(f.sink.rows.size(), 3u);  // steps 0, 5, 10
  EXPECT_EQ(f.sink.rows[1].step, 5u);
  EXPECT_EQ(f.sink.map_steps, (std::vector<std::uint64_t>{0, 5, 10}));  // the map at the row's step
  EXPECT_EQ(f.core.series().size(), 3u);
  // The last step is evaluated whatever the interval, and Finish takes the
  // map to the clock.
  f.core.TakeClock({29});
  f.core.Finish(f.sink);
  EXPECT_EQ(f.core.knowledge().history().step(), 29u);
  EXPECT_EQ(f.sink.rows.back().step, 29u);
}

// A measurement that comes after the clock has passed its step still
// counts in that step's row: the row waits until the map holds what each
// agent's digest of that step or later says it took itself, unless the
// agent has fallen silent or the wait is over.
TEST(FieldServerCore, ASnapshotWaitsForTheMeasurementsTheAgentsTookUpToIt) {
  Fixture f(20);
  const std::vector<float> prior(100, 10.0f);
  for (std::uint64_t k = 0; k <= 30; k += 5) f.core.TakeTruth(k, 10, 10, 1, prior);
  f.core.TakeMeasurements({Measured(1, 1, 1.0), Measured(2, 1, 1.0)}, {});
  f.core.TakeDigest(1, 1, 0, {{1, 1, 0}}, 0.0);
  f.core.TakeDigest(2, 1, 0, {{2, 1, 0}}, 0.0);
  f.core.TakeClock({4});
  f.core.Advance(f.sink);
  // Agent 1's digest of step 6 says it holds its own through seq 2 (taken
  // at t = 4), which has not come: step 5 waits; agent 2 has sent no
  // digest of step 5 or later, so it would wait for agent 2 too.
  f.core.TakeDigest(1, 6, 0, {{1, 2, 0}}, 0.0);
  f.core.TakeClock({9});
  f.core.Advance(f.sink);
  EXPECT_EQ(f.core.knowledge().history().step(), 5u);
  EXPECT_EQ(f.sink.rows.size(), 1u);  // step 0 only
  f.core.TakeDigest(2, 5, 0, {{2, 1, 0}}, 0.0);
  f.core.TakeMeasurements({Measured(1, 2, 4.0)}, {});
  f.core.TakeClock({10});
  f.core.Advance(f.sink);
  ASSERT_EQ(f.sink.rows.size(), 2u);
  EXPECT_EQ(f.sink.rows[1].step, 5u);
  EXPECT_EQ(f.core.knowledge().history().step(), 8u);
  const double with_late = f.sink.rows[1].mean_variance;
  // The same rows without the late measurement's wait differ: it counts.
  Fixture g(0);
  g.core.TakeMeasurements({Measured(1, 1, 1.0), Measured(2, 1, 1.0)}, {});
  g.core.TakeClock({9});
  g.core.Advance(g.sink);
  ASSERT_GE(g.sink.rows.size(), 2u);
  EXPECT_LT(with_late, g.sink.rows[1].mean_variance);
  // Agent 2 falls silent (its latest digest is of step 5): step 10 waits
  // for agent 1 alone, and past the wait for no one.
  f.core.TakeDigest(1, 11, 0, {{1, 3, 0}}, 0.0);
  f.core.TakeClock({26});
  f.core.Advance(f.sink);
  EXPECT_EQ(f.core.knowledge().history().step(), 10u);  // seq 3 of agent 1 has not come
  f.core.TakeMeasurements({Measured(1, 3, 9.0)}, {});
  f.core.TakeDigest(1, 24, 0, {{1, 3, 0}}, 0.0);
  f.core.TakeClock({27});
  f.core.Advance(f.sink);
  EXPECT_EQ(f.core.knowledge().history().step(), 25u);  // 10, 15 and 20 made; 25 waits for a digest of 25 or later
  EXPECT_EQ(f.sink.rows.size(), 5u);
  f.core.TakeDigest(1, 26, 0, {{1, 9, 0}}, 0.0);  // seqs 4 to 9 never come
  f.core.TakeClock({44});
  f.core.Advance(f.sink);
  EXPECT_EQ(f.core.knowledge().history().step(), 25u);  // the wait lasts to clock 45
  f.core.TakeClock({45});
  f.core.Advance(f.sink);
  EXPECT_EQ(f.sink.rows.size(), 6u);                    // 25 past its wait
  EXPECT_EQ(f.core.knowledge().history().step(), 30u);  // agent 1 is heard and has sent no digest of 30
  f.core.TakeClock({47});
  f.core.Advance(f.sink);  // its latest digest (of step 26) is more than 20 steps old: silent
  ASSERT_EQ(f.sink.rows.size(), 7u);
  EXPECT_EQ(f.sink.rows.back().step, 30u);
}

TEST(FieldServerCore, AtTheStartAnAgentNotHeardYetIsAwaitedWithinTheWait) {
  Fixture f(20);
  const std::vector<float> prior(100, 10.0f);
  for (std::uint64_t k : {0u, 5u}) f.core.TakeTruth(k, 10, 10, 1, prior);
  f.core.TakeDigest(1, 6, 0, {{1, 0, 0}}, 0.0);  // agent 1 heard (nothing of its own yet); agent 2 in discovery
  f.core.TakeClock({7});
  f.core.Advance(f.sink);
  EXPECT_TRUE(f.sink.rows.empty());  // step 0 waits for agent 2
  f.core.TakeDigest(2, 6, 0, {{2, 0, 0}}, 0.0);
  f.core.TakeClock({8});
  f.core.Advance(f.sink);
  EXPECT_EQ(f.sink.rows.size(), 2u);  // steps 0 and 5
  // One that never comes holds the start only until the wait is over.
  Fixture g(20);
  for (std::uint64_t k : {0u, 5u}) g.core.TakeTruth(k, 10, 10, 1, prior);
  g.core.TakeDigest(1, 6, 0, {{1, 0, 0}}, 0.0);
  g.core.TakeClock({19});
  g.core.Advance(g.sink);
  EXPECT_TRUE(g.sink.rows.empty());
  g.core.TakeClock({20});
  g.core.Advance(g.sink);
  EXPECT_EQ(g.sink.rows.size(), 2u);  // steps 0 and 5: the start's wait is over for every step
}

TEST(FieldServerCore, ASnapshotWaitsForItsLateTruthWithinTheWait) {
  Fixture f(20);  // truth every 5 steps, waited for up to 20 steps of the clock
  const std::vector<float> prior(100, 10.0f);
  for (const int agent : {1, 2}) {  // heard, with nothing of their own to wait for
    const auto id = static_cast<std::uint16_t>(agent);
    f.core.TakeDigest(id, 100, 0, {{id, 0, 0}}, 0.0);
  }
  f.core.TakeClock({7});
  f.core.Advance(f.sink);
  EXPECT_TRUE(f.sink.rows.empty());  // step 0 waits for its truth
  EXPECT_EQ(f.core.knowledge().history().step(), 0u);
  f.core.TakeTruth(0, 10, 10, 1, prior);
  f.core.TakeClock({8});
  f.core.Advance(f.sink);  // step 0 with its truth; the map then waits at 5
  EXPECT_EQ(f.core.knowledge().history().step(), 5u);
  f.core.TakeTruth(5, 10, 10, 1, prior);
  f.core.TakeClock({9});
  f.core.Advance(f.sink);  // step 5 with its truth, on to 7
  EXPECT_EQ(f.core.knowledge().history().step(), 7u);
  // Step 10's never comes: evaluated without it once the clock is 20 past.
  f.core.TakeClock({29});
  f.core.Advance(f.sink);
  EXPECT_EQ(f.core.knowledge().history().step(), 10u);
  f.core.TakeClock({31});
  f.core.Advance(f.sink);
  EXPECT_EQ(f.core.knowledge().history().step(), 15u);  // 15's wait lasts to clock 35
  f.core.Finish(f.sink);  // the end waits for nothing
  EXPECT_EQ(f.core.knowledge().history().step(), 31u);
  std::vector<std::uint64_t> steps;
  for (const MapMetrics& m : f.sink.rows) steps.push_back(m.step);
  EXPECT_EQ(steps, (std::vector<std::uint64_t>{0, 5, 10, 15, 20, 25, 30, 31}));
  EXPECT_EQ(f.sink.map_steps, steps);  // each at the map of its step
  EXPECT_EQ(f.sink.with_truth, (std::vector<bool>{true, true, false, false, false, false, false, false}));
  ASSERT_TRUE(f.sink.rows[0].rmse);
  EXPECT_NEAR(*f.sink.rows[0].rmse, 0.0, 1e-12);
  FieldServerConfig bad;
  bad.snapshot_wait_steps = -1;
  try {
    bad.ValidateOrThrow();
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "snapshot_wait_steps = -1: must be in [0, 100000]");
  }
}

TEST(FieldServerCore, ALateMeasurementCountsAtItsOwnStepWithinTheLag) {
  Fixture f;
  f.core.TakeClock({6});
  f.core.Advance(f.sink);  // map at 4
  const auto fresh = f.core.TakeMeasurements({Measured(1, 1, 4.5)}, {{Measured(1, 1, 4.5), Measured(2, 1, 4.7)}});
  EXPECT_EQ(fresh.size(), 2u);  // the duplicate in the batch is not new
  f.core.TakeClock({7});
  f.core.Advance(f.sink);
  EXPECT_EQ(f.sink.rows.back().step, 5u);
  EXPECT_GT(f.sink.rows.back().information, f.sink.rows.front().information);
  EXPECT_TRUE(f.core.DrainRejects().empty());
}

TEST(FieldServerCore, TheTruthOfAStepIsUsedAndAWrongSizeIsRejected) {
  Fixture f;
  f.core.TakeTruth(5, 10, 10, 1, std::vector<float>(100, 10.0f));
  f.core.TakeTruth(5, 10, 9, 1, std::vector<float>(90, 10.0f));
  const auto rejects = f.core.DrainRejects();
  ASSERT_EQ(rejects.size(), 1u);
  EXPECT_EQ(rejects[0], "truth[step 5]: 10x9x1 with 90 values: must match the map grid 10x10x1");
  EXPECT_EQ(f.core.rejected(), 1u);
  f.core.TakeClock({8});
  f.core.Advance(f.sink);
  EXPECT_EQ(f.sink.with_truth, (std::vector<bool>{false, true}));
  ASSERT_TRUE(f.sink.rows[1].rmse);
  EXPECT_NEAR(*f.sink.rows[1].rmse, 0.0, 1e-12);  // the prior mean is the truth
  EXPECT_EQ(f.core.latest_truth().size(), 100u);
}

TEST(FieldServerCore, ARestartContinuesTheSeriesWithoutEvaluatingItsStepsAgain) {
  Fixture first;
  first.core.TakeMeasurements({Measured(1, 1, 0.5)}, {});
  first.core.TakeClock({12});
  first.core.Advance(first.sink);
  Fixture second;
  second.core.Restore({Measured(1, 1, 0.5)}, first.core.series(), first.core.agents());
  second.core.TakeClock({17});
  second.core.Advance(second.sink);
  ASSERT_EQ(second.sink.rows.size(), 1u);  // step 15 only
  EXPECT_EQ(second.sink.rows[0].step, 15u);
  EXPECT_EQ(second.core.series().size(), 4u);
  EXPECT_EQ(second.core.knowledge().map().Checksum(), [&] {
    first.core.TakeClock({17});
    first.core.Advance(first.sink);
    return first.core.knowledge().map().Checksum();
  }());
}

TEST(FieldServerCore, TheAgreementCountsTheAgentsHeardWithinTheWindow) {
  Fixture f;
  f.core.TakeMeasurements({Measured(1, 1, 0.5), Measured(1, 2, 1.5)}, {});
  f.core.TakeClock({3});
  f.core.TakeDigest(1, 3, 0xabc, {{1, 2}}, 0.0);
  f.core.TakeDigest(2, 3, 0xdef, {{1, 1}}, 0.0);  // lacks seq 2 (taken at 1.5 s)
  nlohmann::json p = f.core.Progress(5.0, std::nullopt);
  EXPECT_EQ(p["agents_heard"], 2);
  EXPECT_DOUBLE_EQ(p["agreed_through_s"].get<double>(), 1.5);
  EXPECT_TRUE(p["http_url"].is_null());
  EXPECT_EQ(p["clock_step"], 3);
  f.core.TakeDigest(1, 4, 0xabc, {{1, 2}}, 9.0);
  p = f.core.Progress(10.5, std::string("http://127.0.0.1:8080/"));
  EXPECT_EQ(p["agents_heard"], 1);  // agent 2 was heard 10.5 s ago
  EXPECT_DOUBLE_EQ(p["agreed_through_s"].get<double>(), 3.0);
  EXPECT_EQ(p["http_url"], "http://127.0.0.1:8080/");
}

TEST(FieldServerCore, AStatusKeepsItsAgentsDigestChecksum) {
  Fixture f;
  f.core.TakeDigest(2, 40, 0x1234, {}, 0.0);
  AgentRow st;
  st.agent = 2;
  st.own = 40;
  st.state = "planning";
  const AgentRow& a = f.core.TakeStatus(st);
  EXPECT_EQ(a.own, 40u);
  EXPECT_TRUE(a.has_checksum);
  EXPECT_EQ(a.checksum, 0x1234u);
  EXPECT_EQ(a.checksum_step, 40u);
}

TEST(FieldServerCore, WeightsAreAdoptedOnlyWhenNewerAndAcceptable) {
  Fixture f;
  mission::MissionWeights w = f.core.weights();
  w.revision = 2;
  w.alpha_info = 3.0;
  EXPECT_TRUE(f.core.OfferWeights(w));
  EXPECT_EQ(f.core.weights().alpha_info, 3.0);
  w.revision = 1;
  EXPECT_FALSE(f.core.OfferWeights(w));  // older
  w.revision = 3;
  w.alpha_coll = -1.0;
  EXPECT_FALSE(f.core.OfferWeights(w));  // broken: rejected with its reason
  EXPECT_EQ(f.core.DrainRejects().size(), 1u);
  EXPECT_EQ(f.core.weights().revision, 2u);
}

TEST(FieldServerCore, TheMetricsDocumentCarriesTheSeriesChecksumsAndSolves) {
  Fixture f;
  f.core.TakeMeasurements({Measured(1, 1, 0.5)}, {});
  f.core.TakeClock({12});
  f.core.Advance(f.sink);
  f.core.TakeDigest(1, 10, 0xfeed, {{1, 1}}, 0.0);
  for (std::uint16_t id : {std::uint16_t{1}, std::uint16_t{2}}) {
    AgentRow st;
    st.agent = id;
    st.own = 10u * id;
    st.peer = 5;
    st.solves = 8;
    st.solve_ms_median = 10.0 * id;
    st.solve_ms_p99 = 20.0 * id;
    st.solve_ms_max = 30.0 * id;
    f.core.TakeStatus(st);
  }
  const nlohmann::json d = f.core.MetricsDocument(7, 1);
  EXPECT_EQ(d["scenario"], "small");
  EXPECT_EQ(d["dds_domain"], 7);
  EXPECT_EQ(d["information"]["series"].size(), 3u);
  EXPECT_DOUBLE_EQ(d["information"]["best_attainable"].get<double>(), 100.0 / 0.01);
  EXPECT_EQ(d["measurements"]["taken_total"], 30);
  EXPECT_EQ(d["measurements"]["per_agent_known"]["2"], 25);
  EXPECT_EQ(d["measurements"]["fieldserver"], 1);
  EXPECT_EQ(d["map_checksums"]["1"], "000000000000feed");
  EXPECT_FALSE(d["map_checksums"].contains("2"));
  EXPECT_EQ(d["map_checksum_steps"]["fieldserver"], 10);
  EXPECT_DOUBLE_EQ(d["planner_solve_ms"]["median"].get<double>(), 20.0);  // the upper median of 10 and 20
  EXPECT_DOUBLE_EQ(d["planner_solve_ms"]["p99"].get<double>(), 40.0);
  EXPECT_EQ(d["rejects"]["fieldserver"], 0);
}

TEST(FieldServerConfig, EveryRuleNamesTheOptionTheValueAndTheRule) {
  auto message = [](auto edit) {
    FieldServerConfig c;
    edit(c);
    try {
      c.ValidateOrThrow();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message([](FieldServerConfig&) {}), "accepted");
  EXPECT_EQ(message([](FieldServerConfig& c) { c.lag_steps = -1; }), "--lag-steps = -1: must be in [0, 1000]");
  EXPECT_EQ(message([](FieldServerConfig& c) { c.snapshot_interval_s = -2; }),
            "--snapshot-interval-s = -2: must be finite and >= 0");
  EXPECT_NE(message([](FieldServerConfig& c) { c.coverage_factor = 0.5; }).find("--coverage-factor = 0.5"),
            std::string::npos);
  EXPECT_EQ(message([](FieldServerConfig& c) { c.agreement_window_s = 0; }),
            "agreement_window_s = 0: must be finite and > 0");
}

}  // namespace
}  // namespace auvmap::fieldserver
