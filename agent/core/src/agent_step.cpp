#include "auvmap/agent/agent_step.hpp"

#include <algorithm>
#include <cmath>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/format.hpp"
#include "auvmap/common/percentile.hpp"

namespace auvmap::agent {
namespace {

using internal::FormatNumber;

void RequirePositive(double v, const char* option) {
  if (!(std::isfinite(v) && v > 0.0)) throw InputError(std::string(option) + " = " + FormatNumber(v) + ": must be > 0");
}

/// The first non-finite number of a navigation message, as "field = value".
std::optional<std::string> NonFinite(const NavMessage& n) {
  if (!std::isfinite(n.t_s)) return "t_s = " + FormatNumber(n.t_s);
  auto first_bad = [](const auto& v) -> std::optional<Eigen::Index> {
    for (Eigen::Index i = 0; i < v.size(); ++i)
      if (!std::isfinite(v(i))) return i;
    return std::nullopt;
  };
  if (auto i = first_bad(n.p_W)) return "p_W[" + std::to_string(*i) + "] = " + FormatNumber(n.p_W(*i));
  if (auto i = first_bad(n.p_cov.reshaped()))
    return "p_cov[" + std::to_string(*i % 3) + "][" + std::to_string(*i / 3) + "] = " + FormatNumber(n.p_cov.reshaped()(*i));
  if (auto i = first_bad(n.euler_rad)) return "euler_rad[" + std::to_string(*i) + "] = " + FormatNumber(n.euler_rad(*i));
  if (auto i = first_bad(n.nu_B)) return "nu_B[" + std::to_string(*i) + "] = " + FormatNumber(n.nu_B(*i));
  return std::nullopt;
}

}  // namespace

void AgentStepConfig::ValidateOrThrow() const {
  if (id < 1 || id >= kFieldServerId) throw InputError("--id = " + std::to_string(id) + ": must be in [1, 65534]");
  RequirePositive(lease_s, "--lease-s");
  RequirePositive(gone_s, "--gone-s");
  if (!(std::isfinite(linger_s) && linger_s >= 0.0))
    throw InputError("--linger-s = " + FormatNumber(linger_s) + ": must be >= 0");
  RequirePositive(status_period_s, "status_period_s");
  RequirePositive(command_repeat_s, "command_repeat_s");
  if (!std::isfinite(leave_at_s))
    throw InputError("--leave-at-s = " + FormatNumber(leave_at_s) + ": must be a mission time >= 0 (< 0: never)");
  guard.ValidateOrThrow();
  RequirePositive(lookahead_m, "lookahead_m");
}

void AgentStepConfig::ValidateOrThrow(const Scenario& s) const {
  ValidateOrThrow();
  const bool known = std::any_of(s.vehicles.begin(), s.vehicles.end(), [&](const VehicleConfig& v) { return v.id == id; });
  if (!known) throw InputError("--id = " + std::to_string(id) + ": not a vehicle of scenario " + s.name);
}

AgentStep::AgentStep(const Scenario& s, const FlowField& flow, AgentStepConfig config, std::unique_ptr<Planner> planner,
                     SignHook sign)
    : s_(s),
      c_((config.ValidateOrThrow(s), config)),
      id_(static_cast<std::uint16_t>(c_.id)),
      knowledge_(s, id_, flow),
      planner_(std::move(planner)),
      sign_(std::move(sign)),
      last_step_(static_cast<std::uint64_t>(std::llround(s.duration_s / s.time_step_s))) {
  AUVMAP_DEMAND(planner_ != nullptr);
  if (s.comms.enabled && s.comms.modem.enabled) acoustic_.emplace(s, id_);
  next_progress_s_ = c_.progress_every_s;  // the first line after one period
}

void AgentStep::Restore(const std::vector<PointMeasurement>& journal, std::uint64_t last_sample_seq) {
  knowledge_.Restore(journal);
  last_sample_seq_ = last_sample_seq;
}

StepActions AgentStep::Step(const Arrivals& in) {
  StepActions out;
  for (const auto& why : in.rejects) Reject(why, out);
  TakeClock(in.clock_steps);
  if (LeaveIfDue(out)) {
    out.finished = true;
    return out;
  }
  if (in.frontseat) frontseat_ = in.frontseat;
  const std::optional<NavMessage> before = nav_;
  TakeNavigation(in.navs, out);
  if (nav_ && (!before || nav_->step != before->step || nav_->t_s != before->t_s)) nav_seen_s_ = in.now_s;
  TakeWithdrawals(in.withdrawals, out);
  // One replay of the map for all the late measurements of this pass.
  knowledge_.Defer();
  TakeOwnSamples(in.samples, out);
  TakeFleetMeasurements(in, out);
  TakePeers(in, out);
  TakeAcoustic(in, out);
  TakeWeights(in.weights, out);
  knowledge_.Settle();
  // The map follows the clock; the command for step k needs nav of step k.
  if (clock_step_ >= 0) knowledge_.AdvanceTo(static_cast<std::uint64_t>(clock_step_));
  CommandIfDue(in.now_s, out);
  ModemIfDue(out);
  ProgressIfDue(out);
  if (in.now_s >= next_status_s_) {
    next_status_s_ = in.now_s + c_.status_period_s;
    out.status = Status(in.now_s);
  }
  // The mission's end: nothing waits for a plan any more.
  if (clock_step_ >= 0 && static_cast<std::uint64_t>(clock_step_) >= last_step_) TakeHeldBack(in.now_s, out);
  if (clock_step_ >= 0 && static_cast<std::uint64_t>(clock_step_) >= last_step_ && finished_at_s_ < 0) {
    finished_at_s_ = in.now_s;
    out.events.push_back({LogEvent::Level::kInfo, "mission end at step " + std::to_string(clock_step_) + ": gossiping " +
                                                      FormatNumber(c_.linger_s) + " s more"});
  }
  out.finished = finished_at_s_ >= 0 && in.now_s - finished_at_s_ >= c_.linger_s;
  return out;
}

void AgentStep::TakeClock(const std::vector<std::uint64_t>& steps) {
  for (std::uint64_t k : steps) clock_step_ = std::max(clock_step_, static_cast<long long>(k));
}

bool AgentStep::LeaveIfDue(StepActions& out) {
  if (c_.leave_at_s < 0.0 || clock_step_ < 0) return false;
  if (!left_mission_ && static_cast<double>(clock_step_) * s_.time_step_s > c_.leave_at_s) {
    left_mission_ = true;
    state_ = "left";
    out.events.push_back({LogEvent::Level::kInfo, "leaving the mission at step " + std::to_string(clock_step_) +
                                                      " (--leave-at-s " + FormatNumber(c_.leave_at_s) + ")"});
  }
  return left_mission_;
}

void AgentStep::TakeNavigation(const std::vector<NavMessage>& navs, StepActions& out) {
  for (const auto& n : navs) {
    if (n.vehicle_id != id_ || (nav_ && n.step < nav_->step)) continue;
    if (auto bad = NonFinite(n)) {
      Reject("nav[vehicle " + std::to_string(c_.id) + ", step " + std::to_string(n.step) + "]." + *bad +
                 ": must be finite",
             out);
      continue;
    }
    nav_ = n;
  }
}

void AgentStep::TakeOwnSamples(const std::vector<OwnSample>& samples, StepActions& out) {
  for (const auto& smp : samples) {
    if (smp.vehicle_id != id_ || smp.seq <= last_sample_seq_) continue;  // made into a measurement already
    if (c_.leave_at_s >= 0.0 && smp.t_s > c_.leave_at_s) continue;       // taken after the vehicle left
    last_sample_seq_ = smp.seq;
    PointMeasurement m;
    m.origin = id_;
    m.seq = knowledge_.next_seq();
    m.t_s = smp.t_s;
    m.p_W = smp.p_W;
    m.p_cov = smp.p_cov;
    m.value = smp.value;
    m.noise_variance = smp.noise_variance;
    // Checked before it takes a sequence number: own numbers have no gaps.
    if (auto why = CheckMeasurement(m)) {
      Reject("sample of vehicle " + std::to_string(c_.id) + ": " + *why, out);
      continue;
    }
    m = knowledge_.MakeOwn(m.t_s, m.p_W, m.p_cov, m.value, m.noise_variance);
    if (sign_) sign_(m);
    Accept(m, out);
    out.own.push_back({m, smp.seq});
    ++counters_.published;
  }
}

void AgentStep::TakeFleetMeasurements(const Arrivals& in, StepActions& out) {
  auto held_back = [&](const PointMeasurement& m) {
    if (m.origin == id_ || !std::isfinite(m.t_s) || !HeldBack(knowledge_.history().StepOf(m.t_s))) return false;
    held_back_.push_back(m);
    return true;
  };
  for (const auto& m : in.live) {
    if (acoustic_ && clock_step_ >= 0) acoustic_->HeardOnIp(m.origin, static_cast<double>(clock_step_) * s_.time_step_s);
    if (!held_back(m) && Accept(m, out)) out.journal.push_back({m});
  }
  for (const auto& batch : in.batches) {
    std::vector<PointMeasurement> fresh;
    for (const auto& m : batch)
      if (!held_back(m) && Accept(m, out)) fresh.push_back(m);
    if (!fresh.empty()) out.journal.push_back(std::move(fresh));
  }
}

bool AgentStep::HeldBack(std::uint64_t step) const {
  return Settling() && static_cast<long long>(step) > commanded_step_ &&
         (clock_step_ < 0 || static_cast<std::uint64_t>(clock_step_) < last_step_);
}

void AgentStep::TakeHeldBack(double now_s, StepActions& out) {
  if (held_back_.empty() && plans_ahead_.empty()) return;
  std::vector<PointMeasurement> fresh;
  auto split = [&](auto& pending, auto step_of, auto take) {
    auto keep = std::stable_partition(pending.begin(), pending.end(), [&](const auto& x) { return HeldBack(step_of(x)); });
    for (auto it = keep; it != pending.end(); ++it) take(*it);
    pending.erase(keep, pending.end());
  };
  knowledge_.Defer();
  split(held_back_, [&](const PointMeasurement& m) { return knowledge_.history().StepOf(m.t_s); },
        [&](const PointMeasurement& m) {
          if (Accept(m, out)) fresh.push_back(m);
        });
  knowledge_.Settle();
  if (!fresh.empty()) out.journal.push_back(std::move(fresh));
  split(plans_ahead_, [](const PeerPlanMessage& p) { return p.step; }, [&](const PeerPlanMessage& p) { TakePlan(p, now_s); });
}

void AgentStep::TakePlan(const PeerPlanMessage& p, double now_s) {
  const auto known = peers_.find(p.agent_id);
  if (known != peers_.end() && known->second.plan.step > p.step) return;  // an older one, late
  peers_[p.agent_id] = Peer{p, now_s, -1.0};
  silent_.erase(p.agent_id);
}

bool AgentStep::Settled(double now_s, StepActions& out) {
  const long long k = clock_step_;
  std::vector<std::uint16_t> missing;
  for (const VehicleConfig& v : s_.vehicles) {
    const auto peer_id = static_cast<std::uint16_t>(v.id);
    if (k <= 0 || peer_id == id_ || left_.count(peer_id) || silent_.count(peer_id)) continue;
    const auto p = peers_.find(peer_id);
    const bool planned = p != peers_.end() && static_cast<long long>(p->second.plan.step) + 1 >= k;
    if (!planned || knowledge_.log().Contiguous(peer_id) < p->second.plan.measured_through) missing.push_back(peer_id);
  }
  if (missing.empty()) {
    settling_since_s_ = -1.0;
    return true;
  }
  if (settling_since_s_ < 0.0) settling_since_s_ = now_s;
  if (now_s - settling_since_s_ <= c_.lease_s) return false;
  std::string who;
  for (std::uint16_t peer_id : missing) {
    silent_.insert(peer_id);
    who += (who.empty() ? "" : ", ") + std::to_string(peer_id);
  }
  out.events.push_back({LogEvent::Level::kWarn, "step " + std::to_string(k) + ": planning without vehicle " + who +
                                                    " (nothing of step " + std::to_string(k - 1) + " within " +
                                                    FormatNumber(c_.lease_s) + " s; awaited again from its next plan)"});
  settling_since_s_ = -1.0;
  return true;
}

void AgentStep::TakePeers(const Arrivals& in, StepActions& out) {
  for (const auto& p : in.plans) {
    if (p.agent_id == id_) continue;
    if (HeldBack(p.step))
      plans_ahead_.push_back(p);
    else
      TakePlan(p, in.now_s);
  }
  for (const auto& st : in.statuses) {
    if (st.agent_id == id_) continue;
    if (st.state.rfind("left", 0) == 0) {
      if (left_.insert(st.agent_id).second)
        out.events.push_back({LogEvent::Level::kInfo, "vehicle " + std::to_string(st.agent_id) + " left the mission"});
    } else {
      left_.erase(st.agent_id);
    }
  }
}

void AgentStep::TakeWithdrawals(const std::vector<WithdrawalList>& lists, StepActions& out) {
  for (const WithdrawalList& list : lists) {
    for (const std::string& line : ApplyWithdrawals(knowledge_, list)) out.events.push_back({LogEvent::Level::kWarn, line});
    out.withdrawals = list;
  }
}

void AgentStep::TakeWeights(const std::vector<WeightsMessage>& weights, StepActions& out) {
  for (const auto& w : weights) {
    if (w.revision <= weights_revision_) continue;
    std::optional<std::string> why = w.weights ? mission::CheckWeights(*w.weights) : w.error;
    if (!why) why = planner_->SetWeights(*w.weights);
    if (why) {
      Reject(*why, out);
      continue;
    }
    weights_revision_ = w.revision;
    out.events.push_back(
        {LogEvent::Level::kInfo,
         "weights revision " + std::to_string(w.revision) + " applied: alpha_info " + FormatNumber(w.weights->alpha_info) +
             ", alpha_coll " + FormatNumber(w.weights->alpha_coll) + ", alpha_zone " +
             FormatNumber(w.weights->alpha_zone) + ", " + std::to_string(w.weights->zones.size()) + " zones" +
             ", alpha_comms " + FormatNumber(w.weights->alpha_comms) +
             (planner_->kind() == PlannerKind::kLawnmower ? " (the lawnmower follows its lanes regardless)" : "")});
  }
}

void AgentStep::CommandIfDue(double now_s, StepActions& out) {
  const bool nav_of_step = nav_ && static_cast<long long>(nav_->step) == clock_step_;
  if (clock_step_ > commanded_step_ && nav_of_step && static_cast<std::uint64_t>(clock_step_) < last_step_) {
    if (Settling() && !Settled(now_s, out)) return;  // the fleet's step before is not all here yet
    PlanStep(now_s, out);
    TakeHeldBack(now_s, out);
  } else if (commanded_step_ == clock_step_ && commanded_step_ >= 0 && now_s - last_command_s_ > c_.command_repeat_s) {
    out.command = CommandAction{static_cast<std::uint64_t>(commanded_step_), applied_, true, setpoints_};
    last_command_s_ = now_s;
  }
  Guard(now_s, out);
}

void AgentStep::Guard(double now_s, StepActions& out) {
  // The simulator's vehicles (no frontseat, fin commands) are commanded
  // only on fresh navigation of the step: nothing to hold.
  if (!frontseat_ && c_.command_mode == CommandMode::kActuators) return;
  const std::optional<std::string> why = HoldReason(c_.guard, now_s, frontseat_, nav_seen_s_);
  if (why && !holding_)
    out.events.push_back({LogEvent::Level::kWarn, "commands stopped: " + *why});
  else if (!why && holding_)
    out.events.push_back({LogEvent::Level::kInfo, "commands resumed (was: " + *holding_ + ")"});
  holding_ = why;
  if (!why) return;
  if (out.command) ++counters_.held;
  out.command.reset();
  state_ = "holding: " + *why;
}

void AgentStep::PlanStep(double now_s, StepActions& out) {
  const auto step = static_cast<std::uint64_t>(clock_step_);
  PlanDecision d = planner_->Decide(BuildRequest(now_s), knowledge_.map());
  for (auto& e : d.events) out.events.push_back({LogEvent::Level::kInfo, e});
  if (d.solved) {
    last_solve_ms_ = d.solve_ms;
    solve_ms_.push_back(d.solve_ms);
  }
  if (d.fallback) {
    ++counters_.fallbacks;
    out.events.push_back({LogEvent::Level::kWarn, "step " + std::to_string(step) + ": planner " + d.status});
  }
  applied_ = d.command;
  if (c_.command_mode == CommandMode::kSetpoints) {
    std::vector<std::string> clamped;
    // The planner's own setpoints where it plans them, else along its path.
    setpoints_ = d.setpoints ? ClampSetpoints(*d.setpoints, c_.limits, &clamped)
                             : SetpointsAlongPath(nav_->p_W, nav_->euler_rad[2], d.path, c_.lookahead_m,
                                                  s_.planner.cruise_speed_m_s, c_.limits, &clamped);
    if (!clamped.empty() && counters_.clamped++ == 0)
      out.events.push_back({LogEvent::Level::kWarn, "step " + std::to_string(step) + ": setpoints held within the "
                                                    "vehicle's limits: " + clamped.front() + " (counted from now on)"});
  }
  out.command = CommandAction{step, d.command, false, setpoints_};
  last_command_s_ = now_s;
  commanded_step_ = clock_step_;
  state_ = d.state;
  const double ts = s_.planner.sample_time_s;
  out.plan = PlanAction{step, nav_->t_s + ts, ts, d.path, planner_->kind(), std::move(d), knowledge_.next_seq() - 1};
}

PlanRequest AgentStep::BuildRequest(double now_s) const {
  PlanRequest r;
  r.step = nav_->step;
  r.t_s = nav_->t_s;
  r.p_W = nav_->p_W;
  r.p_cov = nav_->p_cov;
  r.euler = nav_->euler_rad;
  r.nu_B = nav_->nu_B;
  r.last_command = applied_;
  r.gone.assign(left_.begin(), left_.end());
  for (const auto& [peer_id, peer] : peers_) {
    if (Live(peer_id, peer, now_s) || nav_->t_s <= peer.acoustic_until_s)  // a lapsed peer no longer counts
      r.live_peers.push_back(PeerPath{peer_id, peer.plan.t0_s, peer.plan.ts_s, peer.plan.path});
    // In lockstep by mission time since its plan's step, else by wall time.
    const double silent_for = Settling() ? (static_cast<double>(r.step) - static_cast<double>(peer.plan.step) - 1.0) *
                                               s_.time_step_s
                                         : now_s - peer.seen_s;
    if (silent_for > c_.gone_s && !left_.count(peer_id)) r.gone.push_back(peer_id);
  }
  std::sort(r.gone.begin(), r.gone.end());
  return r;
}

void AgentStep::StopRequested() {
  if (finished_at_s_ < 0) state_ = "left";  // before the mission's end: the others take over
}

StatusReport AgentStep::Status(double now_s) const {
  StatusReport st;
  st.agent_id = id_;
  st.step = knowledge_.history().step();
  st.t_s = knowledge_.history().t();
  st.measurements_own = knowledge_.counters().own;
  st.measurements_peer = knowledge_.counters().peer;
  st.rejected = counters_.rejected;
  st.last_solve_ms = last_solve_ms_;
  st.solves = solve_ms_.size();
  if (!solve_ms_.empty()) {
    st.solve_ms_median = Percentile(solve_ms_, 0.5);
    st.solve_ms_p99 = Percentile(solve_ms_, 0.99);
    st.solve_ms_max = *std::max_element(solve_ms_.begin(), solve_ms_.end());
  }
  st.state = (state_ + ", " + std::to_string(LivePeers(now_s)) + " peers live").substr(0, 64);
  return st;
}

bool AgentStep::NavDue() const {
  return clock_step_ > commanded_step_ && (!nav_ || static_cast<long long>(nav_->step) < clock_step_);
}

void AgentStep::Reject(const std::string& why, StepActions& out) {
  ++counters_.rejected;
  out.rejects.push_back(why);
}

bool AgentStep::Accept(const PointMeasurement& m, StepActions& out) {
  const AcceptResult r = knowledge_.Accept(m);
  if (r.kind == Accepted::kRejected || r.kind == Accepted::kConflict) Reject(r.message, out);
  if (r.kind == Accepted::kUpgraded && acoustic_ && r.replaced)
    if (auto why = acoustic_->CheckBound(*r.replaced, m)) Reject(*why, out);
  return Durable(r, m);
}

void AgentStep::SetBatchSigning(acoustic::BatchSigner signer, acoustic::BatchVerifier verifier) {
  if (!acoustic_) return;
  acoustic_->link().SetSigner(std::move(signer));
  acoustic_->link().SetVerifier(std::move(verifier));
}

void AgentStep::TakeAcoustic(const Arrivals& in, StepActions& out) {
  if (!acoustic_) return;
  for (const ModemHeard& heard : in.acoustic) {
    acoustic::LinkArrivals a = acoustic_->Receive(heard);
    for (const std::string& why : a.rejects) Reject(why, out);
    for (const PointMeasurement& m : a.measurements) Accept(m, out);  // quantised: not journaled
    for (auto& [sender, plan] : a.plans) {
      if (sender == id_ || sender == kFieldServerId) continue;
      const auto known = peers_.find(sender);
      if (known != peers_.end() && known->second.plan.t0_s >= plan.t0_s) continue;  // a newer one came by IP
      const double until = plan.t0_s + plan.spacing_s * static_cast<double>(plan.waypoints_W.size() - 1);
      peers_[sender] = Peer{PeerPlanMessage{sender, 0, plan.t0_s, plan.spacing_s, plan.waypoints_W}, in.now_s, until};
    }
  }
}

void AgentStep::ProgressIfDue(StepActions& out) {
  if (c_.progress_every_s <= 0.0 || clock_step_ <= 0) return;
  const double t = static_cast<double>(clock_step_) * s_.time_step_s;
  if (t < next_progress_s_) return;
  next_progress_s_ = (std::floor(t / c_.progress_every_s) + 1.0) * c_.progress_every_s;
  const FieldMap& map = knowledge_.map();
  const double r = s_.sensor.noise_variance;
  const double share = map.RegionInformation(r) / (static_cast<double>(map.WaterCells()) / r);
  const KnowledgeCounters& k = knowledge_.counters();
  out.events.push_back({LogEvent::Level::kInfo,
                        "progress at t = " + FormatNumber(t) + " s: information share " + FormatNumber(share) + ", held " +
                            std::to_string(knowledge_.log().size()) + " measurements (own " + std::to_string(k.own) +
                            ", peers " + std::to_string(k.peer) + ", quantised " +
                            std::to_string(knowledge_.log().quantised()) + ")"});
}

void AgentStep::ModemIfDue(StepActions& out) {
  if (!acoustic_ || clock_step_ < 0 || left_mission_) return;
  if (out.plan) acoustic_->SetPlan(out.plan->t0_s, out.plan->ts_s, out.plan->path);
  const double dt = s_.time_step_s;
  out.modem = acoustic_->SendIfDue(static_cast<double>(clock_step_) * dt, dt, knowledge_.log());
}

bool AgentStep::Live(std::uint16_t peer_id, const Peer& peer, double now_s) const {
  if (!Settling()) return now_s - peer.seen_s <= c_.lease_s;
  return !silent_.count(peer_id) && static_cast<long long>(peer.plan.step) + 1 >= clock_step_;
}

int AgentStep::LivePeers(double now_s) const {
  int live = 0;
  for (const auto& [peer_id, peer] : peers_) live += Live(peer_id, peer, now_s) ? 1 : 0;
  return live;
}

}  // namespace auvmap::agent
