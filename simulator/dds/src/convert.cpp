#include "auvmap/simulator/dds/convert.hpp"

#include "auvmap/common/demand.hpp"
#include "auvmap/dds/convert.hpp"

namespace auvmap::simulator::dds {

using ::auvmap::dds::PackCovariance;

::auvmap::Clock MakeClock(std::uint64_t step, double t_s, double dt_s, bool lockstep) {
  ::auvmap::Clock c;
  c.step(step);
  c.t_s(t_s);
  c.dt_s(dt_s);
  c.lockstep(lockstep);
  return c;
}

::auvmap::NavEstimate MakeNav(int vehicle_id, std::uint64_t step, double t_s, const NavFix& nav,
                              const VehicleState& truth) {
  ::auvmap::NavEstimate n;
  n.vehicle_id(static_cast<std::uint16_t>(vehicle_id));
  n.step(step);
  n.t_s(t_s);
  n.p_W({nav.p_W.x(), nav.p_W.y(), nav.p_W.z()});
  n.p_cov(PackCovariance(nav.p_cov));
  n.euler_rad({truth.eta[3], truth.eta[4], truth.eta[5]});
  n.nu_B({truth.nu[0], truth.nu[1], truth.nu[2], truth.nu[3], truth.nu[4], truth.nu[5]});
  n.at_surface(nav.at_surface);
  return n;
}

::auvmap::SensorSample ToIdl(const SampleRecord& s, std::uint64_t step) {
  ::auvmap::SensorSample m;
  m.vehicle_id(static_cast<std::uint16_t>(s.vehicle_id));
  m.seq(s.seq);
  m.step(step);
  m.t_s(s.t_s);
  m.value(s.value);
  m.noise_variance(s.noise_variance);
  m.p_W({s.nav.p_W.x(), s.nav.p_W.y(), s.nav.p_W.z()});
  m.p_cov(PackCovariance(s.nav.p_cov));
  return m;
}

::auvmap::TruthSnapshot MakeTruth(std::uint64_t step, double t_s, const Grid3& g, const std::vector<double>& values) {
  AUVMAP_DEMAND(values.size() == g.size());
  // The IDL bound: larger maps send no snapshot (the caller checks).
  AUVMAP_DEMAND(values.size() <= 1048576);
  ::auvmap::TruthSnapshot t;
  t.step(step);
  t.t_s(t_s);
  t.nx(static_cast<std::uint32_t>(g.nx()));
  t.ny(static_cast<std::uint32_t>(g.ny()));
  t.nz(static_cast<std::uint32_t>(g.nz()));
  t.values().assign(values.begin(), values.end());
  return t;
}

ReceivedCommand FromIdl(const ::auvmap::ActuatorCommand& c) {
  return ReceivedCommand{static_cast<long long>(c.vehicle_id()), c.step(), c.rudder_rad(), c.stern_rad(), c.rpm()};
}

ReceivedCommand FromIdl(const ::auvmap::SetpointCommand& c) {
  ReceivedCommand r{static_cast<long long>(c.vehicle_id()), c.step(), 0.0, 0.0, 0.0};
  r.setpoints = Setpoints{c.heading_rad(), c.depth_m(), c.speed_m_s()};
  return r;
}

}  // namespace auvmap::simulator::dds
