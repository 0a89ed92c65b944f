// The NMPC planner: its reduced model against the full one, hard bounds
// over many seeded solves, more information than a straight run, two
// agents from one spot going different ways, determinism, the fallback.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <utility>

#include "auvmap/common/config_files.hpp"
#include "auvmap/agent/nmpc.hpp"
#include "auvmap/common/autopilot.hpp"
#include "auvmap/common/source_dir.hpp"

namespace auvmap::agent {
namespace {

constexpr std::uint64_t kSeed = 1214;

Scenario Square() {
  return ParseScenario(R"(
name: square
duration_s: 300
grid: {cells: [60, 60, 1], spacing_m: [2, 2, 2], origin_m: [0, 0, 2]}
map: {prior_mean: 10, prior_variance: 1, process_noise: 0}
flow: {kind: uniform, velocity_m_s: [0.05, 0.0, 0]}
terrain: {seabed_depth_m: 20}
sensor: {noise_variance: 0.01}
planner: {kind: nmpc, cruise_speed_m_s: 1.0, safety_distance_m: 4}
vehicles:
  - {id: 1, start_m: [20, 20, 3]}
  - {id: 2, start_m: [20, 20, 3]}
)");
}

struct Fixture {
  Fixture() = default;
  explicit Fixture(Scenario scenario) : s(std::move(scenario)) {}
  Scenario s = Square();
  std::unique_ptr<FlowField> flow = MakeFlow(s);
  VehicleModel model{ReferenceVehicle()};
  FieldMap map{s.grid.ToGrid(), s.map};
  NmpcConfig config() const {
    NmpcConfig c = NmpcConfig::From(s.planner);
    c.time_budget_s = 10.0;  // the iteration limit ends every solve: deterministic
    return c;
  }
  NmpcInput Start(const Vector3& p, double psi) const {
    NmpcInput in;
    in.p_W = p;
    in.psi = psi;
    in.last_command = {0.0, 0.0, 0.0};
    return in;
  }
};

// The shortest turn-and-run length against a brute-force search: fly each
// turning circle in small steps and take the first point whose heading
// points at the target, then run straight to it.
TEST(Nmpc, TurnThenStraightLengthMatchesABruteForceSearch) {
  constexpr double kPi = 3.14159265358979323846;
  const double r = 20.0;
  auto brute = [&](const Vector3& p0, double psi, const Vector3& t) {
    double best = std::numeric_limits<double>::infinity();
    const int steps = 200000;
    for (const double s : {1.0, -1.0}) {
      const double cx = p0.x() - s * r * std::sin(psi), cy = p0.y() + s * r * std::cos(psi);
      const double th0 = std::atan2(p0.y() - cy, p0.x() - cx);
      double last_across = 0.0;
      for (int n = 0; n <= steps; ++n) {
        const double a = 2.0 * kPi * n / steps;
        const double th = th0 + s * a, heading = psi + s * a;
        const double px = cx + r * std::cos(th), py = cy + r * std::sin(th);
        const double dx = t.x() - px, dy = t.y() - py;
        const double along = dx * std::cos(heading) + dy * std::sin(heading);
        const double across = -dx * std::sin(heading) + dy * std::cos(heading);
        // Pointing at it: straight ahead now, or the bearing crossed the
        // heading since the last step.
        if (along > 0.0 && (std::abs(across) < 1e-9 || (n > 0 && (across > 0.0) != (last_across > 0.0)))) {
          best = std::min(best, r * a + std::hypot(dx, dy));
          break;
        }
        last_across = across;
      }
    }
    return best + std::abs(t.z() - p0.z());
  };
  // Straight ahead is the straight distance; straight behind costs a turn.
  EXPECT_NEAR(TurnThenStraightLength(Vector3(0, 0, 5), 0.0, r, Vector3(100, 0, 5)), 100.0, 1e-9);
  const double behind = TurnThenStraightLength(Vector3(0, 0, 5), 0.0, r, Vector3(-100, 0, 5));
  EXPECT_GT(behind, 100.0 + r * kPi * 0.9);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coord(-150.0, 150.0), angle(-kPi, kPi), depth(0.0, 10.0);
  int checked = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Vector3 p0(coord(rng), coord(rng), depth(rng)), t(coord(rng), coord(rng), depth(rng));
    const double psi = angle(rng);
    // Outside both circles (inside one, the other gives the path).
    const double l = std::hypot(t.x() - p0.x() + r * std::sin(psi), t.y() - p0.y() - r * std::cos(psi));
    const double m = std::hypot(t.x() - p0.x() - r * std::sin(psi), t.y() - p0.y() + r * std::cos(psi));
    if (l < r && m < r) continue;
    ++checked;
    EXPECT_NEAR(TurnThenStraightLength(p0, psi, r, t), brute(p0, psi, t), 0.05) << "trial " << trial;
    EXPECT_GE(TurnThenStraightLength(p0, psi, r, t) + 1e-9, (t - p0).norm());
  }
  EXPECT_GT(checked, 50);
}

TEST(Nmpc, ReducedModelFollowsTheFullModel) {
  Fixture f;
  NmpcPlanner planner(f.s, f.model, *f.flow, f.config());
  const ReducedModel& m = planner.reduced();
  EXPECT_NEAR(m.speed_m_s, 1.0, 0.05);
  EXPECT_GT(m.yaw_gain, 0.0);
  EXPECT_GT(m.heave_gain, 0.0);  // a positive stern angle dives
  // 15 s of blocks: turn, dive, straight; from cruise.
  std::vector<double> blocks(30, 0.0);
  for (int b = 0; b < 15; ++b) {
    blocks[2 * b] = b < 6 ? 0.15 : (b < 10 ? -0.1 : 0.0);
    blocks[2 * b + 1] = b < 5 ? 0.05 : -0.02;
  }
  NmpcInput in = f.Start(Vector3(40, 40, 10), 0.3);
  VehicleState s;
  s.eta << 40, 40, 10, 0, 0, 0.3;
  s.nu[0] = m.speed_m_s;
  s.actuators.rpm = m.rpm;
  // The flow's water moves the hull as in the reduced model.
  const std::vector<Vector3> predicted = planner.Rollout(in, blocks);
  double worst = 0.0;
  for (int k = 0; k < 15; ++k) {
    const ActuatorState cmd{blocks[2 * k], blocks[2 * k + 1], m.rpm};
    for (int n = 0; n < 50; ++n) f.model.Step(s, cmd, Vector3(0.05, 0, 0), 0.02, Integrator::kRk4);
    worst = std::max(worst, (s.eta.head<3>() - predicted[static_cast<std::size_t>(k)]).norm());
  }
  // 15 m of travel in turns and a dive: the reduced model stays within
  // 1.5 m (fin lags and the pitch dynamics it leaves out).
  EXPECT_LT(worst, 1.5);
}

TEST(NmpcClosedLoop, TheClosedLoopModelFollowsTheFullModelFlyingItsAutopilot) {
  Fixture f;
  NmpcConfig c = f.config();
  c.closed_loop = true;
  NmpcPlanner planner(f.s, f.model, *f.flow, c);
  const ReducedModel& m = planner.reduced();
  EXPECT_GT(m.dive_speed_m_s, 0.0);  // a deeper setpoint dives
  EXPECT_GT(m.dive_tau_s, 0.0);
  // 15 s of setpoints: a heading 80 degrees to starboard (the rudder
  // saturates), then back to 20, and 2 m deeper; from cruise.
  std::vector<double> blocks(30, 0.0);
  for (int b = 0; b < 15; ++b) {
    blocks[2 * b] = b < 8 ? 0.3 + 1.4 : 0.3 + 0.35;
    blocks[2 * b + 1] = 12.0;
  }
  NmpcInput in = f.Start(Vector3(40, 40, 10), 0.3);
  VehicleState s;
  s.eta << 40, 40, 10, 0, 0, 0.3;
  s.nu[0] = m.speed_m_s;
  s.actuators.rpm = m.rpm;
  const Autopilot autopilot(f.model);
  const std::vector<Vector3> predicted = planner.Rollout(in, blocks);
  double worst = 0.0, worst_depth = 0.0;
  for (int k = 0; k < 15; ++k) {
    for (int n = 0; n < 50; ++n) {
      if (n % 5 == 0) {  // the autopilot at 10 Hz, as the simulator's frontseat runs it
        const ActuatorState cmd =
            autopilot.Steer(s.eta.tail<3>(), s.nu, s.eta[2], blocks[2 * k], blocks[2 * k + 1], m.rpm);
        s.actuators.rpm = cmd.rpm;
        for (int j = 0; j < 5; ++j) f.model.Step(s, cmd, Vector3(0.05, 0, 0), 0.02, Integrator::kRk4);
      }
    }
    worst = std::max(worst, (s.eta.head<2>() - predicted[static_cast<std::size_t>(k)].head<2>()).norm());
    worst_depth = std::max(worst_depth, std::abs(s.eta[2] - predicted[static_cast<std::size_t>(k)].z()));
  }
  // 15 m of travel in a saturated turn: the closed-loop model stays within
  // 1.5 m horizontally and 0.5 m in depth (it measures 0.49 m and 0.07 m).
  EXPECT_LT(worst, 1.5);
  EXPECT_LT(worst_depth, 0.5);
}

TEST(NmpcClosedLoop, PlansSetpointsWithinTheAutopilotsLimitsAndTurnsIntoTheUnknown) {
  Fixture f;
  const Grid3 g = f.s.grid.ToGrid();
  for (std::size_t n = 0; n < g.size(); ++n)
    if (g.CellCenter(n).y() > 60.0) f.map.SetCell(n, 10.0, 0.01);
  NmpcConfig c = f.config();
  c.closed_loop = true;
  NmpcPlanner planner(f.s, f.model, *f.flow, c);
  const NmpcInput in = f.Start(Vector3(20, 61, 3), 0.0);
  const NmpcResult r = planner.Plan(in, f.map);
  ASSERT_TRUE(r.setpoints.has_value());
  EXPECT_FALSE(r.fallback) << r.status;
  const AutopilotParams& lim = f.model.params().autopilot;
  EXPECT_GE(r.setpoints->depth_m, lim.min_depth_m);
  EXPECT_LE(r.setpoints->depth_m, lim.max_depth_m);
  EXPECT_NEAR(r.setpoints->speed_m_s, planner.reduced().speed_m_s, 1e-12);
  EXPECT_LT(r.setpoints->heading_rad, -0.1);  // to port, toward the unknown west half
  EXPECT_LT(r.path.back().y(), 59.0);
  // Holding course is the straight run; the plan brings more.
  std::vector<double> hold(30, 0.0);
  for (int b = 0; b < 15; ++b) hold[2 * b + 1] = 3.0;
  EXPECT_GT(NmpcPlanner::PathInformationGain(f.map, r.path, 0.01, 2.0),
            1.3 * NmpcPlanner::PathInformationGain(f.map, planner.Rollout(in, hold), 0.01, 2.0));
  // A state it cannot plan from holds course and depth.
  NmpcInput bad = in;
  bad.p_W.x() = std::numeric_limits<double>::quiet_NaN();
  const NmpcResult fb = planner.Plan(bad, f.map);
  EXPECT_TRUE(fb.fallback);
  ASSERT_TRUE(fb.setpoints.has_value());
  EXPECT_EQ(fb.setpoints->heading_rad, 0.0);
}

TEST(Nmpc, AppliedCommandsRespectHardAndRateBoundsOverManySeededSolves) {
  Fixture f;
  NmpcConfig c = f.config();
  c.max_iterations = 10;
  NmpcPlanner planner(f.s, f.model, *f.flow, c);
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const VehicleParams& p = f.model.params();
  for (int trial = 0; trial < 40; ++trial) {
    FieldMap map(f.s.grid.ToGrid(), f.s.map);
    for (int n = 0; n < 300; ++n)
      map.SetCell(static_cast<std::size_t>(u(rng) * 3599.0), 10.0, 0.01 + u(rng) * 0.5);
    NmpcInput in = f.Start(Vector3(5 + 110 * u(rng), 5 + 110 * u(rng), 2.5 + u(rng)), 6.28 * u(rng));
    in.last_command = {(u(rng) - 0.5) * 1.0, (u(rng) - 0.5) * 1.0, 1525.0 * u(rng)};
    const NmpcResult r = planner.Plan(in, map);
    ASSERT_LE(std::abs(r.command.rudder_rad), p.rudder.max_angle_rad + 1e-12) << trial;
    ASSERT_LE(std::abs(r.command.stern_rad), p.stern_plane.max_angle_rad + 1e-12) << trial;
    ASSERT_LE(std::abs(r.command.rudder_rad - in.last_command.rudder_rad), p.rudder.max_rate_rad_s + 1e-12) << trial;
    ASSERT_LE(std::abs(r.command.stern_rad - in.last_command.stern_rad), p.stern_plane.max_rate_rad_s + 1e-12) << trial;
    ASSERT_LE(std::abs(r.command.rpm - in.last_command.rpm), p.propeller.max_rate_rpm_s + 1e-9) << trial;
    ASSERT_EQ(r.path.size(), 15u);
  }
}

TEST(Nmpc, GainsMoreInformationThanAStraightRun) {
  // The east half is known to the sensor's accuracy; the vehicle starts on
  // the boundary heading north.
  Fixture f;
  const Grid3 g = f.s.grid.ToGrid();
  for (std::size_t n = 0; n < g.size(); ++n)
    if (g.CellCenter(n).y() > 60.0) f.map.SetCell(n, 10.0, 0.01);
  NmpcPlanner planner(f.s, f.model, *f.flow, f.config());
  const NmpcInput in = f.Start(Vector3(20, 61, 3), 0.0);
  const NmpcResult r = planner.Plan(in, f.map);
  const std::vector<Vector3> straight = planner.Rollout(in, std::vector<double>(30, 0.0));
  const double gain_nmpc = NmpcPlanner::PathVarianceReduction(f.map, r.path, 0.01, 2.0);
  const double gain_straight = NmpcPlanner::PathVarianceReduction(f.map, straight, 0.01, 2.0);
  EXPECT_GT(gain_nmpc, 1.3 * gain_straight) << r.status;
  // And by the measure the planner's default gain counts.
  EXPECT_GT(NmpcPlanner::PathInformationGain(f.map, r.path, 0.01, 2.0),
            1.3 * NmpcPlanner::PathInformationGain(f.map, straight, 0.01, 2.0));
  // It turned into the unknown half: a REMUS 100 at 1 m/s turns on a
  // circle of about 40 m, so 15 s take it at most about 5 m sideways.
  EXPECT_LT(r.path.back().y(), 59.0);
  EXPECT_FALSE(r.fallback);
}

TEST(Nmpc, TwoAgentsFromOneSpotGoDifferentWays) {
  Fixture f;
  NmpcPlanner a(f.s, f.model, *f.flow, f.config()), b(f.s, f.model, *f.flow, f.config());
  const NmpcInput in_a = f.Start(Vector3(60, 60, 3), 0.0);
  const NmpcResult ra = a.Plan(in_a, f.map);
  NmpcInput in_b = in_a;
  in_b.p_W += Vector3(-1.0, 0.0, 0.0);  // one metre behind, a second later
  in_b.peers.push_back(PeerPath{1, in_a.t_s + 1.0, 1.0, ra.path});
  const NmpcResult rb = b.Plan(in_b, f.map);
  // In 15 s a REMUS 100 can get about 5 m sideways (a 40 m turning
  // circle); B uses most of it.
  const double apart = (ra.path.back() - rb.path.back()).norm();
  EXPECT_GT(apart, 3.0) << "a ends at " << ra.path.back().transpose() << ", b at " << rb.path.back().transpose();
  // What B's path measures once A's has been measured: more than following
  // (the first seconds overlap whatever B does; measured: 1.2 times).
  FieldMap after_a = f.map;
  for (const Vector3& q : ra.path) {
    PointMeasurement m;
    m.p_W = q;
    m.p_cov = Matrix3::Identity() * 0.25;
    m.value = 10.0;
    m.noise_variance = 0.01;
    after_a.Update(m);
  }
  const std::vector<Vector3> follow = b.Rollout(in_b, std::vector<double>(30, 0.0));
  EXPECT_GT(NmpcPlanner::PathVarianceReduction(after_a, rb.path, 0.01, 2.0),
            1.1 * NmpcPlanner::PathVarianceReduction(after_a, follow, 0.01, 2.0));
}

TEST(Nmpc, TheScenarioPicksTheGain) {
  PlannerConfig p;
  EXPECT_EQ(NmpcConfig::From(p).gain, NmpcConfig::Gain::kInformation);
  p.gain = "variance";
  EXPECT_EQ(NmpcConfig::From(p).gain, NmpcConfig::Gain::kVariance);
  const Scenario s = ParseScenario(
      "name: t\ngrid: {cells: [4, 4, 1]}\nplanner: {gain: variance}\nvehicles:\n  - {id: 1, start_m: [1, 1, 0.5]}\n");
  EXPECT_EQ(s.planner.gain, "variance");
}

TEST(Nmpc, PathInformationGainCountsEachCellUpToTheSensorsAccuracy) {
  // One sample at a cell centre with a sharp footprint: an unknown cell
  // (B0 = 1, R = 0.01) goes from 1/B0 = 1 to 1/B0 + 1/R = 101, counted
  // up to 1/R = 100, so the path gains 99; a second sample there adds
  // nothing to the capped information, while it still removes variance.
  Fixture f;
  const Vector3 c = f.map.grid().CellCenter(f.map.grid().Linear({10, 10, 0}));
  const double b0 = f.map.Variance(f.map.grid().Linear({10, 10, 0}));
  ASSERT_NEAR(b0, 1.0, 1e-12);
  EXPECT_NEAR(NmpcPlanner::PathInformationGain(f.map, {c}, 0.01, 0.01), 99.0, 1e-9);
  EXPECT_NEAR(NmpcPlanner::PathInformationGain(f.map, {c, c}, 0.01, 0.01), 99.0, 1e-9);
  const double once = b0 - b0 * 0.01 / (b0 + 0.01);
  EXPECT_NEAR(NmpcPlanner::PathVarianceReduction(f.map, {c}, 0.01, 0.01), once, 1e-12);
  EXPECT_GT(NmpcPlanner::PathVarianceReduction(f.map, {c, c}, 0.01, 0.01), once);
}

TEST(Nmpc, SameInputsGiveTheSameCommand) {
  Fixture f;
  NmpcPlanner a(f.s, f.model, *f.flow, f.config()), b(f.s, f.model, *f.flow, f.config());
  const NmpcInput in = f.Start(Vector3(30, 80, 3), 1.0);
  const NmpcResult ra = a.Plan(in, f.map), rb = b.Plan(in, f.map);
  EXPECT_EQ(ra.command.rudder_rad, rb.command.rudder_rad);
  EXPECT_EQ(ra.command.stern_rad, rb.command.stern_rad);
  EXPECT_EQ(ra.path.back(), rb.path.back());
  EXPECT_EQ(ra.iterations, rb.iterations);
}

TEST(Nmpc, ANonFiniteStateFallsBackToASafeCommand) {
  Fixture f;
  NmpcPlanner planner(f.s, f.model, *f.flow, f.config());
  NmpcInput in = f.Start(Vector3(30, 30, 3), 0.0);
  in.p_W.x() = std::nan("");
  in.last_command = {0.2, -0.1, 1000};
  const NmpcResult r = planner.Plan(in, f.map);
  EXPECT_TRUE(r.fallback);
  EXPECT_TRUE(std::isfinite(r.command.rudder_rad) && std::isfinite(r.command.stern_rad) && std::isfinite(r.command.rpm));
  EXPECT_NEAR(r.command.rudder_rad, 0.0, 1e-12);  // one step of 30 deg/s takes it back to neutral
}

}  // namespace
}  // namespace auvmap::agent

