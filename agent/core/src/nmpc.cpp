#include "auvmap/agent/nmpc.hpp"

#include <ceres/ceres.h>
#include <ceres/cubic_interpolation.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>

#include "auvmap/agent/lawnmower.hpp"
#include "auvmap/common/autopilot.hpp"
#include "auvmap/common/demand.hpp"
#include "auvmap/common/format.hpp"

namespace auvmap::agent {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kMaxBlocks = 15;
constexpr int kParams = 2 * kMaxBlocks;
constexpr int kSubsteps = 4;

// The value of a number or of a Jet (its derivative dropped).
inline double Scalar(double x) { return x; }
template <int N>
double Scalar(const ceres::Jet<double, N>& j) {
  return j.a;
}

// The time for a first-order response to reach 63% of its final value.
double RiseTime(const std::vector<double>& y, double dt) {
  const double target = 0.632 * y.back();
  for (std::size_t i = 0; i < y.size(); ++i)
    if (std::abs(y[i]) >= std::abs(target)) return std::max(dt, dt * static_cast<double>(i));
  return dt * static_cast<double>(y.size());
}

}  // namespace

double TurnThenStraightLength(const Vector3& p0, double psi, double radius, const Vector3& target) {
  AUVMAP_DEMAND(radius > 0.0);
  constexpr double kTwoPi = 6.283185307179586;
  const double hx = std::cos(psi), hy = std::sin(psi);
  const double dz = std::abs(target.z() - p0.z());
  double best = std::numeric_limits<double>::infinity();
  // s = +1 turns with increasing heading (north toward east), -1 the other
  // way. On its circle (centre c) the vehicle at angle th moves along
  // s (-sin th, cos th); it leaves toward the target where the radius to
  // it makes the angle acos(radius / d) with the line from c to the target.
  for (const double s : {1.0, -1.0}) {
    const double cx = p0.x() - s * radius * hy, cy = p0.y() + s * radius * hx;
    const double tx = target.x() - cx, ty = target.y() - cy;
    const double d = std::hypot(tx, ty);
    if (d < radius) continue;
    const double th0 = std::atan2(p0.y() - cy, p0.x() - cx);
    const double th_leave = std::atan2(ty, tx) - s * std::acos(radius / d);
    double arc = s * (th_leave - th0);
    arc -= kTwoPi * std::floor(arc / kTwoPi);
    if (arc > kTwoPi - 1e-9) arc = 0.0;
    best = std::min(best, radius * arc + std::sqrt(std::max(d * d - radius * radius, 0.0)));
  }
  if (!std::isfinite(best)) best = kTwoPi * radius + std::hypot(target.x() - p0.x(), target.y() - p0.y());
  return best + dz;
}

ReducedModel ReducedModel::Identify(const VehicleModel& model, double cruise_speed) {
  ReducedModel r;
  r.rpm = CruiseRpm(model, cruise_speed);
  constexpr double kDt = 0.02;
  // Settle at cruise speed, straight and level.
  VehicleState cruise;
  cruise.eta[2] = 50.0;
  const ActuatorState straight{0.0, 0.0, r.rpm};
  for (int k = 0; k < 3000; ++k) model.Step(cruise, straight, Vector3::Zero(), kDt, Integrator::kRk4);
  r.speed_m_s = cruise.nu.head<3>().norm();
  // A small rudder step: yaw rate response.
  constexpr double kStep = 0.1;
  VehicleState s = cruise;
  std::vector<double> yaw;
  for (int k = 0; k < 1500; ++k) {
    model.Step(s, ActuatorState{kStep, 0.0, r.rpm}, Vector3::Zero(), kDt, Integrator::kRk4);
    yaw.push_back(s.nu[5]);
  }
  r.yaw_gain = yaw.back() / kStep;
  r.yaw_tau_s = RiseTime(yaw, kDt);
  // A small stern-plane step: vertical speed (world frame) response.
  s = cruise;
  std::vector<double> heave;
  for (int k = 0; k < 1500; ++k) {
    model.Step(s, ActuatorState{0.0, kStep, r.rpm}, Vector3::Zero(), kDt, Integrator::kRk4);
    heave.push_back((RotationZyx(s.eta[3], s.eta[4], s.eta[5]) * s.nu.head<3>()).z());
  }
  r.heave_gain = heave.back() / kStep;
  r.heave_tau_s = RiseTime(heave, kDt);
  r.turn_radius_m = 0.5 * TurningDiameter(model, r.rpm);
  // The closed depth loop: the autopilot flies a setpoint 20 m deeper, the
  // pitch reference at its limit all the while.
  const Autopilot autopilot(model);
  r.autopilot = model.params().autopilot;
  s = cruise;
  std::vector<double> dive;
  for (int k = 0; k < 1500; ++k) {
    const ActuatorState c = autopilot.Steer(s.eta.tail<3>(), s.nu, s.eta[2], s.eta[5], cruise.eta[2] + 20.0, r.rpm);
    model.Step(s, c, Vector3::Zero(), kDt, Integrator::kRk4);
    dive.push_back((RotationZyx(s.eta[3], s.eta[4], s.eta[5]) * s.nu.head<3>()).z());
  }
  r.dive_speed_m_s = dive.back();
  r.dive_tau_s = RiseTime(dive, kDt);
  return r;
}

NmpcConfig NmpcConfig::From(const PlannerConfig& p) {
  NmpcConfig c;
  c.horizon_steps = p.horizon_steps;
  c.sample_time_s = p.sample_time_s;
  c.alpha_info = p.alpha_info;
  c.gain = p.gain == "variance" ? NmpcConfig::Gain::kVariance : NmpcConfig::Gain::kInformation;
  c.flat_gain = p.flat_gain;
  c.flat_horizon_steps = p.flat_horizon_steps;
  c.flat_for_steps = p.flat_for_steps;
  c.alpha_coll = p.alpha_coll;
  c.rho = p.rho;
  c.safety_distance_m = p.safety_distance_m;
  c.alpha_comms = p.alpha_comms;
  c.comms_range_m = p.comms_range_m;
  c.comms_gateway = p.comms_gateway_m;
  c.alpha_stay = p.alpha_stay;
  c.stay_below = p.stay_below;
  return c;
}

struct NmpcPlanner::Impl {
  Grid3 grid;
  TerrainConfig terrain;
  const FlowField& flow;
  double noise_variance;
  double prior_variance;
  ActuatorState max;       // hard limits
  ActuatorState max_rate;  // per second
  std::vector<std::vector<double>> layers;  // normalised gain per layer, row = north index
  double layer_scale = 1.0;                  // what the layers were divided by (areas of high interest)
  std::vector<Vector3> currents;            // the flow at the cell centres (steady flows: once)
  double currents_t = -1.0;
  std::vector<std::unique_ptr<ceres::Grid2D<double, 1>>> grids;
  std::vector<std::unique_ptr<ceres::BiCubicInterpolator<ceres::Grid2D<double, 1>>>> interp;
  // Land, where the flow's file has no water: per layer, each cell's signed
  // distance to the coast (m; positive on land: the distance between its
  // centre and the nearest centre of the other kind, less half a cell),
  // read bicubically, so the cost grows with how far a path goes ashore
  // (none without land).
  std::vector<std::uint8_t> land;
  std::vector<std::vector<double>> land_layers;
  std::vector<std::unique_ptr<ceres::Grid2D<double, 1>>> land_grids;
  std::vector<std::unique_ptr<ceres::BiCubicInterpolator<ceres::Grid2D<double, 1>>>> land_interp;

  Impl(const Scenario& s, const VehicleModel& m, const FlowField& f)
      : grid(s.grid.ToGrid()), terrain(s.terrain), flow(f), noise_variance(s.sensor.noise_variance),
        prior_variance(s.map.prior_variance), mission_s(s.duration_s) {
    const VehicleParams& p = m.params();
    max = {p.rudder.max_angle_rad, p.stern_plane.max_angle_rad, p.propeller.max_rpm};
    max_rate = {p.rudder.max_rate_rad_s, p.stern_plane.max_rate_rad_s, p.propeller.max_rate_rpm_s};
    layers.assign(static_cast<std::size_t>(grid.nz()), std::vector<double>(static_cast<std::size_t>(grid.nx() * grid.ny())));
    LoadLand();
  }

