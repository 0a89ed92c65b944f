// The REMUS 100 model against closed forms and its published behaviour.
#include "auvmap/common/config_files.hpp"
#include "auvmap/common/vehicle_model.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/source_dir.hpp"

namespace auvmap {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;


// Runs with a held command; returns the final state.
VehicleState Simulate(const VehicleModel& m, ActuatorState cmd, double seconds, Vector3 current = Vector3::Zero(),
                 Integrator integrator = Integrator::kRk4, VehicleState s = {}) {
  const int steps = static_cast<int>(std::lround(seconds / 0.02));
  for (int k = 0; k < steps; ++k) m.Step(s, cmd, current, 0.02, integrator);
  return s;
}

TEST(VehicleModel, MassIsTheDisplacedSpheroid) {
  const VehicleModel m(ReferenceVehicle());
  EXPECT_NEAR(m.mass_kg(), 4.0 / 3.0 * kPi * 1026 * 0.8 * 0.095 * 0.095, 1e-9);
  // M is symmetric positive definite; added mass is positive on the diagonal.
  EXPECT_LT((m.mass_matrix() - m.mass_matrix().transpose()).norm(), 1e-12);
  EXPECT_GT(m.mass_matrix().llt().matrixL().toDenseMatrix().diagonal().minCoeff(), 0.0);
  EXPECT_GT(m.added_mass().diagonal().minCoeff(), 0.0);
}

TEST(VehicleModel, ZeroInputStaysAtRestWhenNeutralAndTrimmed) {
  const VehicleModel m(ReferenceVehicle());
  VehicleState s0;
  s0.eta[2] = 10.0;
  const VehicleState s = Simulate(m, {}, 120.0, Vector3::Zero(), Integrator::kRk4, s0);
  EXPECT_LT(s.nu.norm(), 1e-12);
  EXPECT_LT((s.eta - s0.eta).norm(), 1e-12);
}

TEST(VehicleModel, SteadySpeedMatchesThePublishedFigureAndScalesWithRpm) {
  // Published: 2.5 m/s at 1525 rpm in still water. The model's thrust and
  // drag are both quadratic at speed, so the speed is close to proportional
  // to rpm; the linear low-speed damping makes it a little less at low rpm.
  const VehicleModel m(ReferenceVehicle());
  const double full = Simulate(m, {0, 0, 1525}, 90.0).nu.head<3>().norm();
  const double half = Simulate(m, {0, 0, 762.5}, 120.0).nu.head<3>().norm();
  EXPECT_NEAR(full, 2.5, 0.125);  // 5%: the published figure is rounded to 0.1 m/s
  EXPECT_NEAR(half / full, 0.5, 0.05);
  // Settled: the speed no longer changes.
  const VehicleState a = Simulate(m, {0, 0, 1525}, 90.0), b = Simulate(m, {0, 0, 1525}, 100.0);
  EXPECT_NEAR(a.nu[0], b.nu[0], 1e-4);
}

TEST(VehicleModel, CurrentDriftsAPassiveVehicleWithTheWater) {
  const VehicleModel m(ReferenceVehicle());
  VehicleState s0;
  s0.eta[2] = 10.0;
  const Vector3 current(0.0, 0.5, 0.0);  // 0.5 m/s toward east
  const VehicleState s = Simulate(m, {}, 300.0, current, Integrator::kRk4, s0);
  const Vector3 ground = RotationZyx(s.eta[3], s.eta[4], s.eta[5]) * s.nu.head<3>();
  EXPECT_NEAR(ground[1], 0.5, 0.01);
  EXPECT_NEAR(ground[0], 0.0, 0.01);
  EXPECT_GT(s.eta[1], 0.5 * 300.0 * 0.8);  // it carried the vehicle most of 150 m
}

TEST(VehicleModel, RudderTurnsAreMirrorImages) {
  VehicleParams p = ReferenceVehicle();
  p.propeller.roll_moment_scale = 0.0;  // the propeller torque breaks the mirror
  const VehicleModel m(p);
  const VehicleState a = Simulate(m, {0.1, 0, 1200}, 60.0), b = Simulate(m, {-0.1, 0, 1200}, 60.0);
  EXPECT_NEAR(a.eta[0], b.eta[0], 1e-9);
  EXPECT_NEAR(a.eta[1], -b.eta[1], 1e-9);
  EXPECT_NEAR(a.eta[5], -b.eta[5], 1e-9);
  EXPECT_NEAR(a.eta[2], b.eta[2], 1e-9);
  // A positive rudder angle pushes the tail to port: the bow turns to starboard.
  EXPECT_GT(a.nu[5], 0.0);
}

TEST(VehicleModel, TurningCircleIsSteadyAndClosed) {
  // 15 deg of rudder (the limit) at full rpm: the yaw rate settles and the
  // track is a circle (its points keep one distance from the centre), of
  // about 37 m diameter (23 lengths).
  const VehicleModel m(ReferenceVehicle());
  VehicleState s = Simulate(m, {15 * kPi / 180, 0, 1525}, 60.0);
  const double r0 = s.nu[5];
  const double speed = s.nu.head<2>().norm();
  const double radius = speed / std::abs(r0);
  // Centre: to starboard of the velocity direction.
  const double course = s.eta[5] + std::atan2(s.nu[1], s.nu[0]);
  const Vector3 centre(s.eta[0] - radius * std::sin(course), s.eta[1] + radius * std::cos(course), 0.0);
  double worst = 0.0;
  for (int k = 0; k < 40; ++k) {
    s = Simulate(m, {15 * kPi / 180, 0, 1525}, 1.0, Vector3::Zero(), Integrator::kRk4, s);
    const double d = std::hypot(s.eta[0] - centre[0], s.eta[1] - centre[1]);
    worst = std::max(worst, std::abs(d - radius) / radius);
  }
  EXPECT_NEAR(s.nu[5], r0, 0.01 * std::abs(r0));
  EXPECT_LT(worst, 0.02);
  EXPECT_GT(2 * radius, 20.0);
  EXPECT_LT(2 * radius, 80.0);
}

TEST(VehicleModel, SternPlaneStepPitchesAndSettles) {
  // A negative stern-plane angle pushes the tail down: the bow rises, the
  // vehicle climbs, and the pitch settles where fin, hull lift and the
  // metacentric restoring moment balance.
  const VehicleModel m(ReferenceVehicle());
  VehicleState s0;
  s0.eta[2] = 20.0;
  VehicleState s = Simulate(m, {0, 0, 1525}, 30.0, Vector3::Zero(), Integrator::kRk4, s0);
  s = Simulate(m, {0, -5 * kPi / 180, 1525}, 20.0, Vector3::Zero(), Integrator::kRk4, s);
  const double theta20 = s.eta[4];
  const double z20 = s.eta[2];
  s = Simulate(m, {0, -5 * kPi / 180, 1525}, 10.0, Vector3::Zero(), Integrator::kRk4, s);
  EXPECT_GT(theta20, 0.0);
  EXPECT_LT(s.eta[2], z20);                // climbing
  EXPECT_NEAR(s.eta[4], theta20, 0.05 * theta20);  // settled within 5%
  EXPECT_LT(std::abs(s.nu[4]), 1e-3);
}

// The published model's figures (Fossen's remus100, the version the
// vehicle file cites, run open-loop from rest with its own Euler at 5 ms
// until settled): at 900 rpm, 10 deg of rudder turns on a circle of 28.12 m
// radius at 1.493 m/s, and a 5 deg stern-plane step settles at -7.116 deg
// of pitch. The shipped file must give the same turn and pitch, to 2%
// (the integrators differ; the hull, fins and propeller do not).
TEST(VehicleModel, ShippedFileTurnsAndPitchesAsThePublishedModel) {
  const VehicleModel m(ReferenceVehicle());
  VehicleState s0;
  s0.eta[2] = 20.0;
  const VehicleState turn = Simulate(m, {10 * kPi / 180, 0, 900}, 200.0, Vector3::Zero(), Integrator::kRk4, s0);
  const double speed = turn.nu.head<2>().norm();
  EXPECT_NEAR(speed, 1.493, 0.02 * 1.493);
  EXPECT_NEAR(speed / std::abs(turn.nu[5]), 28.12, 0.02 * 28.12);
  const VehicleState pitch = Simulate(m, {0, 5 * kPi / 180, 900}, 120.0, Vector3::Zero(), Integrator::kRk4, s0);
  EXPECT_NEAR(pitch.eta[4] * 180 / kPi, -7.116, 0.02 * 7.116);
  EXPECT_LT(std::abs(pitch.nu[4]), 1e-4);  // settled
}

TEST(VehicleModel, KineticEnergyDecaysWithoutThrust) {
  const VehicleModel m(ReferenceVehicle());
  VehicleState s;
  s.eta[2] = 10.0;
  s.nu << 2.0, 0.1, -0.1, 0.0, 0.02, 0.05;
  double energy = 0.5 * s.nu.dot(m.mass_matrix() * s.nu);
  for (int k = 0; k < 300; ++k) {
    s = Simulate(m, {}, 0.2, Vector3::Zero(), Integrator::kRk4, s);
    const double e = 0.5 * s.nu.dot(m.mass_matrix() * s.nu);
    // Restoring energy can move a little back into motion; the total of
    // kinetic and (tiny) potential energy never grows.
    const double potential = m.mass_kg() * 9.81 * 0.02 * (1 - std::cos(s.eta[3]) * std::cos(s.eta[4]));
    ASSERT_LE(e + potential, energy + 1e-9) << "at step " << k;
    energy = e + potential;
  }
  EXPECT_LT(energy, 0.05 * 0.5 * 2.0 * 2.0 * m.mass_matrix()(0, 0));
}

// Reads the shipped vehicle file's text.
std::string RemusText() {
  std::ifstream in(SourceDir() + "/vehicles/remus100.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string Replaced(std::string text, const std::string& from, const std::string& to) {
  for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

TEST(VehicleModel, ActuatorsObeyHardAndRateLimits) {
  // The shipped fins' rate bound is the lag's fastest swing, so it never
  // binds: a servo of 30 deg/s and a propeller of 1000 rpm/s show the
  // bound at work.
  std::string text = Replaced(RemusText(), "max_rate_rad_s: 5.235987756", "max_rate_rad_s: 0.5235987756");
  text = Replaced(text, "max_rate_rpm_s: 3050", "max_rate_rpm_s: 1000");
  const VehicleModel m(ParseVehicle(text, "remus100 with slow servos"));
  VehicleState s;
  s.eta[2] = 10.0;
  s = Simulate(m, {1.0, -1.0, 5000}, 0.2, Vector3::Zero(), Integrator::kSemiImplicitEuler, s);
  EXPECT_NEAR(s.actuators.rudder_rad, 0.2 * 30 * kPi / 180, 1e-9);  // 30 deg/s for 0.2 s
  EXPECT_NEAR(s.actuators.stern_rad, -0.2 * 30 * kPi / 180, 1e-9);
  EXPECT_NEAR(s.actuators.rpm, 200.0, 1e-9);                         // 1000 rpm/s
  s = Simulate(m, {1.0, -1.0, 5000}, 10.0, Vector3::Zero(), Integrator::kSemiImplicitEuler, s);
  EXPECT_NEAR(s.actuators.rudder_rad, 15 * kPi / 180, 1e-6);  // the hard limit
  EXPECT_NEAR(s.actuators.stern_rad, -15 * kPi / 180, 1e-6);
  EXPECT_LE(s.actuators.rpm, 1525.0);
  // The shipped file: the lag alone (each 0.02 s step closes a fifth of
  // the gap at 0.1 s), not the bound.
  const VehicleModel shipped(ReferenceVehicle());
  VehicleState f;
  f.eta[2] = 10.0;
  f = Simulate(shipped, {1.0, 0, 0}, 0.1, Vector3::Zero(), Integrator::kSemiImplicitEuler, f);
  EXPECT_NEAR(f.actuators.rudder_rad / (15 * kPi / 180), 1 - std::pow(0.8, 5), 1e-9);
}

TEST(VehicleModel, SemiImplicitEulerAgreesWithRk4AtTheDefaultStep) {
  const VehicleModel m(ReferenceVehicle());
  VehicleState s0;
  s0.eta[2] = 10.0;
  const ActuatorState cmd{0.1, -0.05, 1200};
  const VehicleState a = Simulate(m, cmd, 60.0, Vector3::Zero(), Integrator::kRk4, s0);
  const VehicleState b = Simulate(m, cmd, 60.0, Vector3::Zero(), Integrator::kSemiImplicitEuler, s0);
  const double travelled = 60.0 * a.nu.head<3>().norm();
  EXPECT_LT((a.eta.head<3>() - b.eta.head<3>()).norm(), 0.01 * travelled);
}

TEST(VehicleModel, ReproducesTheReferenceModelStepResponse) {
  // The reference response (common/vehicle/test/data, computed with the remus100
  // model of Fossen's Python Vehicle Simulator): 150 s of rudder, stern-plane
  // and propeller steps from rest, over 300 m of climbing turns. The
  // reference has no actuator rate limits and the shipped file's never bind;
  // with the same semi-implicit Euler at 0.02 s the two models must agree to
  // rounding.
  const VehicleModel m(ReferenceVehicle());
  std::ifstream in(SourceDir() + "/common/vehicle/test/data/remus100_reference_steps.csv");
  ASSERT_TRUE(in.good());
  std::vector<std::vector<double>> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#' || line[0] == 't') continue;
    std::vector<double> row;
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) row.push_back(std::stod(cell));
    ASSERT_EQ(row.size(), 13u);
    rows.push_back(row);
  }
  ASSERT_EQ(rows.size(), 151u);
  const double five = 5.0 * kPi / 180.0;
  VehicleState s;
  s.eta[2] = 10.0;
  double worst_p = 0.0, worst_angle = 0.0, worst_nu = 0.0;
  for (int k = 0; k <= 7500; ++k) {
    const double t = 0.02 * k;
    if (k % 50 == 0) {
      const std::vector<double>& r = rows[static_cast<std::size_t>(k / 50)];
      ASSERT_NEAR(r[0], t, 1e-9);
      for (int i = 0; i < 3; ++i) worst_p = std::max(worst_p, std::abs(s.eta[i] - r[1 + i]));
      for (int i = 3; i < 6; ++i) worst_angle = std::max(worst_angle, std::abs(s.eta[i] - r[1 + i]));
      for (int i = 0; i < 6; ++i) worst_nu = std::max(worst_nu, std::abs(s.nu[i] - r[7 + i]));
    }
    // Each input row holds from its time on (t = 50 and 100 s switch).
    const ActuatorState cmd{t < 100.0 - 1e-9 ? five : 0.0, t < 50.0 - 1e-9 ? -five : 0.0, 1525.0};
    m.Step(s, cmd, Vector3::Zero(), 0.02, Integrator::kSemiImplicitEuler);
  }
  // The file carries 10 significant digits: 1e-6 m at 300 m.
  EXPECT_LT(worst_p, 1e-5);
  EXPECT_LT(worst_angle, 1e-8);
  EXPECT_LT(worst_nu, 1e-8);
}

TEST(VehicleFile, RulesNameFieldValueAndRule) {
  const std::string base = RemusText();
  // The shipped file with one piece replaced.
  auto error_of = [&](const std::string& from, const std::string& to) {
    std::string text = base;
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    try {
      ParseVehicle(text, "test");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NO_THROW(ParseVehicle(base, "test"));
  EXPECT_THAT(error_of("hull:\n", "hull:\n  bogus: 1\n"), HasSubstr("hull.bogus: unknown key"));
  EXPECT_THAT(error_of("length_m: 1.6", "length_m: -1"), HasSubstr("hull.length_m = -1: must be > 0"));
  EXPECT_THAT(error_of("cg_m: [0, 0, 0.02]", "cg_m: [0, 0, -0.02]"),
              HasSubstr("hull.cg_m[2] = -0.02: must be > hull.cb_m[2]"));
  EXPECT_THAT(error_of("name: remus100", "name: ''"), HasSubstr("name: must be a non-empty string"));
  EXPECT_THAT(error_of("max_angle_rad: 0.2617993878 # 15 deg", "max_angle_rad: 3"),
              HasSubstr("rudder.max_angle_rad = 3: must be <= pi/2"));
  EXPECT_THAT(error_of("max_rpm: 1525", "max_rpm: .nan"), HasSubstr("propeller.max_rpm = .nan: must be a finite number"));
  EXPECT_THAT(error_of("kt_at_max_advance: 0.1798", "kt_at_max_advance: 0.5"),
              HasSubstr("propeller.kt_at_max_advance = 0.5: must be < propeller.kt_at_zero_advance"));
  EXPECT_THAT(error_of("rudder:\n", "rudder: 5\nx:\n"), HasSubstr("rudder: must be a mapping"));
}

}  // namespace
}  // namespace auvmap