namespace auvmap::agent {
namespace {

mission::Zone Box(mission::Zone::Kind kind, double n0, double n1, double e0, double e1, double weight = 1.0) {
  mission::Zone z;
  z.kind = kind;
  z.weight = weight;
  z.polygon = {{n0, e0}, {n1, e0}, {n1, e1}, {n0, e1}};
  return z;
}

TEST(NmpcZones, AForbiddenZoneAheadIsAvoided) {
  Fixture f;
  NmpcPlanner planner(f.s, f.model, *f.flow, f.config());
  const NmpcInput in = f.Start(Vector3(20, 60, 3), 0.0);
  mission::MissionWeights w;
  w.revision = 1;
  const mission::Zone zone = Box(mission::Zone::Kind::kForbidden, 32, 60, 58, 62);
  w.zones.push_back(zone);
  ASSERT_FALSE(planner.SetWeights(w));
  const NmpcResult r = planner.Plan(in, f.map);
  const std::vector<Vector3> straight = planner.Rollout(in, std::vector<double>(30, 0.0));
  int inside = 0, inside_straight = 0;
  for (const Vector3& q : r.path) inside += zone.Contains(q.x(), q.y(), q.z()) ? 1 : 0;
  for (const Vector3& q : straight) inside_straight += zone.Contains(q.x(), q.y(), q.z()) ? 1 : 0;
  EXPECT_GE(inside_straight, 2);
  EXPECT_EQ(inside, 0) << r.status;
}

// A current of 0.05 m/s north toward land beyond 26 m north (a coast
// across the square), as a flow read from an ocean-model file has it.
class TowardTheCoast final : public FlowField {
 public:
  Vector3 Velocity(const Vector3& p, double) const override { return IsWater(p) ? Vector3(0.05, 0, 0) : Vector3::Zero(); }
  bool IsWater(const Vector3& p) const override { return p.x() < 26.0; }
  std::string Describe() const override { return "toward a coast at 26 m north"; }
};

TEST(NmpcLand, TheCoastAheadIsAvoidedAndLandIsWorthNothing) {
  Fixture f;
  const TowardTheCoast coast;
  // The map here does not know the land (unknown water ashore would draw
  // the path): only the planner's own cost keeps it at sea.
  NmpcPlanner planner(f.s, f.model, coast, f.config());
  const NmpcInput in = f.Start(Vector3(20, 60, 3), 1.0471975511965976);  // heading 60 deg, onto the coast
  const NmpcResult r = planner.Plan(in, f.map);
  const std::vector<Vector3> straight = planner.Rollout(in, std::vector<double>(30, 0.0));
  int ashore = 0, ashore_straight = 0;
  for (const Vector3& q : r.path) ashore += coast.IsWater(q) ? 0 : 1;
  for (const Vector3& q : straight) ashore_straight += coast.IsWater(q) ? 0 : 1;
  EXPECT_GE(ashore_straight, 2);
  EXPECT_EQ(ashore, 0) << r.status << " straight to " << straight.back().transpose() << ", planned to "
                       << r.path.back().transpose() << " via " << r.path[r.path.size() / 2].transpose();
  // Land's prior variance is not unknown water: a path over it gains
  // nothing.
  f.map.SetLand(LandOf(coast, f.map.grid()));
  EXPECT_EQ(NmpcPlanner::PathInformationGain(f.map, {Vector3(50, 60, 3), Vector3(51, 60, 3)}, 0.01, 1.0), 0.0);
}

TEST(NmpcZones, AnAreaOfHighInterestDrawsThePath) {
  Fixture f;
  NmpcPlanner plain(f.s, f.model, *f.flow, f.config()), drawn(f.s, f.model, *f.flow, f.config());
  // Half the square known, so the unknown strip ahead and the interest
  // area to the east compete.
  const Grid3 g = f.s.grid.ToGrid();
  for (std::size_t n = 0; n < g.size(); ++n)
    if (g.CellCenter(n).y() < 56.0) f.map.SetCell(n, 10.0, 0.2);
  const NmpcInput in = f.Start(Vector3(20, 60, 3), 0.0);
  mission::MissionWeights w;
  w.revision = 2;
  w.alpha_zone = 1.0;
  w.zones.push_back(Box(mission::Zone::Kind::kHighInterest, 20, 60, 64, 90, 3.0));
  ASSERT_FALSE(drawn.SetWeights(w));
  const NmpcResult a = plain.Plan(in, f.map), b = drawn.Plan(in, f.map);
  EXPECT_GT(b.path.back().y(), a.path.back().y() + 1.0) << a.path.back().transpose() << " / " << b.path.back().transpose();
}

TEST(NmpcZones, AnAreaBesideThePathOutOfTheGainsReachDrawsItIn) {
  // Everything unknown, heading north; an area 7 m to the east of the
  // straight path: the gain's gradient does not reach it, the area's
  // attraction does, and only for the vehicle nearest to it.
  Fixture f;
  NmpcPlanner plain(f.s, f.model, *f.flow, f.config()), drawn(f.s, f.model, *f.flow, f.config());
  const NmpcInput in = f.Start(Vector3(20, 60, 3), 0.0);
  mission::MissionWeights w;
  w.revision = 3;
  const mission::Zone zone = Box(mission::Zone::Kind::kHighInterest, 26, 34, 63, 71, 4.0);
  w.zones.push_back(zone);
  ASSERT_FALSE(drawn.SetWeights(w));
  const std::vector<Vector3> straight = drawn.Rollout(in, std::vector<double>(30, 0.0));
  auto inside = [&](const std::vector<Vector3>& path) {
    int n = 0;
    for (const Vector3& q : path) n += zone.Contains(q.x(), q.y(), q.z()) ? 1 : 0;
    return n;
  };
  ASSERT_EQ(inside(straight), 0);
  const NmpcResult a = plain.Plan(in, f.map), b = drawn.Plan(in, f.map);
  EXPECT_EQ(inside(a.path), 0) << a.path.back().transpose();
  EXPECT_GE(inside(b.path), 2) << b.path.back().transpose() << " plain " << a.path.back().transpose();
  EXPECT_TRUE(b.attracted);
  // A peer nearer to the area takes it: this vehicle goes on.
  NmpcInput crowded = in;
  crowded.peers.push_back(PeerPath{2, 0.0, 1.0, {Vector3(29, 67, 3), Vector3(60, 67, 3)}});
  NmpcPlanner other(f.s, f.model, *f.flow, f.config());
  ASSERT_FALSE(other.SetWeights(w));
  EXPECT_FALSE(other.Plan(crowded, f.map).attracted);
}

// The communication-range layer: a peer holding station 20 m to the east,
// the vehicle heading north with 22 m of range. Straight on, the horizon
// ends 25 m from the peer (and the repulsion pushes away); with the layer
// the path bends toward the peer and ends within range. The operator's
// weights turn it off again, and the gateway alone draws as a peer does.
TEST(NmpcComms, TheLayerKeepsTheVehicleWithinRangeOfAPeerOrTheGateway) {
  Fixture f;
  NmpcConfig off = f.config(), on = f.config();
  on.alpha_comms = 1.0;
  on.comms_range_m = 22.0;
  off.comms_range_m = 22.0;
  NmpcInput in = f.Start(Vector3(40, 40, 3), 0.0);
  in.peers.push_back(PeerPath{2, 0.0, 1.0, std::vector<Vector3>(16, Vector3(40, 60, 3))});
  const Vector3 peer(40, 60, 3);
  auto beyond = [&](const std::vector<Vector3>& path) {
    double worst = -1e9;
    for (const Vector3& q : path) worst = std::max(worst, (q - peer).norm() - 22.0);
    return worst;
  };
  NmpcPlanner plain(f.s, f.model, *f.flow, off), kept(f.s, f.model, *f.flow, on);
  const NmpcResult a = plain.Plan(in, f.map), b = kept.Plan(in, f.map);
  EXPECT_GT(beyond(a.path), 2.0) << a.path.back().transpose();
  EXPECT_LT(beyond(b.path), 0.5) << b.path.back().transpose();
  // Off again at run time.
  mission::MissionWeights w;
  w.revision = 1;
  w.alpha_comms = 0.0;
  NmpcPlanner dropped(f.s, f.model, *f.flow, on);
  ASSERT_FALSE(dropped.SetWeights(w));
  EXPECT_NEAR(beyond(dropped.Plan(in, f.map).path), beyond(a.path), 1e-9);
  // No peer, the gateway where the peer was: the same pull.
  NmpcConfig gw = on;
  gw.comms_gateway = peer;
  NmpcInput alone = in;
  alone.peers.clear();
  NmpcPlanner gateway(f.s, f.model, *f.flow, gw);
  EXPECT_LT(beyond(gateway.Plan(alone, f.map).path), 0.5);
  // A bad weight is refused with its field.
  NmpcConfig bad = on;
  bad.alpha_comms = -1.0;
  try {
    NmpcPlanner refused(f.s, f.model, *f.flow, bad);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "planner.alpha_comms = -1: must be finite and >= 0");
  }
}

// With a gateway, a peer counts as a contact only if it reaches the
// gateway without this vehicle. The vehicle heads north with 22 m of
// range, the peer holds station 20 m to its east. With the gateway 15 m
// beyond the peer, the peer is a contact and the vehicle keeps within
// range of it, as without a gateway. With the gateway to the north-west
// (30 m from the vehicle, 47 m from the peer) the two would be an island
// out of touch with the shore: the vehicle bends for the gateway and
// leaves the peer's range. With the gateway 42 m from the peer and a
// second peer, 38 m from the vehicle, in range of both (a chain of two
// links), the first peer counts again: the path is the one it was when
// the peer reached the gateway directly, not one drawn to the second.
TEST(NmpcComms, WithAGatewayOnlyPeersThatReachItAreContacts) {
  Fixture f;
  NmpcConfig on = f.config();
  on.alpha_comms = 1.0;
  on.comms_range_m = 22.0;
  NmpcInput in = f.Start(Vector3(40, 40, 3), 0.0);
  const Vector3 peer(40, 60, 3);
  in.peers.push_back(PeerPath{2, 0.0, 1.0, std::vector<Vector3>(16, peer)});
  auto beyond = [](const std::vector<Vector3>& path, const Vector3& q) {
    double worst = -1e9;
    for (const Vector3& p : path) worst = std::max(worst, (p - q).norm() - 22.0);
    return worst;
  };
  auto plan = [&](const Vector3& gateway, const NmpcInput& input) {
    NmpcConfig c = on;
    c.comms_gateway = gateway;
    NmpcPlanner planner(f.s, f.model, *f.flow, c);
    return planner.Plan(input, f.map).path;
  };
  const std::vector<Vector3> via_peer = plan(Vector3(40, 75, 0), in);
  EXPECT_LT(beyond(via_peer, peer), 0.5) << via_peer.back().transpose();
  const Vector3 shore(60, 18, 0);
  const std::vector<Vector3> island = plan(shore, in);
  EXPECT_GT(beyond(island, peer), 0.5) << island.back().transpose();
  EXPECT_LT((island.back() - shore).norm(), (via_peer.back() - shore).norm() - 3.0)
      << island.back().transpose() << " / " << via_peer.back().transpose();
  NmpcInput chained = in;
  chained.peers.push_back(PeerPath{3, 0.0, 1.0, std::vector<Vector3>(16, Vector3(25, 75, 3))});
  const std::vector<Vector3> chain = plan(Vector3(10, 90, 0), chained);
  EXPECT_LT(beyond(chain, peer), 0.5) << chain.back().transpose();
  EXPECT_LT((chain.back() - via_peer.back()).norm(), 0.3) << chain.back().transpose();  // 1.4 m drawn to the second
}

// The own path's diminishing returns are counted in the water: heading
// into a 0.8 m/s current at 1 m/s the vehicle makes 0.2 m/s over the
// ground, but each second it meets new water. Counted over the ground,
// its next points would sit on water it had just measured and the plan
// would turn off to cover ground; counted in the water it holds its
// course upstream.
TEST(NmpcGain, TheOwnPathsReturnsAreCountedInTheWater) {
  Scenario s = Square();
  s.flow.velocity_m_s = Vector3(0.8, 0.0, 0.0);
  Fixture f(s);
  NmpcPlanner planner(f.s, f.model, *f.flow, f.config());
  NmpcInput in = f.Start(Vector3(60, 60, 3), 3.14159265358979323846);  // heading south, into the current
  const NmpcResult r = planner.Plan(in, f.map);
  double off_course = 0.0;
  for (const Vector3& q : r.path) off_course = std::max(off_course, std::abs(q.y() - 60.0));
  EXPECT_LT(off_course, 2.0) << r.path.back().transpose();
}

// A 120 m stretch of open channel: 0.5 m/s north through the grid, so the
// water at x leaves through the north face after (120 - x) / 0.5 s.
Scenario OpenChannel() {
  Scenario s = Square();
  s.flow.velocity_m_s = Vector3(0.5, 0.0, 0.0);
  s.duration_s = 900.0;
  return s;
}

TEST(NmpcStay, EachCellsResidenceIsTheTimeItsWaterTakesToLeave) {
  Fixture f(OpenChannel());
  NmpcPlanner planner(f.s, f.model, *f.flow, f.config());
  const Grid3 g = f.s.grid.ToGrid();
  for (const double x : {1.0, 41.0, 99.0, 119.0}) {
    const Vector3 p(x, 61.0, 3.0);
    // One trace step is half a cell's crossing (1 m, 2 s here).
    EXPECT_NEAR(planner.ResidenceAt(p), (120.0 - g.CellCenter(*g.CellOf(p)).x()) / 0.5, 2.0) << "x = " << x;
  }
  // A closed basin (no current) keeps all its water: every cell stays the
  // mission's whole length.
  Scenario still = OpenChannel();
  still.flow.velocity_m_s = Vector3::Zero();
  Fixture b(still);
  NmpcPlanner basin(b.s, b.model, *b.flow, b.config());
  EXPECT_EQ(basin.ResidenceAt(Vector3(60, 60, 3)), 900.0);
}

// Near the outflow the water leaves within a minute, against four
// minutes at the inflow: the plan turns back upstream, toward water that
// stays, where without the pull it carries on with the current. In water
// that stays, in a closed basin, or in a mission shorter than any water's
// stay there is no pull.
TEST(NmpcStay, AVehicleInWaterThatLeavesIsDrawnUpstream) {
  Fixture f(OpenChannel());
  const NmpcInput in = f.Start(Vector3(95, 60, 3), 1.5707963267948966);  // heading east, across the flow
  NmpcConfig off = f.config();
  off.alpha_stay = 0.0;
  NmpcPlanner drifting(f.s, f.model, *f.flow, off);
  const NmpcResult free = drifting.Plan(in, f.map);
  EXPECT_FALSE(free.attracted);
  NmpcPlanner staying(f.s, f.model, *f.flow, f.config());
  const NmpcResult pulled = staying.Plan(in, f.map);
  EXPECT_TRUE(pulled.attracted);
  EXPECT_LT(pulled.path.back().x(), free.path.back().x() - 3.0)
      << pulled.path.back().transpose() << " / " << free.path.back().transpose();
  // Where the water stays there is no pull.
  NmpcPlanner upstream(f.s, f.model, *f.flow, f.config());
  EXPECT_FALSE(upstream.Plan(f.Start(Vector3(15, 60, 3), 1.5707963267948966), f.map).attracted);
  // A closed basin, and a mission shorter than the water's stay anywhere.
  Scenario still = OpenChannel();
  still.flow.velocity_m_s = Vector3::Zero();
  Fixture b(still);
  NmpcPlanner basin(b.s, b.model, *b.flow, b.config());
  EXPECT_FALSE(basin.Plan(in, b.map).attracted);
  Scenario brief = OpenChannel();
  brief.duration_s = 30.0;
  Fixture q(brief);
  NmpcPlanner short_mission(q.s, q.model, *q.flow, q.config());
  EXPECT_FALSE(short_mission.Plan(in, q.map).attracted);
}

// Two vehicles, one already sweeping the inflow, the other in water that
// leaves: the other's pull goes to staying water away from the first (the
// band is shared), not to where the first will be. Alone, it heads
// straight upstream.
TEST(NmpcStay, APeerAtTheInflowKeepsItsStretchOfIt) {
  Fixture f(OpenChannel());
  const NmpcInput in = f.Start(Vector3(95, 60, 3), 3.14159265358979323846);  // heading upstream
  NmpcPlanner alone(f.s, f.model, *f.flow, f.config());
  const NmpcResult lone = alone.Plan(in, f.map);
  ASSERT_TRUE(lone.attracted);
  NmpcInput shared = in;
  std::vector<Vector3> sweep;  // across the inflow, heading east, ending on the vehicle's line
  for (int k = 0; k < 16; ++k) sweep.push_back(Vector3(10, 45 + k, 3));
  shared.peers.push_back(PeerPath{2, 0.0, 1.0, sweep});
  NmpcPlanner beside(f.s, f.model, *f.flow, f.config());
  const NmpcResult r = beside.Plan(shared, f.map);
  ASSERT_TRUE(r.attracted);
  EXPECT_GT(std::abs(r.path.back().y() - 60.0), std::abs(lone.path.back().y() - 60.0) + 1.0)
      << r.path.back().transpose() << " / " << lone.path.back().transpose();
}

TEST(NmpcStay, TheScenarioKeysAreRead) {
  Scenario s = ParseScenario("name: t\nplanner: {alpha_stay: 0, stay_below: 0.4}\nvehicles: [{id: 1, start_m: [1, 1, 1]}]");
  EXPECT_EQ(s.planner.alpha_stay, 0.0);
  EXPECT_EQ(s.planner.stay_below, 0.4);
  const NmpcConfig c = NmpcConfig::From(s.planner);
  EXPECT_EQ(c.alpha_stay, 0.0);
  EXPECT_EQ(c.stay_below, 0.4);
}

TEST(NmpcZones, WeightsAreCheckedWithMessages) {
  mission::MissionWeights w;
  w.revision = 5;
  w.alpha_coll = -1;
  EXPECT_EQ(mission::CheckWeights(w).value_or("ok"), "weights[revision 5].alpha_coll = -1: must be finite and >= 0");
  w.alpha_coll = 1;
  w.alpha_comms = std::nan("");
  EXPECT_EQ(mission::CheckWeights(w).value_or("ok"), "weights[revision 5].alpha_comms = nan: must be finite and >= 0");
  w.alpha_comms = 0;
  w.zones.push_back(Box(mission::Zone::Kind::kForbidden, 0, 1, 0, 1));
  w.zones[0].polygon.resize(2);
  EXPECT_EQ(mission::CheckWeights(w).value_or("ok"), "weights[revision 5].zones[0].polygon: 2 vertices: must be 3 to 32");
  w.zones[0] = Box(mission::Zone::Kind::kForbidden, 0, 1, 0, 1);
  w.zones[0].depth_min_m = 10;
  w.zones[0].depth_max_m = 5;
  EXPECT_EQ(mission::CheckWeights(w).value_or("ok"),
            "weights[revision 5].zones[0].depth_min_m = 10: must be finite and <= depth_max_m (5)");
  w.zones[0].depth_min_m = 0;
  EXPECT_FALSE(mission::CheckWeights(w));
  const mission::Zone& z = w.zones[0];
  EXPECT_TRUE(z.Contains(0.5, 0.5, 3));
  EXPECT_FALSE(z.Contains(1.5, 0.5, 3));
  EXPECT_FALSE(z.Contains(0.5, 0.5, 6));
  EXPECT_NEAR(z.BoundaryDistance(0.5, 0.25), 0.25, 1e-12);
}

}  // namespace
}  // namespace auvmap::agent