  void LoadLand() {
    land = LandOf(flow, grid);
    if (land.empty()) return;
    const double half = 0.5 * grid.spacing().head<2>().minCoeff();
    land_layers.assign(static_cast<std::size_t>(grid.nz()),
                       std::vector<double>(static_cast<std::size_t>(grid.nx() * grid.ny())));
    for (int k = 0; k < grid.nz(); ++k) {
      // The layer's cells on the coast (a neighbour of the other kind).
      std::vector<std::pair<Vector3, bool>> coast;
      auto is_land = [&](int i, int j) { return land[grid.Linear({i, j, k})] != 0; };
      for (int i = 0; i < grid.nx(); ++i)
        for (int j = 0; j < grid.ny(); ++j) {
          const bool l = is_land(i, j);
          const bool edge = (i > 0 && is_land(i - 1, j) != l) || (i + 1 < grid.nx() && is_land(i + 1, j) != l) ||
                            (j > 0 && is_land(i, j - 1) != l) || (j + 1 < grid.ny() && is_land(i, j + 1) != l);
          if (edge) coast.push_back({grid.CellCenter(CellIndex{i, j, k}), l});
        }
      for (int i = 0; i < grid.nx(); ++i)
        for (int j = 0; j < grid.ny(); ++j) {
          const bool l = is_land(i, j);
          const Vector3 c = grid.CellCenter(CellIndex{i, j, k});
          double d = 1e300;
          for (const auto& [q, q_land] : coast)
            if (q_land != l) d = std::min(d, (q - c).head<2>().norm());
          const double signed_distance = d < 1e300 ? d - half : 1e3;
          land_layers[static_cast<std::size_t>(k)][static_cast<std::size_t>(i * grid.ny() + j)] =
              l ? signed_distance : -signed_distance;
        }
    }
    for (auto& layer : land_layers) {
      land_grids.push_back(std::make_unique<ceres::Grid2D<double, 1>>(layer.data(), 0, grid.nx(), 0, grid.ny()));
      land_interp.push_back(std::make_unique<ceres::BiCubicInterpolator<ceres::Grid2D<double, 1>>>(*land_grids.back()));
    }
  }
  bool HasLand() const { return !land.empty(); }

  // A point's signed distance to the coast in its layer (m, positive ashore).
  template <typename T>
  T Land(const T& x, const T& y, const T& z) const {
    const Vector3 h = grid.spacing(), o = grid.origin();
    const T row = (x - o.x()) / h.x() - 0.5, col = (y - o.y()) / h.y() - 0.5;
    const int k = std::clamp(static_cast<int>(std::floor((Scalar(z) - o.z()) / h.z())), 0, grid.nz() - 1);
    T v;
    land_interp[static_cast<std::size_t>(k)]->Evaluate(row, col, &v);
    return v;
  }

  // The flow sampled at the cell centres, read trilinearly: the rollout
  // asks for it at every sub-step, and a synthetic turbulent flow costs
  // dozens of sines per call.
  void LoadFlow(double t) {
    if (!currents.empty() && (flow.IsTimeInvariant() || currents_t == t)) return;
    currents.resize(grid.size());
    for (std::size_t c = 0; c < grid.size(); ++c) currents[c] = flow.Velocity(grid.CellCenter(c), t);
    currents_t = t;
  }
  Vector3 Current(const Vector3& p) const { return grid.InterpolateCentres(currents, p); }

  // How long the water at each cell centre stays in the grid (s): traced
  // forward with the sampled currents (midpoint rule, steps of half a
  // cell's crossing) until it leaves through a face, at most
  // kResidenceCap_s; land cells 0. A closed basin's water never leaves, so
  // every cell reads the cap. Steady flows: once; else refreshed every
  // kResidenceRefresh_s of mission time, on the currents of that moment.
  static constexpr double kResidenceCap_s = 3600.0;
  static constexpr double kResidenceRefresh_s = 60.0;
  std::vector<double> residence;
  double residence_t = -1.0;
  double residence_best = 0.0;  // the longest stay of any water cell
  double mission_s;             // the scenario's duration

  void LoadResidence(double t) {
    if (!residence.empty() && (flow.IsTimeInvariant() || t - residence_t < kResidenceRefresh_s)) return;
    residence_t = t;
    residence.assign(grid.size(), 0.0);
    residence_best = 0.0;
    const Vector3 lo = grid.origin(), hi = grid.max_corner(), h = grid.spacing();
    // Water that stays the whole mission is as good as any: no need to
    // trace it further.
    const double cap = mission_s > 0.0 ? std::min(mission_s, kResidenceCap_s) : kResidenceCap_s;
    auto inside = [&](const Vector3& q) { return (q.array() >= lo.array()).all() && (q.array() <= hi.array()).all(); };
    for (std::size_t c = 0; c < grid.size(); ++c) {
      if (!land.empty() && land[c] != 0) continue;
      Vector3 q = grid.CellCenter(c);
      double stay = 0.0;
      while (stay < cap && inside(q)) {
        const Vector3 u = Current(q);
        // Half a cell's crossing along the fastest axis (its Courant number).
        const double courant = (u.cwiseAbs().cwiseQuotient(h)).maxCoeff();
        const double dt = std::clamp(0.5 / std::max(courant, 1e-9), 1.0, 30.0);
        q += dt * Current(q + 0.5 * dt * u);
        stay += dt;
      }
      residence[c] = std::min(stay, cap);
      residence_best = std::max(residence_best, residence[c]);
    }
  }
  // The residence of the cell nearest to a point (clamped into the grid).
  double ResidenceAt(const Vector3& p) const { return residence[grid.Linear(NearestCell(p))]; }
  CellIndex NearestCell(const Vector3& p) const {
    const Vector3 f = (p - grid.origin()).cwiseQuotient(grid.spacing());
    return CellIndex{std::clamp(static_cast<int>(std::floor(f.x())), 0, grid.nx() - 1),
                     std::clamp(static_cast<int>(std::floor(f.y())), 0, grid.ny() - 1),
                     std::clamp(static_cast<int>(std::floor(f.z())), 0, grid.nz() - 1)};
  }

  void LoadMap(const FieldMap& map, const mission::MissionWeights& w, NmpcConfig::Gain measure) {
    const bool capped = measure == NmpcConfig::Gain::kInformation;
    const double r = noise_variance, b0 = prior_variance;
    const double full = b0 * b0 / (b0 + r);
    const double full_info = 1.0 - r / b0;
    grids.clear();
    interp.clear();
    double top = 0.0;
    for (int k = 0; k < grid.nz(); ++k) {
      auto& layer = layers[static_cast<std::size_t>(k)];
      for (int i = 0; i < grid.nx(); ++i)
        for (int j = 0; j < grid.ny(); ++j) {
          const std::size_t cell = grid.Linear({i, j, k});
          const double b = map.Variance(cell);
          double g = map.IsLand(cell) ? 0.0 : capped ? std::max(0.0, 1.0 - r / b) / full_info : std::min(1.0, b * b / (b + r) / full);
          if (!w.zones.empty()) {
            const Vector3 c = grid.CellCenter(CellIndex{i, j, k});
            for (const mission::Zone& z : w.zones)
              if (z.kind == mission::Zone::Kind::kHighInterest && z.Contains(c.x(), c.y(), c.z())) g *= 1.0 + w.alpha_zone * z.weight;
          }
          layer[static_cast<std::size_t>(i * grid.ny() + j)] = g;
          top = std::max(top, g);
        }
    }
    layer_scale = std::max(top, 1.0);
    if (top > 1.0)
      for (auto& layer : layers)
        for (double& g : layer) g /= top;
    for (int k = 0; k < grid.nz(); ++k) {
      auto& layer = layers[static_cast<std::size_t>(k)];
      grids.push_back(std::make_unique<ceres::Grid2D<double, 1>>(layer.data(), 0, grid.nx(), 0, grid.ny()));
      interp.push_back(std::make_unique<ceres::BiCubicInterpolator<ceres::Grid2D<double, 1>>>(*grids.back()));
    }
  }

  // Normalised gain at a point (bicubic in the layer, linear between layers).
  template <typename T>
  T Gain(const T& x, const T& y, const T& z) const {
    const Vector3 h = grid.spacing(), o = grid.origin();
    const T row = (x - o.x()) / h.x() - 0.5, col = (y - o.y()) / h.y() - 0.5;
    const T lz = (z - o.z()) / h.z() - 0.5;
    // The segment between two layer centres, the outermost one beyond the
    // first and last centres: at the last layer's centre the gain's slope
    // toward the layer above is that segment's, not the flat beyond it.
    const int k0 = std::clamp(static_cast<int>(std::floor(Scalar(lz))), 0, std::max(grid.nz() - 2, 0));
    const int k1 = std::min(k0 + 1, grid.nz() - 1);
    const double base = k0;
    T g0, g1;
    interp[static_cast<std::size_t>(k0)]->Evaluate(row, col, &g0);
    interp[static_cast<std::size_t>(k1)]->Evaluate(row, col, &g1);
    T f = lz - base;
    if (f < T(0.0)) f = T(0.0);
    if (f > T(1.0)) f = T(1.0);
    return g0 + f * (g1 - g0);
  }
};

