#include "auvmap/simulator/world.hpp"

#include <cmath>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/random.hpp"

namespace auvmap::simulator {
namespace {

// Random streams of one run (StreamSeed's second argument).
constexpr std::uint64_t kNavigationStream = 1;
constexpr std::uint64_t kSensorStream = 2;

Integrator ParseIntegrator(const std::string& name) {
  if (name == "rk4") return Integrator::kRk4;
  if (name == "euler") return Integrator::kSemiImplicitEuler;
  throw InputError("simulator.integrator = " + name + ": must be rk4 or euler");
}

}  // namespace

const char* ToString(EventKind k) {
  switch (k) {
    case EventKind::kLaunched: return "launched";
    case EventKind::kTerrainContact: return "terrain_contact";
    case EventKind::kCoastContact: return "coast_contact";
    case EventKind::kLeftDomain: return "left_domain";
    case EventKind::kReturnedToDomain: return "returned_to_domain";
  }
  return "unknown";
}

World::World(const Scenario& s, const std::vector<VehicleParams>& models, const FlowField& flow)
    : scenario_(s),
      flow_(flow),
      ocean_(s.grid.ToGrid(), s.field, flow, 0.0),
      integrator_(ParseIntegrator(s.simulator.integrator)),
      dt_(s.time_step_s) {
  AUVMAP_DEMAND(models.size() == s.vehicles.size());
  substeps_ = static_cast<int>(std::lround(s.time_step_s / s.simulator.physics_dt_s));
  AUVMAP_DEMAND(substeps_ >= 1);
  autopilot_every_ = std::max(1, static_cast<int>(std::lround(0.1 / s.simulator.physics_dt_s)));
  const Grid3 g = s.grid.ToGrid();
  const Vector3 margin(s.simulator.domain_margin_m, s.simulator.domain_margin_m, 0.0);
  domain_lo_ = g.origin() - margin;
  domain_hi_ = g.max_corner() + margin;
  for (std::size_t i = 0; i < s.vehicles.size(); ++i) {
    const VehicleConfig& c = s.vehicles[i];
    const auto id = static_cast<std::uint64_t>(c.id);
    VehicleState st;
    st.eta.head<3>() = c.start_m;
    st.eta[5] = c.heading_deg * M_PI / 180.0;
    vehicles_.push_back(Vehicle{c, VehicleModel(models[i]), st,
                                NavigationModel(c.navigation, c.start_m, 0.0, StreamSeed(s.seed, kNavigationStream, id)),
                                SensorModel(c.sensor, c.start_delay_s, StreamSeed(s.seed, kSensorStream, id))});
  }
}

std::optional<std::size_t> World::IndexOf(int vehicle_id) const {
  for (std::size_t i = 0; i < vehicles_.size(); ++i)
    if (vehicles_[i].config.id == vehicle_id) return i;
  return std::nullopt;
}

void World::SetSetpoints(std::size_t i, std::optional<Setpoints> sp) {
  Vehicle& v = vehicles_[i];
  if (sp && !v.autopilot) v.autopilot = std::make_shared<const Autopilot>(v.model);
  v.setpoints = sp;
}

bool World::Finished() const { return t() + 1e-9 >= scenario_.duration_s; }

NavFix World::Navigation(std::size_t i) {
  Vehicle& v = vehicles_[i];
  if (v.nav_t < t()) {
    v.nav.Advance(v.state.eta.head<3>(), t());
    v.nav_t = t();
  }
  return v.nav.Estimate();
}

void World::KeepInWater(Vehicle& v, const Vector3& before, double t_s, std::vector<WorldEvent>& events) const {
  Vector6& eta = v.state.eta;
  const Matrix3 r = RotationZyx(eta[3], eta[4], eta[5]);
  Vector3 vel_W = r * v.state.nu.head<3>();
  bool changed = false;
  if (eta[2] < 0.0) {
    eta[2] = 0.0;
    if (vel_W.z() < 0.0) vel_W.z() = 0.0, changed = true;
  }
  const double bed = scenario_.terrain.Depth(eta[0], eta[1]);
  if (eta[2] > bed) {
    eta[2] = bed;
    if (vel_W.z() > 0.0) vel_W.z() = 0.0, changed = true;
    if (!v.on_seabed) events.push_back({t_s, v.config.id, EventKind::kTerrainContact, eta.head<3>()});
    v.on_seabed = true;
  } else if (eta[2] < bed - 0.1) {
    v.on_seabed = false;
  }
  if (!flow_.IsWater(eta.head<3>()) && flow_.IsWater(Vector3(before.x(), before.y(), eta[2]))) {
    eta[0] = before.x();
    eta[1] = before.y();
    vel_W.x() = 0.0;
    vel_W.y() = 0.0;
    changed = true;
    if (!v.on_coast) events.push_back({t_s, v.config.id, EventKind::kCoastContact, eta.head<3>()});
    v.on_coast = true;
    v.coast_at = eta.head<3>();
  } else if (v.on_coast && (eta.head<2>() - v.coast_at.head<2>()).norm() > 1.0) {
    v.on_coast = false;
  }
  if (changed) v.state.nu.head<3>() = r.transpose() * vel_W;
  const bool inside = eta[0] >= domain_lo_.x() && eta[0] <= domain_hi_.x() && eta[1] >= domain_lo_.y() &&
                      eta[1] <= domain_hi_.y();
  if (inside != v.in_domain)
    events.push_back({t_s, v.config.id, inside ? EventKind::kReturnedToDomain : EventKind::kLeftDomain, eta.head<3>()});
  v.in_domain = inside;
}

StepReport World::Step(const std::vector<ActuatorState>& commands) {
  AUVMAP_DEMAND(commands.size() == vehicles_.size());
  StepReport report;
  const double h = dt_ / substeps_;
  const double t0 = t();
  const double truth_dt = scenario_.field.time_step_s;
  for (int n = 1; n <= substeps_; ++n) {
    const double tn = t0 + n * h;
    // The truth steps on its own clock; samples read its latest state.
    const double truth_t = std::floor((tn + 1e-9) / truth_dt) * truth_dt;
    if (truth_t > ocean_.t() + 1e-9) ocean_.Advance(truth_t);
    for (std::size_t i = 0; i < vehicles_.size(); ++i) {
      Vehicle& v = vehicles_[i];
      if (!v.launched) {
        if (tn + 1e-9 < v.config.start_delay_s) continue;
        v.launched = true;
        report.events.push_back({tn, v.config.id, EventKind::kLaunched, v.state.eta.head<3>()});
      }
      const Vector3 before = v.state.eta.head<3>();
      const Vector3 current = flow_.Velocity(before, tn - h);
      if (v.setpoints && (n - 1) % autopilot_every_ == 0)
        v.autopilot_command = v.autopilot->Command(v.state.eta.segment<3>(3), v.state.nu, v.state.eta[2], *v.setpoints);
      v.model.Step(v.state, v.setpoints ? v.autopilot_command : commands[i], current, h, integrator_);
      KeepInWater(v, before, tn, report.events);
      while (v.sensor.Due(tn)) {
        const Vector3 p = v.state.eta.head<3>();
        v.nav.Advance(p, tn);
        v.nav_t = tn;
        SampleRecord s;
        s.vehicle_id = v.config.id;
        s.t_s = tn;
        s.noise_variance = v.sensor.noise_variance();
        s.value = v.sensor.Sample(ocean_.Sample(p));
        s.seq = v.sensor.count();
        s.nav = v.nav.Estimate();
        report.samples.push_back(s);
      }
    }
  }
  ++step_;
  report.step = step_;
  report.t_s = t();
  return report;
}

}  // namespace auvmap::simulator