namespace auvmap::agent {
namespace {

// A slab of two 1 m layers between 2 m and 4 m, over a seabed at 10 m.
Scenario Slab() {
  return ParseScenario(R"(
name: slab
duration_s: 300
grid: {cells: [60, 60, 2], spacing_m: [2, 2, 1], origin_m: [0, 0, 2]}
map: {prior_mean: 10, prior_variance: 1, process_noise: 0}
flow: {kind: uniform, velocity_m_s: [0.0, 0.0, 0]}
terrain: {seabed_depth_m: 10}
sensor: {noise_variance: 0.01}
planner: {kind: nmpc, cruise_speed_m_s: 1.0}
vehicles:
  - {id: 1, start_m: [20, 60, 2.5]}
)");
}

TEST(Nmpc, DivesToTheUnknownLayerAndKeepsInsideTheGridsFaces) {
  // One layer known to the sensor's accuracy, the other unknown: the plan
  // goes to the unknown layer's centre, and over a long run the predicted
  // depths stay within the depth margin of the grid's top and bottom faces
  // (a sample taken outside the grid is lost).
  for (const bool known_top : {true, false}) {
    SCOPED_TRACE(known_top ? "top layer known" : "bottom layer known");
    Fixture f{Slab()};
    const Grid3 g = f.s.grid.ToGrid();
    for (std::size_t n = 0; n < g.size(); ++n)
      if ((g.Unlinear(n).k == 0) == known_top) f.map.SetCell(n, 10.0, 0.01);
    const NmpcConfig c = f.config();
    NmpcPlanner planner(f.s, f.model, *f.flow, c);
    const NmpcResult r = planner.Plan(f.Start(Vector3(20, 60, known_top ? 2.5 : 3.5), 0.0), f.map);
    ASSERT_FALSE(r.fallback) << r.status;
    const double target = known_top ? 3.5 : 2.5;
    EXPECT_LT(std::abs(r.path.back().z() - target), 0.3) << "plan ends at " << r.path.back().z() << " m";
    for (const Vector3& q : r.path) {
      EXPECT_GE(q.z(), 2.0 + c.depth_margin_m - 0.05);
      EXPECT_LE(q.z(), 4.0 - c.depth_margin_m + 0.05);
    }
  }
}

// The scenario's planner.flat_gain: 0 keeps the horizon fixed: no
// attraction, Hp points.
void ExpectFixedHorizon(Fixture& f, const NmpcInput& in) {
  f.s.planner.flat_gain = 0.0;
  NmpcPlanner fixed(f.s, f.model, *f.flow, f.config());
  const NmpcResult r = fixed.Plan(in, f.map);
  EXPECT_FALSE(r.attracted);
  EXPECT_EQ(r.path.size(), 15u);
}

// A sample updates its own layer only. Unknown water lies in a corridor
// ahead, in both layers; a peer's plan runs along the corridor in one of
// them. The vehicle, in the top layer, keeps to it when the peer's plan
// is in the bottom layer, and dives to the bottom layer's water when the
// peer's plan takes the top layer's. (Counted by the distance in 3D, a
// peer a metre below would take most of the top layer's water too.)
TEST(NmpcGain, APeersPlanInAnotherLayerTakesNoneOfThisLayersWater) {
  Fixture f{Slab()};
  const Grid3 g = f.s.grid.ToGrid();
  for (std::size_t n = 0; n < g.size(); ++n)
    if (std::abs(g.CellCenter(n).y() - 60.0) > 2.0) f.map.SetCell(n, 10.0, 0.01);
  // Heading north in the top layer, near its lower face (at a layer's
  // centre, beside a peer's plan there, the depth's gradient is zero).
  const NmpcInput base = f.Start(Vector3(20, 60, 2.85), 0.0);
  // The plan's end depth and cost with the peer's plan at peer_z (none: NaN).
  auto plan = [&](double peer_z) {
    NmpcInput in = base;
    if (!std::isnan(peer_z)) {
      std::vector<Vector3> track;
      for (int k = 0; k <= 40; ++k) track.push_back(Vector3(20.0 + k, 60.0, peer_z));
      in.peers.push_back(PeerPath{2, 500.0, 1.0, track});  // planned for later: no repulsion now
    }
    NmpcPlanner planner(f.s, f.model, *f.flow, f.config());
    return planner.Plan(in, f.map);
  };
  const NmpcResult alone = plan(std::nan("")), below = plan(3.5), beside = plan(2.5);
  ASSERT_FALSE(below.fallback || beside.fallback);
  EXPECT_LT(below.path.back().z(), 3.0);
  EXPECT_GT(beside.path.back().z(), 3.0);
  // The peer below takes little of the vehicle's water: the plan costs
  // under 0.6 of the one beside the peer (by the distance in 3D the two
  // cost the same, 7.43 and 7.41; alone it costs 0.63).
  EXPECT_LT(below.cost, 0.6 * beside.cost) << alone.cost;
}

TEST(Nmpc, AFlatGainDrawsTheHorizonTowardTheRemainingUnknown) {
  // Everything known except a patch 50 m to the east, out of the horizon's
  // reach: the gain ahead is flat, so the end of the plan is drawn toward
  // the patch.
  Fixture f;
  const Grid3 g = f.s.grid.ToGrid();
  for (std::size_t n = 0; n < g.size(); ++n) {
    const Vector3 c = g.CellCenter(n);
    if (!(c.y() > 100 && c.x() > 40 && c.x() < 80)) f.map.SetCell(n, 10.0, 0.01);
  }
  NmpcPlanner planner(f.s, f.model, *f.flow, f.config());
  const NmpcInput in = f.Start(Vector3(60, 50, 3), 0.0);  // heading north
  // The gain must stay flat for flat_for_steps solves in a row first: a
  // dip of a few seconds passes by itself.
  const int wait = planner.config().flat_for_steps;
  ASSERT_GT(wait, 1);
  for (int n = 1; n < wait; ++n) {
    const NmpcResult early = planner.Plan(in, f.map);
    EXPECT_FALSE(early.attracted) << "solve " << n;
    EXPECT_EQ(early.path.size(), 15u);
  }
  const NmpcResult r = planner.Plan(in, f.map);
  EXPECT_TRUE(r.attracted);
  EXPECT_EQ(r.path.size(), 30u);  // the horizon grew to flat_horizon_steps
  const std::vector<Vector3> straight = planner.Rollout(in, std::vector<double>(30, 0.0));
  EXPECT_GT(r.path.back().y(), straight.back().y() + 2.0);  // turned east, toward the patch
  // A solve with gain ahead starts the count again.
  const FieldMap unknown(g, f.s.map);
  EXPECT_FALSE(planner.Plan(in, unknown).attracted);
  EXPECT_FALSE(planner.Plan(in, f.map).attracted);

  ExpectFixedHorizon(f, in);
}

TEST(Nmpc, AFlatGainOfZeroKeepsTheHorizonFixedWhereTheGainReadsBelowZero) {
  // Unknown water west of y = 40 m, known east of it; the vehicle runs
  // north a third of a cell past the first known cell's centre, where the
  // bicubic reading of the gain dips below zero (Catmull-Rom through 1, 0,
  // 0, 0 gives -t (1 - t)^2 / 2 there). A mean below zero along the
  // straight start is no flat gain to extend the horizon for.
  Fixture f;
  const Grid3 g = f.s.grid.ToGrid();
  for (std::size_t n = 0; n < g.size(); ++n)
    if (g.CellCenter(n).y() > 40.0) f.map.SetCell(n, 10.0, 0.01);
  const NmpcInput in = f.Start(Vector3(20, 41.0 + 2.0 / 3.0, 3), 0.0);  // heading north
  // The premise: a threshold just above zero finds the straight start flat,
  // so its mean gain is at most zero.
  f.s.planner.flat_gain = 1e-9;
  f.s.planner.flat_for_steps = 1;
  NmpcPlanner tiny(f.s, f.model, *f.flow, f.config());
  EXPECT_TRUE(tiny.Plan(in, f.map).attracted);
  ExpectFixedHorizon(f, in);
}

}  // namespace
}  // namespace auvmap::agent
