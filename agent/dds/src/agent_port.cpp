#include "auvmap/agent/dds/agent_port.hpp"

#include <chrono>
#include <thread>

#include "auvmap/common/security_files.hpp"
#include "auvmap/dds/convert.hpp"

namespace auvmap::agent::dds {
namespace {

template <std::size_t N>
Eigen::Matrix<double, static_cast<int>(N), 1> Vec(const std::array<double, N>& a) {
  return Eigen::Map<const Eigen::Matrix<double, static_cast<int>(N), 1>>(a.data());
}

}  // namespace

NavMessage FromIdl(const ::auvmap::NavEstimate& n) {
  NavMessage m;
  m.vehicle_id = n.vehicle_id();
  m.step = n.step();
  m.t_s = n.t_s();
  m.p_W = Vec(n.p_W());
  m.p_cov = auvmap::dds::UnpackCovariance(n.p_cov());
  m.euler_rad = Vec(n.euler_rad());
  m.nu_B = Vec(n.nu_B());
  return m;
}

OwnSample FromIdl(const ::auvmap::SensorSample& s) {
  OwnSample o;
  o.vehicle_id = s.vehicle_id();
  o.seq = s.seq();
  o.t_s = s.t_s();
  o.p_W = Vec(s.p_W());
  o.p_cov = auvmap::dds::UnpackCovariance(s.p_cov());
  o.value = s.value();
  o.noise_variance = s.noise_variance();
  return o;
}

::auvmap::AgentStatus ToIdl(const StatusReport& r) {
  ::auvmap::AgentStatus st;
  st.agent_id(r.agent_id);
  st.step(r.step);
  st.t_s(r.t_s);
  st.measurements_own(r.measurements_own);
  st.measurements_peer(r.measurements_peer);
  st.rejected(r.rejected);
  st.last_solve_ms(r.last_solve_ms);
  st.solves(r.solves);
  if (r.solve_ms_median) st.solve_ms_median(*r.solve_ms_median);
  if (r.solve_ms_p99) st.solve_ms_p99(*r.solve_ms_p99);
  if (r.solve_ms_max) st.solve_ms_max(*r.solve_ms_max);
  st.state(r.state.substr(0, 64));
  return st;
}

AgentPort::AgentPort(const Scenario& s, std::uint16_t id, const PortOptions& o, MeasurementVerifier* verifier)
    : s_(s),
      id_(id),
      participant_(o.domain, "auvmap-agent-" + std::to_string(id), auvmap::dds::ParseTransport(o.transport), o.link_loss,
                   s.seed * 65536u + id, auvmap::dds::Security{o.security, security::AgentIdentity(id)},
                   auvmap::dds::MissionProcesses(s.vehicles.size())),
      plan_r_(participant_.MakeVehicleReaders<::auvmap::PlannedPath>(auvmap::dds::FleetVehicles(s, id), participant_.secure())),
      weights_r_(participant_.MakeReader<::auvmap::MissionWeights>()),
      gossip_(participant_, id, auvmap::dds::AntiEntropyFor(s)),
      comms_(participant_, s, id, o.comms_gate, (gossip_.SetVerifier(verifier), gossip_)),
      plan_w_(participant_.MakeWriter<::auvmap::PlannedPath>(auvmap::dds::VehiclePartition(id))),
      status_w_(participant_.MakeWriter<::auvmap::AgentStatus>(auvmap::dds::VehiclePartition(id))),
      status_r_(participant_.MakeVehicleReaders<::auvmap::AgentStatus>(auvmap::dds::FleetVehicles(s, id), participant_.secure())) {
  if (verifier != nullptr) withdrawals_.emplace(participant_, o.security, *verifier);
}

Arrivals AgentPort::Collect(double now_s, long long clock_step) {
  Arrivals in;
  in.now_s = now_s;
  // The gate follows the mission's time: what this agent hears depends on
  // where the vehicles are.
  const double mission_t = clock_step >= 0 ? static_cast<double>(clock_step) * s_.time_step_s : 0.0;
  comms_.Update(mission_t, in.rejects);
  if (clock_step >= 0) gossip_.SetMissionTime(mission_t, now_s);
  // Withdrawals first: this pass's measurements are checked against them.
  if (withdrawals_) in.withdrawals = withdrawals_->Take(in.rejects);
  auvmap::dds::GossipArrivals arrived = gossip_.Take(now_s);
  in.live = std::move(arrived.live);
  in.batches = std::move(arrived.batches);
  for (auto& why : arrived.rejects) in.rejects.push_back(std::move(why));
  CollectPlans(in);
  CollectStatuses(in);
  CollectWeights(in);
  return in;
}

void AgentPort::CollectPlans(Arrivals& in) {
  std::vector<auvmap::dds::Sourced<::auvmap::PlannedPath>> plans;
  plan_r_.TakeAllSourced(plans);
  for (const auto& [p, writer] : plans) {
    if (p.agent_id() == id_ || !gossip_.Admit(p.agent_id(), p)) continue;
    if (auto why = auvmap::dds::WrongPartition("plan", "agent_id", p.agent_id(), writer); !why.empty()) {
      in.rejects.push_back(std::move(why));
      continue;
    }
    auto parsed = auvmap::dds::FromIdl(p);
    if (!parsed.value) {
      in.rejects.push_back(parsed.error);
      continue;
    }
    const auvmap::dds::PeerPlan& pp = *parsed.value;
    in.plans.push_back(PeerPlanMessage{pp.agent, pp.step, pp.t0_s, pp.ts_s, pp.path, pp.measured_through});
  }
}

void AgentPort::CollectStatuses(Arrivals& in) {
  std::vector<auvmap::dds::Sourced<::auvmap::AgentStatus>> statuses;
  status_r_.TakeAllSourced(statuses);
  for (const auto& [st, writer] : statuses) {
    if (st.agent_id() == id_ || !gossip_.Admit(st.agent_id(), st)) continue;
    if (auto why = auvmap::dds::WrongPartition("status", "agent_id", st.agent_id(), writer); !why.empty())
      in.rejects.push_back(std::move(why));
    else
      in.statuses.push_back(PeerStatusMessage{st.agent_id(), st.state().to_string()});
  }
}

void AgentPort::CollectWeights(Arrivals& in) {
  std::vector<::auvmap::MissionWeights> weights;
  weights_r_.TakeAll(weights);
  for (const auto& w : weights) {
    auto parsed = auvmap::dds::FromIdl(w);
    in.weights.push_back(WeightsMessage{w.revision(), std::move(parsed.value), parsed.error});
  }
}

void AgentPort::Send(const StepActions& a) {
  for (const auto& own : a.own) gossip_.Publish(own.measurement);
  if (a.plan) {
    const auto plan = auvmap::dds::MakePlan(id_, a.plan->step, a.plan->t0_s, a.plan->ts_s, ToString(a.plan->planner),
                                            a.plan->path, a.plan->measured_through);
    if (gossip_.SpendOn(plan)) plan_w_.Write(plan);  // else the next plan goes
  }
  if (a.status) {
    const auto st = ToIdl(*a.status);
    if (gossip_.SpendOn(st)) status_w_.Write(st);
  }
}

std::vector<std::string> AgentPort::Gossip(const Knowledge& k, double now_s) {
  std::vector<std::string> rejects;
  gossip_.Answer(k.log(), now_s, rejects);
  gossip_.DigestIfDue(now_s, k.history().step(), k.map(), k.log());
  return rejects;
}

void AgentPort::LastWord(const AgentStep& core, const std::function<double()>& wall) {
  const Knowledge& k = core.knowledge();
  for (int i = 0; i < 5; ++i) {
    status_w_.Write(ToIdl(core.Status(wall())));
    gossip_.DigestNow(k.history().step(), k.map().Checksum(), k.log());
    std::this_thread::sleep_for(std::chrono::milliseconds(40));
  }
  gossip_.Flush(2.0);
}

std::vector<std::string> AgentPort::Figures() const {
  return auvmap::dds::LinkFigures(participant_, gossip_, comms_);
}

}  // namespace auvmap::agent::dds