namespace {

template <typename T>
T Hinge(const T& x) {
  return x > T(0.0) ? x : T(0.0);
}

// Every residual of one plan as a function of the block sequence.
struct PlanCost {
  PlanCost(const NmpcPlanner::Impl* i, const NmpcConfig* config, const ReducedModel* model, const NmpcInput* input,
           int b)
      : impl(i), c(config), m(model), in(input), blocks(b) {}
  const NmpcPlanner::Impl* impl;
  const NmpcConfig* c;
  const ReducedModel* m;
  const NmpcInput* in;
  int blocks;
  double footprint = 1.0;  // horizontal sigma of a sample's reach, m
  // Depths scaled by this count as horizontal metres in the discounts (see
  // operator()).
  double z_scale = 1.0;
  bool attract = false;
  Vector3 attractor = Vector3::Zero();
  double attract_weight = 0.0;
  double attract_scale = 1.0;  // per metre of the end's distance from the attractor
  // Peers' points: for each own step k, the peers' positions at that time
  // (for repulsion and separation), and all their points (for discounting).
  std::vector<std::vector<Vector3>> peers_at;
  struct PeerPoint {
    Vector3 p;
    double t_s;  // when the peer's plan has it there
    Vector3 u;   // the current there
  };
  std::vector<PeerPoint> peer_points;
  // For the communication range: each own step's contacts (the peers where
  // their plans have them then, and the gateway); empty: the layer is off.
  std::vector<std::vector<Vector3>> contacts_at;
  std::vector<const mission::Zone*> forbidden;

  int NumResiduals() const {
    const int hp = c->horizon_steps;
    int n = hp;                                           // information
    for (const auto& at : peers_at) n += 2 * static_cast<int>(at.size());  // repulsion, separation
    n += 6 * hp;                                          // region (4), surface, seabed
    n += 4;                                               // room to turn at the end
    n += hp * static_cast<int>(forbidden.size());         // forbidden zones
    n += impl->HasLand() ? hp : 0;                        // land
    n += 2 * blocks;                                      // effort
    n += 2 * std::max(0, blocks - 1);                     // later blocks' rate limits
    n += attract ? 3 : 0;
    n += KeepsInTouch() ? hp + 1 : 0;                     // each step, and room to turn back
    return n;
  }

  bool KeepsInTouch() const { return !contacts_at.empty(); }

  template <typename T>
  void Rollout(const T* u, std::vector<std::array<T, 3>>& out, T* psi_end = nullptr) const {
    const int hp = c->horizon_steps;
    const double h = c->sample_time_s / kSubsteps;
    T x(in->p_W.x()), y(in->p_W.y()), z(in->p_W.z()), psi(in->psi), r(in->yaw_rate), w(in->heave_rate);
    out.clear();
    for (int k = 0; k < hp; ++k) {
      const int b = std::min(blocks - 1, k * blocks / hp);
      const T u0 = u[2 * b], u1 = u[2 * b + 1];
      for (int n = 0; n < kSubsteps; ++n) {
        const Vector3 cur = impl->Current(Vector3(Scalar(x), Scalar(y), Scalar(z)));
        // Midpoint rule: the yaw rate's and the vertical speed's targets
        // at the start and at the middle of the sub-step.
        T r_target, w_target;
        Targets(u0, u1, psi, r, z, r_target, w_target);
        const T r_dot = (r_target - r) / m->yaw_tau_s;
        const T w_dot = (w_target - w) / WTau();
        const T psi_m = psi + 0.5 * h * r, r_m = r + 0.5 * h * r_dot, w_m = w + 0.5 * h * w_dot;
        const T z_m = z + 0.5 * h * (w + cur.z());
        x += h * (m->speed_m_s * cos(psi_m) + cur.x());
        y += h * (m->speed_m_s * sin(psi_m) + cur.y());
        z += h * (w_m + cur.z());
        Targets(u0, u1, psi_m, r_m, z_m, r_target, w_target);
        psi += h * r_m;
        r += h * (r_target - r_m) / m->yaw_tau_s;
        w += h * (w_target - w_m) / WTau();
      }
      out.push_back({x, y, z});
    }
    if (psi_end) *psi_end = psi;
  }

  double WTau() const { return c->closed_loop ? m->dive_tau_s : m->heave_tau_s; }

  // The steady yaw rate and vertical speed the block's inputs drive toward:
  // open loop, K_r delta_r and K_z delta_s; closed loop, those of the
  // autopilot's rudder on the heading error and of its pitch reference.
  template <typename T>
  void Targets(const T& u0, const T& u1, const T& psi, const T& r, const T& z, T& r_target, T& w_target) const {
    if (!c->closed_loop) {
      r_target = m->yaw_gain * u0;
      w_target = m->heave_gain * u1;
      return;
    }
    const AutopilotParams& g = m->autopilot;
    const T e = psi_sp_error(u0 - psi);
    T rudder = g.kp_heading * e - g.kd_heading * r;
    const double lim = impl->max.rudder_rad;
    if (rudder > T(lim)) rudder = T(lim);
    if (rudder < T(-lim)) rudder = T(-lim);
    // At full rudder no faster than the full model's steady turn (the
    // Nomoto gain is a small-angle one).
    r_target = m->yaw_gain * rudder;
    const double r_max = m->speed_m_s / m->turn_radius_m;
    if (r_target > T(r_max)) r_target = T(r_max);
    if (r_target < T(-r_max)) r_target = T(-r_max);
    T pitch = g.kz * (u1 - z);
    if (pitch > T(g.max_pitch_rad)) pitch = T(g.max_pitch_rad);
    if (pitch < T(-g.max_pitch_rad)) pitch = T(-g.max_pitch_rad);
    w_target = (m->dive_speed_m_s / std::sin(g.max_pitch_rad)) * sin(pitch);
  }

  // A heading error wrapped to (-pi, pi], as the autopilot takes it.
  template <typename T>
  static T psi_sp_error(const T& e) {
    return atan2(sin(e), cos(e));
  }

