#pragma once
/// \file
/// World: the simulated ocean and fleet, stepped one control step at a time.
///
/// One control step of length Ts (scenario time_step_s) is split into
/// physics steps of simulator.physics_dt_s. In each physics step every
/// launched vehicle integrates eq. 6 (VehicleModel::Step) with its held
/// command and the current at its position, is kept in the water (below
/// the surface, above the seabed), and its sensor takes any sample that
/// falls due, at its true position from the true ocean, tagged with the
/// navigation estimate of that instant. The true ocean advances on its own
/// step. A vehicle waits at its start point, at rest, until its
/// start_delay_s.
///
/// Staying in the water. Above z = 0 the vehicle is put back at the surface
/// and its upward velocity (world frame) removed; below the seabed likewise
/// at the seabed with its downward velocity removed, and a terrain contact is
/// reported when it begins. Leaving the horizontal domain (the grid plus
/// simulator.domain_margin_m) and coming back are reported too. Events are
/// data; the world never stops for them.
///
/// Setpoint mode (a frontseat flies the vehicle): a vehicle given setpoints
/// is flown by its autopilot (common autopilot.hpp), which recomputes the
/// command every 0.1 s of physics from the true attitude, rates and depth,
/// and the command given to Step for it is not used.
///
/// Determinism: every random stream is seeded from the scenario seed, the
/// stream and the vehicle id (StreamSeed), and the step applies vehicles in
/// scenario order, so the same scenario, seed and commands give the same
/// world bit for bit.
///
/// Thread safety: none.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "auvmap/common/autopilot.hpp"
#include "auvmap/common/flow_field.hpp"
#include "auvmap/common/navigation.hpp"
#include "auvmap/common/scenario.hpp"
#include "auvmap/common/sensor.hpp"
#include "auvmap/common/vehicle_model.hpp"
#include "auvmap/simulator/true_ocean.hpp"

namespace auvmap::simulator {

enum class EventKind { kLaunched, kTerrainContact, kCoastContact, kLeftDomain, kReturnedToDomain };
const char* ToString(EventKind k);

struct WorldEvent {
  double t_s = 0.0;
  int vehicle_id = 0;
  EventKind kind = EventKind::kLaunched;
  Vector3 p_W = Vector3::Zero();  ///< true position
};

/// One sensor reading with the navigation estimate of its instant.
struct SampleRecord {
  int vehicle_id = 0;
  std::uint64_t seq = 0;  ///< per vehicle, from 1
  double t_s = 0.0;
  double value = 0.0;
  double noise_variance = 0.0;
  NavFix nav;
};

struct StepReport {
  std::uint64_t step = 0;  ///< the step the world is now at
  double t_s = 0.0;
  std::vector<SampleRecord> samples;
  std::vector<WorldEvent> events;
};

class World {
 public:
  /// models[i] is the vehicle file of scenario.vehicles[i]. \pre the flow
  /// outlives the world; the scenario is valid. \throws InputError when the
  /// integrator name or the truth grid is invalid.
  World(const Scenario& scenario, const std::vector<VehicleParams>& models, const FlowField& flow);

  std::size_t size() const { return vehicles_.size(); }
  int id(std::size_t i) const { return vehicles_[i].config.id; }
  std::optional<std::size_t> IndexOf(int vehicle_id) const;
  std::uint64_t step() const { return step_; }
  double t() const { return static_cast<double>(step_) * dt_; }
  double dt() const { return dt_; }
  /// True once the scenario's duration is simulated.
  bool Finished() const;

  const VehicleState& truth(std::size_t i) const { return vehicles_[i].state; }
  const VehicleModel& model(std::size_t i) const { return vehicles_[i].model; }
  bool launched(std::size_t i) const { return vehicles_[i].launched; }
  const TrueOcean& ocean() const { return ocean_; }

  /// The navigation estimate of vehicle i now (draws its depth error).
  NavFix Navigation(std::size_t i);

  /// Advances one control step, vehicle i holding commands[i] (clamped to
  /// its actuator limits by the model) unless it flies setpoints.
  /// \pre commands.size() == size().
  StepReport Step(const std::vector<ActuatorState>& commands);

  /// Vehicle i flies these setpoints from the next Step on (nullopt: it
  /// holds the commands given to Step again). They are taken as given:
  /// ClampSetpoints first.
  void SetSetpoints(std::size_t i, std::optional<Setpoints> sp);
  const std::optional<Setpoints>& setpoints(std::size_t i) const { return vehicles_[i].setpoints; }

 private:
  struct Vehicle {
    VehicleConfig config;
    VehicleModel model;
    VehicleState state;
    NavigationModel nav;
    SensorModel sensor;
    bool launched = false;
    bool in_domain = true;
    bool on_seabed = false;
    bool on_coast = false;  // held at the coast (land of the flow's file), until 1 m away from where
    Vector3 coast_at = Vector3::Zero();
    double nav_t = 0.0;  // time of the navigation model's last Advance
    std::optional<Setpoints> setpoints{};
    std::shared_ptr<const Autopilot> autopilot{};  // made when the vehicle first flies setpoints
    ActuatorState autopilot_command{};
  };
  // Below the surface, above the seabed and off the land: a vehicle that
  // would enter land stays where it was (`before`), its horizontal velocity
  // stopped, as against a wall.
  void KeepInWater(Vehicle& v, const Vector3& before, double t_s, std::vector<WorldEvent>& events) const;

  Scenario scenario_;
  const FlowField& flow_;
  TrueOcean ocean_;
  std::vector<Vehicle> vehicles_;
  Integrator integrator_ = Integrator::kRk4;
  double dt_ = 1.0;
  int substeps_ = 50;
  int autopilot_every_ = 5;  // physics steps per autopilot update (0.1 s)
  std::uint64_t step_ = 0;
  Vector3 domain_lo_, domain_hi_;
};

}  // namespace auvmap::simulator
