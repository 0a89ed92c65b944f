// The lawnmower: lanes split among the vehicles of a layer, and the
// guidance and autopilots flying them with the REMUS 100 model.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "auvmap/agent/lawnmower.hpp"
#include "auvmap/common/demand.hpp"
#include "auvmap/common/source_dir.hpp"

namespace auvmap::agent {
namespace {

Scenario Field() {
  return ParseScenario(R"(
name: field
duration_s: 600
grid: {cells: [40, 20, 2], spacing_m: [5, 5, 5], origin_m: [0, 0, 5]}
flow: {kind: uniform, velocity_m_s: [0, 0, 0]}
planner: {kind: lawnmower, lane_spacing_m: 25, cruise_speed_m_s: 1.5}
vehicles:
  - {id: 1, start_m: [2, 2, 7]}
  - {id: 2, start_m: [2, 60, 7]}
  - {id: 3, start_m: [2, 30, 12]}
)");
}

TEST(Lawnmower, LanesSplitTheLayerAmongItsVehicles) {
  const Scenario s = Field();
  const VehicleModel m(ReferenceVehicle());
  const Lawnmower a(s, 1, m), b(s, 2, m), c(s, 3, m);
  for (const Vector3& w : a.route()) {
    EXPECT_LT(w.y(), 50.0);
    EXPECT_DOUBLE_EQ(w.z(), 7.5);  // the upper layer's centre
  }
  for (const Vector3& w : b.route()) EXPECT_GT(w.y(), 50.0);
  for (const Vector3& w : c.route()) EXPECT_DOUBLE_EQ(w.z(), 12.5);  // alone on the lower layer
  EXPECT_EQ(a.route().size(), 4u);  // lanes at 12.5 and 37.5 m east
  EXPECT_EQ(c.route().size(), 8u);  // four lanes over the full width
  EXPECT_THROW(Lawnmower(s, 9, m), InputError);
}

// Land east of 80 m and north of 60 m (a corner of the field, as an
// ocean-model file has it).
class Corner final : public FlowField {
 public:
  Vector3 Velocity(const Vector3&, double) const override { return Vector3::Zero(); }
  bool IsWater(const Vector3& p) const override { return !(p.y() > 80.0 && p.x() > 60.0); }
  std::string Describe() const override { return "land in the north-east corner"; }
};

TEST(Lawnmower, LanesAreFlownOverWaterOnly) {
  const Scenario s = Field();
  const VehicleModel m(ReferenceVehicle());
  const Corner corner;
  const Lawnmower dry(s, 2, m), wet(s, 2, m, GuidanceConfig{}, &corner);
  ASSERT_EQ(wet.route().size(), dry.route().size());
  for (const Vector3& w : wet.route()) EXPECT_TRUE(corner.IsWater(w)) << w.transpose();
  // The lane at 87.5 m east ends half a lane (12.5 m) short of its last
  // point in water (57.5 m north, tested every cell), the one at 62.5 m
  // runs the field's whole length.
  double longest_wet = 0.0, longest_dry = 0.0;
  for (std::size_t i = 0; i + 1 < wet.route().size(); i += 2) {
    const double lane = wet.route()[i].y(), len = std::abs(wet.route()[i + 1].x() - wet.route()[i].x());
    if (lane > 80.0) {
      EXPECT_NEAR(std::max(wet.route()[i].x(), wet.route()[i + 1].x()), 57.5 - 12.5, 1e-9);
    }
    longest_wet = std::max(longest_wet, len);
    longest_dry = std::max(longest_dry, std::abs(dry.route()[i + 1].x() - dry.route()[i].x()));
  }
  EXPECT_DOUBLE_EQ(longest_wet, longest_dry);
}

TEST(Lawnmower, TheVehiclesLeftTakeOverTheLanesOfOneThatLeaves) {
  const Scenario s = Field();  // vehicles 1 and 2 share the upper layer, 100 m wide
  const VehicleModel m(ReferenceVehicle());
  Lawnmower a(s, 1, m);
  EXPECT_FALSE(a.SetLive({}, Vector3(100, 30, 7)));  // nobody gone: unchanged
  EXPECT_FALSE(a.SetLive({3}, Vector3(100, 30, 7)));  // 3 is on the other layer
  // Vehicle 2 leaves while vehicle 1 is near the north end of its lane at
  // 37.5 m east: it takes the whole layer, from the lane nearest to it
  // (37.5 m), flown southward from its nearer end.
  EXPECT_TRUE(a.SetLive({2}, Vector3(180, 36, 7)));
  EXPECT_EQ(a.live(), std::vector<int>({1}));
  double east_max = 0.0;
  for (const Vector3& w : a.route()) east_max = std::max(east_max, w.y());
  EXPECT_DOUBLE_EQ(east_max, 87.5);  // vehicle 2's lanes (62.5, 87.5) are now its own
  EXPECT_EQ(a.route().size(), 8u);
  EXPECT_DOUBLE_EQ(a.route()[0].y(), 37.5);
  EXPECT_GT(a.route()[0].x(), a.route()[1].x());  // southward first
  EXPECT_FALSE(a.SetLive({2}, Vector3(100, 30, 7)));
  // Vehicle 2 comes back: the west half again.
  EXPECT_TRUE(a.SetLive({}, Vector3(100, 80, 7)));
  for (const Vector3& w : a.route()) EXPECT_LT(w.y(), 50.0);
}

TEST(Lawnmower, FliesItsLanesInSkipOrderWithinLimits) {
  // 400 m lanes 25 m apart: closer than the turning circle, so the lanes
  // come in skip order and each turn overshoots a little; the check is on
  // the middle of the lanes.
  Scenario s = Field();
  s.grid.cells = {80, 20, 2};
  const VehicleModel m(ReferenceVehicle());
  Lawnmower plan(s, 3, m);
  VehicleState st;
  st.eta << 2, 30, 12, 0, 0, 0;
  const VehicleParams& p = m.params();
  double worst_cross = 0.0, worst_depth = 0.0;
  double speed_sum = 0.0;
  int speed_n = 0;
  EXPECT_NEAR(plan.turn_diameter_m(), 40.0, 5.0);
  EXPECT_EQ(plan.route()[2].y(), 62.5);  // 12.5 -> 62.5: two lanes skipped
  for (int k = 0; k < 1200; ++k) {  // 1200 s, a command every second
    const PlanOutput out = plan.Step(st.eta.head<3>(), st.eta.tail<3>(), st.nu);
    ASSERT_LE(std::abs(out.command.rudder_rad), p.rudder.max_angle_rad);
    ASSERT_LE(std::abs(out.command.stern_rad), p.stern_plane.max_angle_rad);
    ASSERT_LE(out.command.rpm, p.propeller.max_rpm);
    ASSERT_EQ(out.path.size(), 15u);
    for (int n = 0; n < 50; ++n) m.Step(st, out.command, Vector3::Zero(), 0.02, Integrator::kRk4);
    // On the straight part of a lane (away from its ends), after settling.
    const double north = st.eta[0];
    if (k > 60 && north > 120 && north < 280) {
      double d = 1e9;
      for (double lane = 12.5; lane < 100; lane += 25) d = std::min(d, std::abs(st.eta[1] - lane));
      worst_cross = std::max(worst_cross, d);
      worst_depth = std::max(worst_depth, std::abs(st.eta[2] - 12.5));
      speed_sum += st.nu.head<3>().norm();
      ++speed_n;
    }
  }
  ASSERT_GT(speed_n, 100);
  EXPECT_LT(worst_cross, 3.0);
  EXPECT_LT(worst_depth, 0.5);
  EXPECT_NEAR(speed_sum / speed_n, 1.5, 0.1);
}

}  // namespace
}  // namespace auvmap::agent
