#include "auvmap/fieldserver/dds/field_port.hpp"

#include <spdlog/spdlog.h>

#include "auvmap/common/security_files.hpp"
#include "auvmap/dds/convert.hpp"

namespace auvmap::fieldserver::dds {

AgentRow FromIdl(const ::auvmap::AgentStatus& st) {
  AgentRow a;
  a.agent = st.agent_id();
  a.step = st.step();
  a.t_s = st.t_s();
  a.own = st.measurements_own();
  a.peer = st.measurements_peer();
  a.rejected = st.rejected();
  a.solves = st.solves();
  a.solve_ms_median = st.solve_ms_median();
  a.solve_ms_p99 = st.solve_ms_p99();
  a.solve_ms_max = st.solve_ms_max();
  a.state = st.state().to_string();
  return a;
}

FieldServerPort::FieldServerPort(const Scenario& s, const PortOptions& o, MeasurementVerifier* verifier)
    : s_(s),
      participant_(o.domain, "auvmap-fieldserver", auvmap::dds::ParseTransport(o.transport), o.link_loss,
                   s.seed * 65536u + 65535u, auvmap::dds::Security{o.security, security::kFieldServerIdentity},
                   auvmap::dds::MissionProcesses(s.vehicles.size())),
      clock_r_(participant_.MakeReader<::auvmap::Clock>()),
      plan_r_(participant_.MakeVehicleReaders<::auvmap::PlannedPath>(auvmap::dds::FleetVehicles(s), participant_.secure())),
      status_r_(participant_.MakeVehicleReaders<::auvmap::AgentStatus>(auvmap::dds::FleetVehicles(s), participant_.secure())),
      truth_r_(participant_.MakeReader<::auvmap::TruthSnapshot>()),
      gossip_(participant_, static_cast<std::uint16_t>(kFieldServerId), auvmap::dds::AntiEntropyFor(s)),
      comms_(participant_, s, static_cast<std::uint16_t>(kFieldServerId), o.comms_gate,
             (gossip_.SetVerifier(verifier), gossip_)),
      weights_w_(participant_.MakeWriter<::auvmap::MissionWeights>()),
      weights_r_(participant_.MakeReader<::auvmap::MissionWeights>()) {
  if (s.comms.enabled && s.comms.modem.enabled && s.comms.has_shore)
    modem_r_.emplace(participant_.MakeReader<::auvmap::ModemReception>(auvmap::dds::VehiclePartition(kFieldServerId)));
  if (verifier != nullptr) withdrawals_.emplace(participant_, o.security, *verifier);
}

auvmap::dds::WithdrawalPort::Offer FieldServerPort::PublishWithdrawals(FieldServerCore& core, const std::string& signed_list,
                                                                       const std::string& crl) {
  if (!withdrawals_) return {std::nullopt, "withdrawals: need security on (--security)"};
  auto offer = withdrawals_->Publish(signed_list, crl);
  if (offer.list)
    for (const auto& line : core.Withdraw(*offer.list)) spdlog::warn("{}", line);
  return offer;
}

void FieldServerPort::Wait() { clock_r_.Wait(0.02); }

Taken FieldServerPort::Collect(FieldServerCore& core, double now_s) {
  Taken taken;
  std::vector<::auvmap::Clock> clocks;
  clock_r_.TakeAll(clocks);
  std::vector<std::uint64_t> steps;
  for (const auto& c : clocks) steps.push_back(c.step());
  core.TakeClock(steps);
  std::vector<std::string> rejects;
  const long long k = core.clock_step();
  const double mission_t = k >= 0 ? static_cast<double>(k) * s_.time_step_s : 0.0;
  comms_.Update(mission_t, rejects);
  if (k >= 0) gossip_.SetMissionTime(mission_t, now_s);
  // Withdrawals first: this pass's measurements are checked against them.
  if (withdrawals_)
    for (auto& list : withdrawals_->Take(rejects)) {
      for (const auto& line : core.Withdraw(list)) spdlog::warn("{}", line);
      taken.withdrawals.push_back(std::move(list));
    }
  auvmap::dds::GossipArrivals in = gossip_.Take(now_s);
  if (modem_r_) {
    std::vector<::auvmap::ModemReception> heard;
    modem_r_->TakeAll(heard);
    std::vector<std::pair<double, std::vector<std::uint8_t>>> frames;
    for (const auto& r : heard)
      if (r.receiver_id() == kFieldServerId) frames.emplace_back(r.t_s(), r.data());
    core.TakeAcoustic(frames);
  }
  taken.fresh = core.TakeMeasurements(in.live, in.batches);
  for (const auto& d : gossip_.Answer(core.knowledge().log(), now_s, in.rejects))
    core.TakeDigest(d.agent, d.step, d.checksum, d.progress, now_s);
  for (const auto& why : rejects) core.Reject(why);
  for (const auto& why : in.rejects) core.Reject(why);
  CollectPlans(core, taken);
  CollectStatuses(core, taken);
  CollectTruth(core);
  CollectWeights(core, taken);
  return taken;
}

void FieldServerPort::CollectPlans(FieldServerCore& core, Taken& taken) {
  std::vector<auvmap::dds::Sourced<::auvmap::PlannedPath>> plans;
  plan_r_.TakeAllSourced(plans);
  for (const auto& [p, writer] : plans) {
    if (!gossip_.Admit(p.agent_id(), p)) continue;
    if (const auto why = auvmap::dds::WrongPartition("plan", "agent_id", p.agent_id(), writer); !why.empty()) {
      core.Reject(why);
      continue;
    }
    auto parsed = auvmap::dds::FromIdl(p);
    if (!parsed.value) {
      core.Reject(parsed.error);
      continue;
    }
    const auto& plan = *parsed.value;
    taken.plans.push_back(PlanRow{plan.agent, plan.step, plan.t0_s, plan.ts_s, p.planner().to_string(), plan.path});
  }
}

void FieldServerPort::CollectStatuses(FieldServerCore& core, Taken& taken) {
  std::vector<auvmap::dds::Sourced<::auvmap::AgentStatus>> statuses;
  status_r_.TakeAllSourced(statuses);
  for (const auto& [st, writer] : statuses) {
    if (!gossip_.Admit(st.agent_id(), st)) continue;
    if (const auto why = auvmap::dds::WrongPartition("status", "agent_id", st.agent_id(), writer); !why.empty())
      core.Reject(why);
    else
      taken.statuses.push_back(core.TakeStatus(FromIdl(st)));
  }
}

void FieldServerPort::CollectTruth(FieldServerCore& core) {
  std::vector<::auvmap::TruthSnapshot> truths;
  truth_r_.TakeAll(truths);
  for (auto& t : truths) core.TakeTruth(t.step(), t.nx(), t.ny(), t.nz(), std::move(t.values()));
}

void FieldServerPort::CollectWeights(FieldServerCore& core, Taken& taken) {
  std::vector<::auvmap::MissionWeights> weights;
  weights_r_.TakeAll(weights);
  for (const auto& w : weights) {
    if (w.revision() <= core.weights().revision) continue;
    auto parsed = auvmap::dds::FromIdl(w);
    if (!parsed.value)
      core.Reject(parsed.error);
    else if (core.OfferWeights(*parsed.value))
      taken.weights_adopted = true;
  }
}

void FieldServerPort::PublishWeights(const mission::MissionWeights& w) { weights_w_.Write(auvmap::dds::ToIdl(w)); }

void FieldServerPort::DigestIfDue(const Knowledge& k, double now_s) {
  gossip_.DigestIfDue(now_s, k.history().step(), k.map(), k.log());
}

std::vector<std::string> FieldServerPort::Figures() const {
  return auvmap::dds::LinkFigures(participant_, gossip_, comms_);
}

}  // namespace auvmap::fieldserver::dds