  template <typename T>
  bool operator()(const T* const u, T* res) const {
    std::vector<std::array<T, 3>> p;
    T psi_end;
    Rollout(u, p, &psi_end);
    const int hp = c->horizon_steps;
    int i = 0;
    const double two_f2 = 2.0 * footprint * footprint;
    auto d2 = [](const std::array<T, 3>& a, const Vector3& q) {
      const T dx = a[0] - q.x(), dy = a[1] - q.y(), dz = a[2] - q.z();
      return dx * dx + dy * dy + dz * dz;
    };
    // A sample updates the cells of its own layer only (as the map does), so
    // two samples dz apart in depth hit the same cells with the chance that
    // they share a layer: 1 - |dz| / h averaged over where the layers' faces
    // lie (h the layer's thickness), here as a Gaussian of sigma h / 2 (the
    // depths scaled by footprint / (h / 2)), smooth for the solver. With a
    // single layer every sample shares it: the depth does not count.
    auto dist2 = [this](const std::array<T, 3>& a, const Vector3& q) {
      const T dx = a[0] - q.x(), dy = a[1] - q.y(), dz = z_scale * (a[2] - q.z());
      return dx * dx + dy * dy + dz * dz;
    };
    auto reach2 = [this](const Vector3& v) { return v.head<2>().squaredNorm() + z_scale * z_scale * v.z() * v.z(); };
    // Information, read where the water at p_k was at the start, with
    // diminishing returns: what the own path measured three or more steps
    // earlier (that water carried on by the current since) and what the
    // peers' plans will measure is discounted. The points and the current
    // at each are read once per evaluation.
    std::vector<Vector3> points(static_cast<std::size_t>(hp)), current_at(static_cast<std::size_t>(hp));
    for (int k = 0; k < hp; ++k) {
      points[static_cast<std::size_t>(k)] = Vector3(Scalar(p[k][0]), Scalar(p[k][1]), Scalar(p[k][2]));
      current_at[static_cast<std::size_t>(k)] = impl->Current(points[static_cast<std::size_t>(k)]);
    }
    for (int k = 0; k < hp; ++k) {
      const Vector3& at = points[static_cast<std::size_t>(k)];
      const Vector3 back = current_at[static_cast<std::size_t>(k)] * (c->sample_time_s * (k + 1));
      T g = impl->Gain(p[k][0] - back.x(), p[k][1] - back.y(), p[k][2] - back.z());
      // Pairs more than 4 footprints apart change g by less than 3e-4 of
      // it: skipped before any derivative is formed.
      const double far2 = 16.0 * footprint * footprint;
      for (int l = 0; l + 3 <= k; ++l) {
        const Vector3& ql = points[static_cast<std::size_t>(l)];
        const Vector3 drift = current_at[static_cast<std::size_t>(l)] * (c->sample_time_s * (k - l));
        const Vector3 then = ql + drift;
        if (reach2(at - then) > far2) continue;
        const T dx = p[k][0] - p[l][0] - drift.x(), dy = p[k][1] - p[l][1] - drift.y(),
                dz = z_scale * (p[k][2] - p[l][2] - drift.z());
        g *= 1.0 - c->alpha_self * exp(-(dx * dx + dy * dy + dz * dz) / two_f2);
      }
      // A peer's point: the water it measures there, where the current
      // has it at this step (upstream of it for a point planned later).
      const double tk = in->t_s + c->sample_time_s * (k + 1);
      for (const PeerPoint& pq : peer_points) {
        const Vector3 q = pq.p + pq.u * (tk - pq.t_s);
        if (reach2(at - q) > far2) continue;
        g *= 1.0 - c->alpha_peer * exp(-dist2(p[k], q) / two_f2);
      }
      res[i++] = std::sqrt(c->alpha_info) * (1.0 - g);
    }
    for (int k = 0; k < hp; ++k)
      for (const Vector3& q : peers_at[static_cast<std::size_t>(k)]) {
        const T d = sqrt(d2(p[k], q) + 1e-6);
        res[i++] = std::sqrt(c->alpha_coll) / d;
        res[i++] = std::sqrt(c->rho) * Hinge(c->safety_distance_m - d);
      }
    const Vector3 lo = impl->grid.origin(), hi = impl->grid.max_corner();
    const double mg = c->region_margin_m;
    // Never more than a quarter of the grid's thickness, so a thin grid
    // keeps room between its faces.
    const double dm = std::min(c->depth_margin_m, 0.25 * (hi.z() - lo.z()));
    const double top = std::max(c->min_depth_m, lo.z() + dm), bottom = hi.z() - dm;
    for (int k = 0; k < hp; ++k) {
      const double bed = impl->terrain.Depth(Scalar(p[k][0]), Scalar(p[k][1]));
      res[i++] = std::sqrt(c->rho) * Hinge(lo.x() + mg - p[k][0]);
      res[i++] = std::sqrt(c->rho) * Hinge(p[k][0] - (hi.x() - mg));
      res[i++] = std::sqrt(c->rho) * Hinge(lo.y() + mg - p[k][1]);
      res[i++] = std::sqrt(c->rho) * Hinge(p[k][1] - (hi.y() - mg));
      res[i++] = std::sqrt(c->rho) * Hinge(top - p[k][2]);
      res[i++] = std::sqrt(c->rho) * Hinge(p[k][2] - std::min(bed - c->seabed_margin_m, bottom));
    }
    {
      const T ax = p[hp - 1][0] + m->turn_radius_m * cos(psi_end), ay = p[hp - 1][1] + m->turn_radius_m * sin(psi_end);
      res[i++] = std::sqrt(c->rho) * Hinge(lo.x() + mg - ax);
      res[i++] = std::sqrt(c->rho) * Hinge(ax - (hi.x() - mg));
      res[i++] = std::sqrt(c->rho) * Hinge(lo.y() + mg - ay);
      res[i++] = std::sqrt(c->rho) * Hinge(ay - (hi.y() - mg));
    }
    // Forbidden zones: how far inside (the boundary distance, by its
    // gradient toward the nearest edge).
    if (impl->HasLand())
      for (int k = 0; k < hp; ++k) res[i++] = std::sqrt(c->rho) * Hinge(impl->Land(p[k][0], p[k][1], p[k][2]) + c->region_margin_m);
    for (const mission::Zone* zone : forbidden)
      for (int k = 0; k < hp; ++k) {
        const double n0 = Scalar(p[k][0]), e0 = Scalar(p[k][1]);
        if (!zone->Contains(n0, e0, Scalar(p[k][2]))) {
          res[i++] = T(0.0);
          continue;
        }
        // Linearise the distance at the point: d(p) ~ d0 + grad . (p - p0).
        const double d0 = zone->BoundaryDistance(n0, e0), eps = 1e-3;
        const double gn = (zone->BoundaryDistance(n0 + eps, e0) - d0) / eps;
        const double ge = (zone->BoundaryDistance(n0, e0 + eps) - d0) / eps;
        res[i++] = std::sqrt(c->rho) * (d0 + gn * (p[k][0] - n0) + ge * (p[k][1] - e0));
      }
    const double steps_per_block = static_cast<double>(hp) / blocks;
    for (int b = 0; b < blocks; ++b) {
      // Changes between blocks: of the fins, or of the setpoints (the first
      // block's from holding course and depth).
      const double first0 = c->closed_loop ? in->psi : in->last_command.rudder_rad;
      const double first1 = c->closed_loop ? in->p_W.z() : in->last_command.stern_rad;
      const T prev_r = b == 0 ? T(first0) : u[2 * b - 2];
      const T prev_s = b == 0 ? T(first1) : u[2 * b - 1];
      res[i++] = std::sqrt(c->effort) * (u[2 * b] - prev_r);
      res[i++] = std::sqrt(c->effort) * (u[2 * b + 1] - prev_s);
      if (b > 0 && c->closed_loop) {  // the autopilot holds the fins' rates itself
        res[i++] = T(0.0);
        res[i++] = T(0.0);
      } else if (b > 0) {
        const double lr = impl->max_rate.rudder_rad * c->sample_time_s * steps_per_block;
        const double ls = impl->max_rate.stern_rad * c->sample_time_s * steps_per_block;
        res[i++] = std::sqrt(c->rho) * Hinge(abs(u[2 * b] - prev_r) - lr);
        res[i++] = std::sqrt(c->rho) * Hinge(abs(u[2 * b + 1] - prev_s) - ls);
      }
    }
    if (attract)
      for (int a = 0; a < 3; ++a) res[i++] = std::sqrt(attract_weight) * (p[hp - 1][a] - attractor[a]) * attract_scale;
    if (KeepsInTouch()) {
      auto beyond = [&](const std::array<T, 3>& q, int k) {
        T nearest = T(std::numeric_limits<double>::infinity());
        for (const Vector3& contact : contacts_at[static_cast<std::size_t>(k)]) {
          const T d = sqrt(d2(q, contact) + 1e-6);
          if (d < nearest) nearest = d;
        }
        return Hinge(nearest - c->comms_range_m);
      };
      for (int k = 0; k < hp; ++k) res[i++] = std::sqrt(c->alpha_comms) * beyond(p[k], k);
      // Room to turn back: a turn from heading straight away carries the
      // vehicle a turning radius further out, so the point that far ahead
      // of the horizon's end is to be within range too.
      const std::array<T, 3> ahead = {p[hp - 1][0] + m->turn_radius_m * cos(psi_end),
                                      p[hp - 1][1] + m->turn_radius_m * sin(psi_end), p[hp - 1][2]};
      res[i++] = std::sqrt(c->alpha_comms) * beyond(ahead, hp - 1);
    }
    return true;
  }
};

}  // namespace

