// The autopilot flying the REMUS 100 model: heading, depth and speed steps
// settle without a large overshoot, the pitch stays near its limit, and
// setpoints are held within the vehicle's limits, each named.
#include "auvmap/common/autopilot.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "auvmap/common/config_files.hpp"
#include "auvmap/common/source_dir.hpp"

namespace auvmap {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Flight {
  double final_heading_error = 0, max_heading_overshoot = 0, final_depth_error = 0, max_abs_pitch = 0,
         final_speed = 0, max_depth_overshoot = 0;
};

// Flies `seconds` from a steady start at 1.5 m/s, heading 0, depth 5 m,
// toward sp with the autopilot at 10 Hz on RK4 at 0.02 s.
Flight Fly(const VehicleModel& model, const Setpoints& sp, double seconds) {
  const Autopilot ap(model);
  VehicleState s;
  s.eta[2] = 5.0;
  s.nu[0] = 1.5;
  s.actuators.rpm = ap.RpmFor(1.5);
  Flight f;
  ActuatorState cmd;
  const double dz0 = sp.depth_m - 5.0;
  for (int k = 0; k < static_cast<int>(seconds / 0.02); ++k) {
    if (k % 5 == 0) cmd = ap.Command(s.eta.segment<3>(3), s.nu, s.eta[2], sp);
    model.Step(s, cmd, Vector3::Zero(), 0.02, Integrator::kRk4);
    const double e = std::remainder(s.eta[5] - sp.heading_rad, 2 * kPi);
    if (sp.heading_rad > 0) f.max_heading_overshoot = std::max(f.max_heading_overshoot, e);
    f.max_abs_pitch = std::max(f.max_abs_pitch, std::abs(s.eta[4]));
    if (dz0 != 0) f.max_depth_overshoot = std::max(f.max_depth_overshoot, (s.eta[2] - sp.depth_m) * (dz0 > 0 ? 1 : -1));
  }
  f.final_heading_error = std::abs(std::remainder(s.eta[5] - sp.heading_rad, 2 * kPi));
  f.final_depth_error = std::abs(s.eta[2] - sp.depth_m);
  f.final_speed = s.nu[0];
  return f;
}

TEST(Autopilot, AHeadingStepSettles) {
  const VehicleModel model(ReferenceVehicle());
  const Flight f = Fly(model, Setpoints{kPi / 2, 5.0, 1.5}, 60.0);
  EXPECT_LT(f.final_heading_error, 2.0 * kPi / 180);
  EXPECT_LT(f.max_heading_overshoot, 10.0 * kPi / 180);
}

TEST(Autopilot, ADepthStepSettlesWithThePitchLimited) {
  const VehicleModel model(ReferenceVehicle());
  const Flight f = Fly(model, Setpoints{0.0, 10.0, 1.5}, 90.0);
  EXPECT_LT(f.final_depth_error, 0.3);
  EXPECT_LT(f.max_depth_overshoot, 1.0);
  EXPECT_LT(f.max_abs_pitch, model.params().autopilot.max_pitch_rad + 0.1);
  const Flight up = Fly(model, Setpoints{0.0, 2.0, 1.5}, 90.0);
  EXPECT_LT(up.final_depth_error, 0.3);
}

TEST(Autopilot, ASpeedStepReachesTheSpeed) {
  const VehicleModel model(ReferenceVehicle());
  for (double speed : {1.0, 2.0}) {
    const Flight f = Fly(model, Setpoints{0.0, 5.0, speed}, 120.0);
    EXPECT_NEAR(f.final_speed, speed, 0.05 * speed) << speed;
  }
}

TEST(Autopilot, SetpointsAreHeldWithinTheLimitsEachNamed) {
  AutopilotParams p;
  std::vector<std::string> why;
  const Setpoints in{-kPi / 2, 140.0, 3.0};
  const Setpoints out = ClampSetpoints(in, p, &why);
  EXPECT_NEAR(out.heading_rad, 1.5 * kPi, 1e-12);
  EXPECT_EQ(out.depth_m, 100.0);
  EXPECT_EQ(out.speed_m_s, 2.5);
  ASSERT_EQ(why.size(), 2u);
  EXPECT_EQ(why[0], "depth 140 m deeper than the maximum 100 m");
  EXPECT_EQ(why[1], "speed 3 m/s above the maximum 2.5 m/s");
  why.clear();
  const Setpoints low = ClampSetpoints(Setpoints{0.5, 0.1, 0.2}, p, &why);
  EXPECT_EQ(low.depth_m, 0.5);
  EXPECT_EQ(low.speed_m_s, 0.5);
  EXPECT_EQ(why, (std::vector<std::string>{"depth 0.1 m shallower than the minimum 0.5 m",
                                           "speed 0.2 m/s below the minimum 0.5 m/s"}));
  why.clear();
  ClampSetpoints(Setpoints{1.0, 10.0, 1.5}, p, &why);
  EXPECT_TRUE(why.empty());
}

TEST(Autopilot, TheVehicleFilesSectionIsChecked) {
  std::string base = ReadTextFile(SourceDir() + "/vehicles/remus100.yaml", "vehicle file");
  base = base.substr(0, base.find("autopilot:"));  // the file's own section replaced
  auto message = [&](const std::string& extra) {
    try {
      ParseVehicle(base + extra, "v");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message("autopilot: {max_depth_m: 0.2, min_depth_m: 0.5}\n"),
            "autopilot.max_depth_m = 0.2: must be > autopilot.min_depth_m");
  EXPECT_EQ(message("autopilot: {gain: 3}\n").rfind("autopilot.gain: unknown key", 0), 0u);
  EXPECT_EQ(message(""), "accepted");
  EXPECT_EQ(ParseVehicle(base, "v").autopilot.max_depth_m, 100.0);  // the defaults are the file's
}

}  // namespace
}  // namespace auvmap