NmpcPlanner::NmpcPlanner(const Scenario& s, const VehicleModel& model, const FlowField& flow, NmpcConfig config)
    : impl_(std::make_unique<Impl>(s, model, flow)), c_(config) {
  if (c_.horizon_steps < 1 || c_.horizon_steps > 100)
    throw InputError("planner.horizon_steps = " + std::to_string(c_.horizon_steps) + ": must be in [1, 100]");
  if (c_.flat_horizon_steps < 0 || c_.flat_horizon_steps > 100)
    throw InputError("flat_horizon_steps = " + std::to_string(c_.flat_horizon_steps) + ": must be in [0, 100]");
  if (c_.flat_for_steps < 1 || c_.flat_for_steps > 100)
    throw InputError("flat_for_steps = " + std::to_string(c_.flat_for_steps) + ": must be in [1, 100]");
  if (!(c_.depth_margin_m >= 0.0) || !std::isfinite(c_.depth_margin_m))
    throw InputError("depth margin = " + internal::FormatNumber(c_.depth_margin_m) + " m: must be finite and >= 0");
  if (!(c_.time_budget_s > 0.0)) throw InputError("time budget = " + internal::FormatNumber(c_.time_budget_s) + ": must be > 0");
  blocks_ = std::min(c_.horizon_steps, kMaxBlocks);
  weights_.alpha_info = c_.alpha_info;
  weights_.alpha_coll = c_.alpha_coll;
  if (!(c_.alpha_comms >= 0.0) || !std::isfinite(c_.alpha_comms))
    throw InputError("planner.alpha_comms = " + internal::FormatNumber(c_.alpha_comms) + ": must be finite and >= 0");
  if (!(c_.comms_range_m >= 0.0) || !std::isfinite(c_.comms_range_m))
    throw InputError("planner.comms_range_m = " + internal::FormatNumber(c_.comms_range_m) + ": must be finite and >= 0");
  if (c_.comms_range_m == 0.0 && s.comms.enabled) c_.comms_range_m = s.comms.range_m;
  if (!c_.comms_gateway && s.comms.enabled && s.comms.has_shore) c_.comms_gateway = s.comms.shore_m;
  weights_.alpha_comms = c_.alpha_comms;
  reduced_ = ReducedModel::Identify(model, s.planner.cruise_speed_m_s);
  if (!(c_.alpha_stay >= 0.0) || !std::isfinite(c_.alpha_stay))
    throw InputError("planner.alpha_stay = " + internal::FormatNumber(c_.alpha_stay) + ": must be finite and >= 0");
  if (!(c_.stay_below > 0.0 && c_.stay_below < 1.0))
    throw InputError("planner.stay_below = " + internal::FormatNumber(c_.stay_below) + ": must be in (0, 1)");
  if (flow.IsTimeInvariant()) {  // once, not in the first solve's time
    impl_->LoadFlow(0.0);
    if (c_.alpha_stay > 0.0) impl_->LoadResidence(0.0);
  }
}

NmpcPlanner::~NmpcPlanner() = default;

std::optional<std::string> NmpcPlanner::SetWeights(const mission::MissionWeights& w) {
  if (auto why = mission::CheckWeights(w)) return why;
  weights_ = w;
  return std::nullopt;
}

std::vector<Vector3> NmpcPlanner::Rollout(const NmpcInput& in, const std::vector<double>& blocks, int horizon_steps) {
  impl_->LoadFlow(in.t_s);
  NmpcConfig used = c_;
  if (horizon_steps > 0) used.horizon_steps = horizon_steps;
  PlanCost cost(impl_.get(), &used, &reduced_, &in, blocks_);
  std::vector<double> u(kParams, 0.0);
  std::copy(blocks.begin(), blocks.begin() + std::min<std::ptrdiff_t>(kParams, static_cast<std::ptrdiff_t>(blocks.size())), u.begin());
  std::vector<std::array<double, 3>> p;
  cost.Rollout(u.data(), p);
  std::vector<Vector3> out;
  for (const auto& q : p) out.push_back(Vector3(q[0], q[1], q[2]));
  return out;
}

NmpcInput NmpcInput::From(const PlanRequest& r) {
  NmpcInput in;
  in.t_s = r.t_s;
  in.p_W = r.p_W;
  in.psi = r.euler[2];
  in.yaw_rate = r.nu_B[5];
  in.heave_rate = (RotationZyx(r.euler[0], r.euler[1], r.euler[2]) * r.nu_B.head<3>()).z();
  in.position_sigma_m = std::sqrt(std::max(0.0, 0.5 * (r.p_cov(0, 0) + r.p_cov(1, 1))));
  in.last_command = r.last_command;
  in.peers = r.live_peers;
  return in;
}

PlanDecision NmpcPlanner::Decide(const PlanRequest& request, const FieldMap& map) {
  const NmpcResult r = Plan(NmpcInput::From(request), map);
  PlanDecision d;
  d.command = r.command;
  d.setpoints = r.setpoints;
  d.path = r.path;
  d.state = std::string(r.fallback ? "fallback" : "planning") + (r.attracted ? ", attracted" : "");
  d.solved = true;
  d.solve_ms = r.solve_ms;
  d.fallback = r.fallback;
  d.attracted = r.attracted;
  d.status = r.status;
  return d;
}

std::string NmpcPlanner::Describe() const {
  char line[200];
  std::snprintf(line, sizeof line,
                "nmpc: reduced model U %.2f m/s at %.0f rpm, yaw %.3f/s per rad (tau %.2f s), heave %.2f m/s per rad "
                "(tau %.2f s)",
                reduced_.speed_m_s, reduced_.rpm, reduced_.yaw_gain, reduced_.yaw_tau_s, reduced_.heave_gain,
                reduced_.heave_tau_s);
  char limit[120];
  if (c_.solve_limit == SolveLimit::kWallTime)
    std::snprintf(limit, sizeof limit, "; a solve ends after %d iterations or %.0f ms", c_.max_iterations,
                  1000.0 * c_.time_budget_s);
  else
    std::snprintf(limit, sizeof limit, "; a solve ends after %d iterations, whatever the time", c_.max_iterations);
  if (!c_.closed_loop) return std::string(line) + limit;
  char loop[160];
  std::snprintf(loop, sizeof loop, "; plans setpoints over the autopilot's closed loop (dive %.2f m/s, tau %.2f s)",
                reduced_.dive_speed_m_s, reduced_.dive_tau_s);
  return std::string(line) + limit + loop;
}

namespace {

// Setpoints that hold course and depth, in every block.
std::vector<double> HoldBlocks(const NmpcInput& in) {
  std::vector<double> x(kParams, 0.0);
  for (int b = 0; b < kMaxBlocks; ++b) {
    x[static_cast<std::size_t>(2 * b)] = in.psi;
    x[static_cast<std::size_t>(2 * b + 1)] = in.p_W.z();
  }
  return x;
}

// The solve's starts: the last solution shifted one step, `hold` (straight
// ahead: the fins at zero, or in closed loop the present heading and
// depth), and hold turned to either side by `turn` (half rudder; 60 degrees
// of heading); the cheapest one is refined. A single start can sit on a
// saddle (a path straight behind a peer's feels no sideways pull), so the
// cost decides between the shapes first. With wrap_about (closed loop: the
// present heading) the last solution's headings are moved to within pi of
// it.
std::vector<std::vector<double>> Starts(const std::vector<double>& warm, int blocks, int horizon_steps,
                                        const std::vector<double>& hold, double turn,
                                        std::optional<double> wrap_about) {
  std::vector<std::vector<double>> starts;
  if (warm.size() == static_cast<std::size_t>(kParams)) {
    std::vector<double> w = hold;
    const int shift = blocks == horizon_steps ? 1 : 0;
    for (int b = 0; b < blocks; ++b) {
      const int from = std::min(blocks - 1, b + shift);
      double first = warm[static_cast<std::size_t>(2 * from)];
      if (wrap_about) first = *wrap_about + std::remainder(first - *wrap_about, 2.0 * kPi);
      w[static_cast<std::size_t>(2 * b)] = first;
      w[static_cast<std::size_t>(2 * b + 1)] = warm[static_cast<std::size_t>(2 * from + 1)];
    }
    starts.push_back(w);
  }
  starts.push_back(hold);
  for (double side : {-1.0, 1.0}) {
    std::vector<double> turned = hold;
    for (int b = 0; b < blocks; ++b) turned[static_cast<std::size_t>(2 * b)] += side * turn;
    starts.push_back(turned);
  }
  return starts;
}

// The mean normalised gain along a path.
double MeanGain(const NmpcPlanner::Impl& impl, const std::vector<Vector3>& path) {
  double g = 0.0;
  for (const Vector3& q : path) g += impl.Gain(q.x(), q.y(), q.z());
  return g / static_cast<double>(path.size());
}

// A layer cell's normalised gain (row = north index).
double LayerGain(const NmpcPlanner::Impl& impl, int i, int j, int k) {
  return impl.layers[static_cast<std::size_t>(k)][static_cast<std::size_t>(i * impl.grid.ny() + j)];
}

// Calls f(cell index, centre) for every cell, layer by layer, north index
// before east (the order the sums below were always taken in).
template <typename F>
void ForEachCell(const Grid3& g, F&& f) {
  for (int k = 0; k < g.nz(); ++k)
    for (int i = 0; i < g.nx(); ++i)
      for (int j = 0; j < g.ny(); ++j) f(i, j, k, g.CellCenter(CellIndex{i, j, k}));
}

// Areas of high interest: the gain's gradient reaches only a footprint
// from the path, so an area a few metres off would go unseen. The nearest
// area that still holds gain (cells whose own gain, before the area's
// factor, is above 0.3) and is nearer to this vehicle than to any peer
// draws the horizon's end to the gain-weighted centre of those cells, with
// its factor, unless the guess already passes through the area. An area
// within one horizon's travel (reach_m) pulls as hard as the gain along
// the path.
void AttractToHighInterest(const NmpcPlanner::Impl& impl, const mission::MissionWeights& weights,
                           const NmpcInput& in, const std::vector<Vector3>& guess, double alpha_attract,
                           double reach_m, PlanCost& cost) {
  double nearest = std::numeric_limits<double>::infinity();
  for (const mission::Zone& z : weights.zones) {
    if (z.kind != mission::Zone::Kind::kHighInterest) continue;
    const double factor = 1.0 + weights.alpha_zone * z.weight;
    Vector3 sum = Vector3::Zero();
    double wsum = 0.0;
    ForEachCell(impl.grid, [&](int i, int j, int k, const Vector3& c) {
      if (!z.Contains(c.x(), c.y(), c.z())) return;
      const double own = LayerGain(impl, i, j, k) * impl.layer_scale / factor;
      if (own <= 0.3) return;
      sum += own * c;
      wsum += own;
    });
    if (wsum <= 0.0) continue;
    const Vector3 centre = sum / wsum;
    const double d = (centre - in.p_W).norm();
    // Like with like, so exactly one vehicle takes it: where the peers are
    // now (their plans' first points) against where this one is.
    bool ours = d < nearest;
    for (const PeerPath& pp : in.peers)
      if (!pp.points.empty() && (centre - pp.points.front()).norm() < d) ours = false;
    bool passes = false;
    for (const Vector3& q : guess) passes = passes || z.Contains(q.x(), q.y(), q.z());
    if (!ours || passes) continue;
    nearest = d;
    cost.attract = true;
    cost.attractor = centre;
    cost.attract_weight = alpha_attract * factor;
    cost.attract_scale = 1.0 / std::max(reach_m, 1.0);
  }
}

// Each live peer's planned end and its heading there.
struct PeerEnd {
  Vector3 p;
  double psi;
};
std::vector<PeerEnd> PeerEnds(const NmpcInput& in) {
  std::vector<PeerEnd> ends;
  for (const PeerPath& pp : in.peers) {
    if (pp.points.empty()) continue;
    const std::size_t n = pp.points.size();
    const Vector3 step = n >= 2 ? Vector3(pp.points[n - 1] - pp.points[n - 2]) : Vector3::Zero();
    ends.push_back({pp.points.back(), std::atan2(step.y(), step.x())});
  }
  return ends;
}

// Whether a peer takes cell c from this vehicle, which reaches it in d
// (m, by the turn and run): a peer whose planned end lies nearer than d
// and than claim_m and that reaches it by a shorter turn and run.
bool APeersCell(const std::vector<PeerEnd>& ends, double radius, const Vector3& c, double d, double claim_m) {
  for (const PeerEnd& e : ends)
    if ((c - e.p).norm() < std::min(d, claim_m) && TurnThenStraightLength(e.p, e.psi, radius, c) < d) return true;
  return false;
}

// The target both attractions share: among the cells `may(i, j, k)`
// admits, the one this vehicle reaches by the shortest turn and run for
// which `takes(c, d)` holds (d that length); then the centre of the cells
// within two turning radii of it, each weighted by `weight(i, j, k, c, d)`
// (0 leaves it out). Empty when no cell is taken.
template <typename May, typename Takes, typename Weight>
std::optional<Vector3> SoonestThenCentre(const NmpcPlanner::Impl& impl, const NmpcInput& in, double radius, May may,
                                         Takes takes, Weight weight) {
  double nearest = std::numeric_limits<double>::infinity();
  Vector3 target = Vector3::Zero();
  ForEachCell(impl.grid, [&](int i, int j, int k, const Vector3& c) {
    if (!may(i, j, k)) return;
    if ((c - in.p_W).norm() >= nearest) return;  // a path is never shorter than the line
    const double d = TurnThenStraightLength(in.p_W, in.psi, radius, c);
    if (d >= nearest || !takes(c, d)) return;
    nearest = d;
    target = c;
  });
  if (!std::isfinite(nearest)) return std::nullopt;
  Vector3 sum = Vector3::Zero();
  double wsum = 0.0;
  const double around = 2.0 * radius;
  ForEachCell(impl.grid, [&](int i, int j, int k, const Vector3& c) {
    if ((c - target).norm() > around) return;
    const double w = weight(i, j, k, c, nearest);
    if (w > 0.0) {
      sum += w * c;
      wsum += w;
    }
  });
  return Vector3(sum / wsum);
}

// Where the gain is flat: the cell that still has gain and that this
// vehicle reaches by the shortest turn and run, among those it reaches
// sooner than any peer from its planned end; then the gain-weighted centre
// of the gainy cells within a turning circle of it (not the centre of all
// of them, which can lie in water already measured). Empty when no cell
// is this vehicle's.
std::optional<Vector3> UnknownWaterTarget(const NmpcPlanner::Impl& impl, const NmpcInput& in, double radius) {
  const std::vector<PeerEnd> ends = PeerEnds(in);
  const double anywhere = std::numeric_limits<double>::infinity();
  return SoonestThenCentre(
      impl, in, radius, [&](int i, int j, int k) { return LayerGain(impl, i, j, k) > 0.5; },
      [&](const Vector3& c, double d) { return !APeersCell(ends, radius, c, d, anywhere); },
      [&](int i, int j, int k, const Vector3&, double) {
        const double w = LayerGain(impl, i, j, k);
        return w > 0.3 ? w : 0.0;
      });
}

// Water that stays (the file comment): the target among the cells whose
// water stays at least kResidenceRelease of the longest stay. Empty when
// none is this vehicle's.
constexpr double kResidenceRelease = 0.85;

std::optional<Vector3> WaterThatStaysTarget(const NmpcPlanner::Impl& impl, const NmpcInput& in, double radius,
                                            double speed_m_s, double floor_s, double left_s) {
  const std::vector<PeerEnd> ends = PeerEnds(in);
  // A peer takes the cells it reaches sooner within this of its planned
  // end: the band of staying water is wide, and a peer far from it takes
  // none of it.
  const double claim_m = 2.0 * radius;
  auto stays = [&](int i, int j, int k) {
    return std::min(impl.residence[impl.grid.Linear({i, j, k})], left_s) >= floor_s;
  };
  // The gain of the water there on arrival, read where that water is now.
  auto arrival_gain = [&](const Vector3& c, double travel_m) {
    const CellIndex from = impl.NearestCell(c - impl.Current(c) * (travel_m / speed_m_s));
    return LayerGain(impl, from.i, from.j, from.k);
  };
  return SoonestThenCentre(
      impl, in, radius, stays,
      [&](const Vector3& c, double d) { return arrival_gain(c, d) > 0.5 && !APeersCell(ends, radius, c, d, claim_m); },
      // The centre of this vehicle's such cells around it (not the peers').
      [&](int i, int j, int k, const Vector3& c, double nearest) {
        if (!stays(i, j, k)) return 0.0;
        const double w = arrival_gain(c, nearest);
        if (w <= 0.3 || APeersCell(ends, radius, c, TurnThenStraightLength(in.p_W, in.psi, radius, c), claim_m))
          return 0.0;
        return w;
      });
}

// Starts the pull when the water around the vehicle stays less than
// stay_below of the longest stay, holds it until it stays
// kResidenceRelease of it; `seeking` carries that between solves.
void AttractToWaterThatStays(const NmpcPlanner::Impl& impl, const NmpcConfig& c, const ReducedModel& m,
                             const NmpcInput& in, bool& seeking, PlanCost& cost) {
  // Water that stays as long as the whole mission lasts is as good as any
  // (in a slow current every cell may be such water).
  const double left = impl.mission_s > 0.0 ? impl.mission_s : NmpcPlanner::Impl::kResidenceCap_s;
  if (c.alpha_stay <= 0.0 || impl.residence_best <= 0.0) return;
  const double best = std::min(impl.residence_best, left), here = std::min(impl.ResidenceAt(in.p_W), left);
  if (!seeking && here < c.stay_below * best) seeking = true;
  if (seeking && here >= kResidenceRelease * best) seeking = false;
  if (!seeking) return;
  const std::optional<Vector3> target =
      WaterThatStaysTarget(impl, in, m.turn_radius_m, m.speed_m_s, kResidenceRelease * best, left);
  if (!target) {
    seeking = false;
    return;
  }
  cost.attract = true;
  cost.attractor = *target;
  cost.attract_weight = c.alpha_stay;
  cost.attract_scale = 1.0 / (m.speed_m_s * c.sample_time_s * c.horizon_steps);
}

// Flat gain: after flat_for_steps solves in a row whose guess reads a mean
// gain below flat_gain, the horizon's end is drawn toward the remaining
// unknown and the horizon lengthened to flat_horizon_steps. flat_gain 0
// turns this off: the bicubic reading dips below zero beside known cells,
// and a mean below 0 would count as flat.
// flat_count counts those solves.
void AttractWhereFlat(const NmpcPlanner::Impl& impl, const NmpcConfig& c, double turn_radius_m, const NmpcInput& in,
                      const std::vector<Vector3>& guess, int& flat_count, PlanCost& cost, NmpcConfig& used) {
  const double mean = MeanGain(impl, guess);
  const bool flat_now = c.flat_gain > 0.0 && mean < c.flat_gain;
  flat_count = flat_now ? flat_count + 1 : 0;
  if (!flat_now || flat_count < c.flat_for_steps) return;
  if (const std::optional<Vector3> target = UnknownWaterTarget(impl, in, turn_radius_m)) {
    cost.attract = true;
    cost.attractor = *target;
    cost.attract_weight = c.alpha_attract;
    cost.attract_scale = 1.0 / std::max(impl.grid.max_corner().x() - impl.grid.origin().x(), 1.0);
  }
  if (c.flat_horizon_steps > c.horizon_steps) used.horizon_steps = c.flat_horizon_steps;
}

// The peers that reach the gateway without this vehicle: those within
// range of it, directly or through a chain of such peers (a breadth-first
// walk from the gateway over the peers' points).
std::vector<Vector3> ReachTheGateway(const std::vector<Vector3>& peers, const Vector3& gateway, double range_m) {
  std::vector<Vector3> reached;
  std::vector<bool> taken(peers.size(), false);
  std::vector<Vector3> frontier = {gateway};
  while (!frontier.empty()) {
    const Vector3 from = frontier.back();
    frontier.pop_back();
    for (std::size_t j = 0; j < peers.size(); ++j)
      if (!taken[j] && (peers[j] - from).norm() <= range_m) {
        taken[j] = true;
        reached.push_back(peers[j]);
        frontier.push_back(peers[j]);
      }
  }
  return reached;
}

// Each own step's contacts for the communication range, each live peer at
// its plan's point nearest in time to the step. Without a gateway every
// peer is a contact. With one, the contacts are the gateway and the peers
// that reach it without this vehicle, so a pair far from the gateway is
// not in touch with the shore and both are drawn back, and a vehicle that
// relays others is held within range of the gateway or of a peer that
// reaches it. Every step of a list has its own contacts; none at all (no
// peer planned, no gateway) gives an empty list.
std::vector<std::vector<Vector3>> ContactsAtSteps(const NmpcInput& in, double sample_time_s, int steps,
                                                  const std::optional<Vector3>& gateway, double range_m) {
  const bool any = gateway || std::any_of(in.peers.begin(), in.peers.end(),
                                          [](const PeerPath& pp) { return !pp.points.empty(); });
  if (!any) return {};
  std::vector<std::vector<Vector3>> at(static_cast<std::size_t>(steps));
  for (int k = 0; k < steps; ++k) {
    const double t = in.t_s + sample_time_s * (k + 1);
    std::vector<Vector3> peers;
    for (const PeerPath& pp : in.peers) {
      if (pp.points.empty()) continue;
      const double j = std::round((t - pp.t0_s) / (pp.ts_s > 0.0 ? pp.ts_s : 1.0));
      const auto last = static_cast<double>(pp.points.size() - 1);
      peers.push_back(pp.points[static_cast<std::size_t>(std::clamp(j, 0.0, last))]);
    }
    auto& here = at[static_cast<std::size_t>(k)];
    if (!gateway) {
      here = std::move(peers);
      continue;
    }
    here = ReachTheGateway(peers, *gateway, range_m);
    here.push_back(*gateway);
  }
  return at;
}

// The peers' planned points at each of this vehicle's steps over the
// horizon decided (for repulsion and separation).
std::vector<std::vector<Vector3>> PeersAtSteps(const NmpcInput& in, double sample_time_s, int steps) {
  std::vector<std::vector<Vector3>> at(static_cast<std::size_t>(steps));
  for (const PeerPath& pp : in.peers)
    for (std::size_t j = 0; j < pp.points.size(); ++j) {
      const double tj = pp.t0_s + pp.ts_s * static_cast<double>(j);
      const double kf = (tj - in.t_s) / sample_time_s - 1.0;  // own step index at that time
      const long k = std::lround(kf);
      if (std::abs(kf - static_cast<double>(k)) < 0.25 && k >= 0 && k < steps)
        at[static_cast<std::size_t>(k)].push_back(pp.points[j]);
    }
  return at;
}

// The start whose residuals' sum of squares is least (the first on a tie).
std::vector<double> CheapestStart(const PlanCost& cost, const std::vector<std::vector<double>>& starts) {
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> x;
  std::vector<double> r(static_cast<std::size_t>(cost.NumResiduals()));
  for (const auto& start : starts) {
    cost(start.data(), r.data());
    double sq = 0.0;
    for (double v : r) sq += v * v;
    if (sq < best) {
      best = sq;
      x = start;
    }
  }
  return x.empty() ? starts.front() : x;
}

// Hard bounds: every block within the fins' limits; the first (applied)
// one also within one step's rate limit of the last command. x is moved
// inside them.
// Closed loop: headings within pi of the present one, depths within the
// autopilot's limits.
void BoundSetpoints(const NmpcInput& in, const AutopilotParams& g, std::vector<double>& x, ceres::Problem& problem) {
  for (int b = 0; b < kMaxBlocks; ++b) {
    const double lo[2] = {in.psi - kPi, g.min_depth_m}, hi[2] = {in.psi + kPi, g.max_depth_m};
    for (int j = 0; j < 2; ++j) {
      const int at = 2 * b + j;
      x[static_cast<std::size_t>(at)] = std::clamp(x[static_cast<std::size_t>(at)], lo[j], hi[j]);
      problem.SetParameterLowerBound(x.data(), at, lo[j]);
      problem.SetParameterUpperBound(x.data(), at, hi[j]);
    }
  }
}

void BoundBlocks(const NmpcPlanner::Impl& impl, const ActuatorState& last, double dt, std::vector<double>& x,
                 ceres::Problem& problem) {
  const ActuatorState& mx = impl.max;
  const ActuatorState& rt = impl.max_rate;
  for (int b = 0; b < kMaxBlocks; ++b) {
    double lo_r = -mx.rudder_rad, hi_r = mx.rudder_rad, lo_s = -mx.stern_rad, hi_s = mx.stern_rad;
    if (b == 0) {
      lo_r = std::max(lo_r, last.rudder_rad - rt.rudder_rad * dt);
      hi_r = std::min(hi_r, last.rudder_rad + rt.rudder_rad * dt);
      lo_s = std::max(lo_s, last.stern_rad - rt.stern_rad * dt);
      hi_s = std::min(hi_s, last.stern_rad + rt.stern_rad * dt);
    }
    if (lo_r > hi_r) lo_r = hi_r = std::clamp(last.rudder_rad, -mx.rudder_rad, mx.rudder_rad);
    if (lo_s > hi_s) lo_s = hi_s = std::clamp(last.stern_rad, -mx.stern_rad, mx.stern_rad);
    x[static_cast<std::size_t>(2 * b)] = std::clamp(x[static_cast<std::size_t>(2 * b)], lo_r, hi_r);
    x[static_cast<std::size_t>(2 * b + 1)] = std::clamp(x[static_cast<std::size_t>(2 * b + 1)], lo_s, hi_s);
    problem.SetParameterLowerBound(x.data(), 2 * b, lo_r);
    problem.SetParameterUpperBound(x.data(), 2 * b, hi_r);
    problem.SetParameterLowerBound(x.data(), 2 * b + 1, lo_s);
    problem.SetParameterUpperBound(x.data(), 2 * b + 1, hi_s);
  }
}

// Refines x in place under the bounds; the cost is the problem's (Ceres
// deletes it).
ceres::Solver::Summary SolveBounded(const NmpcPlanner::Impl& impl, const NmpcConfig& c, const NmpcInput& in,
                                    PlanCost* cost, std::vector<double>& x) {
  ceres::Problem problem;
  problem.AddResidualBlock(
      new ceres::AutoDiffCostFunction<PlanCost, ceres::DYNAMIC, kParams>(cost, cost->NumResiduals()), nullptr,
      x.data());
  if (c.closed_loop)
    BoundSetpoints(in, cost->m->autopilot, x, problem);
  else
    BoundBlocks(impl, in.last_command, c.sample_time_s, x, problem);
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = c.max_iterations;
  // Without a wall budget, Ceres's own default (1e9 s): only the
  // iterations and convergence end the solve.
  if (c.solve_limit == SolveLimit::kWallTime) options.max_solver_time_in_seconds = c.time_budget_s;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  options.function_tolerance = 1e-5;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  return summary;
}

bool AllFinite(const std::vector<double>& x) {
  for (double v : x)
    if (!std::isfinite(v)) return false;
  return true;
}

}  // namespace

double NmpcPlanner::ResidenceAt(const Vector3& p_W) const {
  return impl_->residence.empty() ? 0.0 : impl_->ResidenceAt(p_W);
}

NmpcResult NmpcPlanner::Plan(const NmpcInput& in, const FieldMap& map) {
  const auto t0 = std::chrono::steady_clock::now();
  impl_->LoadMap(map, weights_, c_.gain);
  impl_->LoadFlow(in.t_s);
  // The cost reads `used` through a pointer: a flat gain lengthens its
  // horizon below, before the residuals are counted.
  NmpcConfig used = c_;
  used.alpha_info = weights_.alpha_info;
  used.alpha_coll = weights_.alpha_coll;
  used.alpha_comms = weights_.alpha_comms;
  PlanCost* cost = new PlanCost(impl_.get(), &used, &reduced_, &in, blocks_);
  for (const mission::Zone& z : weights_.zones)
    if (z.kind == mission::Zone::Kind::kForbidden) cost->forbidden.push_back(&z);
  cost->footprint = std::hypot(impl_->grid.spacing().head<2>().maxCoeff(), in.position_sigma_m);
  cost->z_scale = impl_->grid.nz() > 1 ? cost->footprint / (0.5 * impl_->grid.spacing().z()) : 0.0;
  for (const PeerPath& pp : in.peers)
    for (std::size_t j = 0; j < pp.points.size(); ++j)
      cost->peer_points.push_back({pp.points[j], pp.t0_s + pp.ts_s * static_cast<double>(j), impl_->Current(pp.points[j])});

  // Holding course and depth: the straight start and the fallback.
  const std::vector<double> hold = c_.closed_loop ? HoldBlocks(in) : std::vector<double>(kParams, 0.0);
  const std::vector<std::vector<double>> starts =
      c_.closed_loop ? Starts(warm_, blocks_, c_.horizon_steps, hold, kPi / 3.0, in.psi)
                     : Starts(warm_, blocks_, c_.horizon_steps, hold, 0.5 * impl_->max.rudder_rad, std::nullopt);
  const std::vector<Vector3> guess = Rollout(in, starts.front());  // what both attractions look at
  AttractToHighInterest(*impl_, weights_, in, guess, c_.alpha_attract,
                        reduced_.speed_m_s * c_.sample_time_s * c_.horizon_steps, *cost);
  if (!cost->attract) {
    if (c_.alpha_stay > 0.0) impl_->LoadResidence(in.t_s);
    AttractToWaterThatStays(*impl_, c_, reduced_, in, seeking_, *cost);
  }
  if (cost->attract) flat_count_ = 0;  // an area of high interest, or water that stays, leads
  else AttractWhereFlat(*impl_, c_, reduced_.turn_radius_m, in, guess, flat_count_, *cost, used);
  cost->peers_at = PeersAtSteps(in, c_.sample_time_s, used.horizon_steps);
  if (used.alpha_comms > 0.0 && used.comms_range_m > 0.0)
    cost->contacts_at =
        ContactsAtSteps(in, c_.sample_time_s, used.horizon_steps, used.comms_gateway, used.comms_range_m);
  const bool attracted = cost->attract;
  std::vector<double> x = CheapestStart(*cost, starts);
  const ceres::Solver::Summary summary = SolveBounded(*impl_, c_, in, cost, x);  // deletes the cost

  // A usable finite solution gives the command and the next warm start;
  // else the fins go toward neutral within their rate limits. Either way
  // the rpm is cruise within one step's rate limit.
  const bool usable = summary.IsSolutionUsable() && AllFinite(x);
  const ActuatorState& last = in.last_command;
  const ActuatorState& rt = impl_->max_rate;
  const double dt = c_.sample_time_s;
  const double rpm = std::clamp(reduced_.rpm, last.rpm - rt.rpm * dt, last.rpm + rt.rpm * dt);
  NmpcResult out;
  out.attracted = attracted;
  out.fallback = !usable;
  if (c_.closed_loop) {
    // The first block's setpoints (holding course and depth on a failed
    // solve); the fins are the autopilot's.
    const std::vector<double>& sp = usable ? x : hold;
    out.setpoints = Setpoints{sp[0], sp[1], reduced_.speed_m_s};
    out.command = {0.0, 0.0, reduced_.rpm};
    out.status = !usable ? "fallback: " + summary.message
                 : summary.termination_type == ceres::CONVERGENCE ? "converged"
                                                                  : "best within budget";
  } else if (usable) {
    out.command = {x[0], x[1], rpm};
    out.status = summary.termination_type == ceres::CONVERGENCE ? "converged" : "best within budget";
  } else {
    const double rs = rt.rudder_rad * dt, ss = rt.stern_rad * dt;
    out.command = {std::clamp(0.0, last.rudder_rad - rs, last.rudder_rad + rs),
                   std::clamp(0.0, last.stern_rad - ss, last.stern_rad + ss), rpm};
    out.status = "fallback: " + summary.message;
  }
  warm_ = usable ? x : std::vector<double>{};
  out.path = Rollout(in, usable ? x : hold, used.horizon_steps);
  out.iterations = static_cast<int>(summary.iterations.size());
  out.cost = summary.final_cost;
  out.predicted_gain = MeanGain(*impl_, out.path);
  out.solve_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

namespace {

// Sequential measurement updates (eq. 5) of the map's variances at the
// path's points with a Gaussian footprint; `worth(before, after)` is what
// one cell's update brings.
template <typename Worth>
double PathUpdates(const FieldMap& map, const std::vector<Vector3>& path, double r, double sigma, Worth worth) {
  const Grid3& g = map.grid();
  std::map<std::size_t, double> b;  // the touched cells' variances
  auto var = [&](std::size_t c) {
    const auto it = b.find(c);
    return it == b.end() ? map.Variance(c) : it->second;
  };
  double gained = 0.0;
  const int reach = static_cast<int>(std::ceil(3.0 * sigma / g.spacing().head<2>().minCoeff()));
  for (const Vector3& p : path) {
    const auto at = g.CellOf(p);
    if (!at) continue;
    std::vector<std::pair<std::size_t, double>> w;
    double total = 0.0;
    g.ForEachNeighbour(*at, reach, [&](const CellIndex& n) {
      if (n.k != at->k || map.IsLand(g.Linear(n))) return;  // no sample is taken on land
      const double d2 = (g.CellCenter(n) - p).head<2>().squaredNorm();
      const double e = std::exp(-d2 / (2.0 * sigma * sigma));
      w.push_back({g.Linear(n), e});
      total += e;
    });
    for (const auto& [c, e] : w) {
      const double before = var(c), prob = e / total;
      const double after = before - prob * before * before / (before + r);
      gained += worth(before, after);
      b[c] = after;
    }
  }
  return gained;
}

}  // namespace

double NmpcPlanner::PathVarianceReduction(const FieldMap& map, const std::vector<Vector3>& path, double r, double sigma) {
  return PathUpdates(map, path, r, sigma, [](double before, double after) { return before - after; });
}

double NmpcPlanner::PathInformationGain(const FieldMap& map, const std::vector<Vector3>& path, double r, double sigma) {
  const double cap = 1.0 / r;
  return PathUpdates(map, path, r, sigma,
                     [cap](double before, double after) { return std::min(1.0 / after, cap) - std::min(1.0 / before, cap); });
}

}  // namespace auvmap::agent
