#include "auvmap/simulator/frontseat.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "auvmap/backseat/huxley.hpp"
#include "auvmap/common/demand.hpp"
#include "auvmap/common/format.hpp"

namespace auvmap::simulator {
namespace hx = backseat::huxley;
namespace {

bool ParseSeconds(const std::string& text, double& out) {
  if (text.empty()) return false;
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(out) && out >= 0.0;
}

bool Timed(FrontseatFault::Kind k) { return k == FrontseatFault::Kind::kRefuse || k == FrontseatFault::Kind::kTakeBack; }

}  // namespace

const char* ToString(FrontseatFault::Kind k) {
  switch (k) {
    case FrontseatFault::Kind::kRefuse: return "refuse";
    case FrontseatFault::Kind::kTakeBack: return "takeback";
    case FrontseatFault::Kind::kDrop: return "drop";
    case FrontseatFault::Kind::kMalformed: return "malformed";
    case FrontseatFault::Kind::kStale: return "stale";
  }
  return "?";
}

std::vector<FrontseatFault> ParseFrontseatFaults(const std::string& spec, const std::string& where) {
  std::vector<FrontseatFault> out;
  std::size_t start = 0;
  while (start <= spec.size() && !spec.empty()) {
    const std::size_t comma = spec.find(',', start);
    const std::string entry = spec.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    auto fail = [&](const std::string& rule) { throw InputError(where + " = " + entry + ": " + rule); };
    const std::size_t at = entry.find('@');
    if (at == std::string::npos) fail("must be KIND@T or KIND@T+DURATION");
    const std::string kind = entry.substr(0, at), when = entry.substr(at + 1);
    FrontseatFault f;
    bool known = false;
    for (auto k : {FrontseatFault::Kind::kRefuse, FrontseatFault::Kind::kTakeBack, FrontseatFault::Kind::kDrop,
                   FrontseatFault::Kind::kMalformed, FrontseatFault::Kind::kStale})
      if (kind == ToString(k)) {
        f.kind = k;
        known = true;
      }
    if (!known) fail("the kind must be refuse, takeback, drop, malformed or stale");
    const std::size_t plus = when.find('+');
    if (!ParseSeconds(when.substr(0, plus), f.at_s)) fail("the time must be seconds >= 0 of the mission");
    if (Timed(f.kind)) {
      if (plus == std::string::npos || !ParseSeconds(when.substr(plus + 1), f.for_s) || f.for_s <= 0.0)
        fail(std::string(ToString(f.kind)) + " needs a duration: " + ToString(f.kind) + "@T+SECONDS, SECONDS > 0");
    } else if (plus != std::string::npos) {
      fail(std::string(ToString(f.kind)) + " takes no duration");
    }
    out.push_back(f);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

FrontseatEmulator::FrontseatEmulator(int vehicle_id, const LocalFrame& frame, const AutopilotParams& limits,
                                     const Setpoints& launch, FrontseatConfig config)
    : id_(vehicle_id), frame_(frame), limits_(limits), c_(std::move(config)), setpoints_(launch),
      fired_(c_.faults.size(), false) {}

void FrontseatEmulator::Connected(double t_s) {
  connected_ = true;
  log_.push_back("vehicle " + std::to_string(id_) + ": backseat connected at t = " + internal::FormatNumber(t_s) + " s");
}

void FrontseatEmulator::Disconnected(double t_s) {
  if (!connected_) return;
  connected_ = false;
  pending_.clear();
  log_.push_back("vehicle " + std::to_string(id_) + ": backseat link closed at t = " + internal::FormatNumber(t_s) +
                 " s");
}

bool FrontseatEmulator::FaultHolds(FrontseatFault::Kind kind, double t_s) const {
  for (const FrontseatFault& f : c_.faults)
    if (f.kind == kind && t_s + 1e-9 >= f.at_s && t_s < f.at_s + f.for_s - 1e-9) return true;
  return false;
}

void FrontseatEmulator::Receive(std::string_view line, double t_s) {
  ++counters_.received;
  const backseat::ParsedSentence p = backseat::ParseSentence(line);
  if (!p.value) {
    ++counters_.malformed;
    log_.push_back("vehicle " + std::to_string(id_) + ": " + p.error);
    return;
  }
  const backseat::Sentence& s = *p.value;
  if (s.address() == "BPSTS") {
    if (hx::ParseSts(s).value) {
      ++counters_.heartbeats;
      last_heartbeat_s_ = t_s;
    } else {
      ++counters_.malformed;
    }
  } else if (s.address() == "BPLOG") {
    hx::Ack a;
    a.time_s = t_s;
    a.acknowledged = "BPLOG";
    a.command_time_s = t_s;
    a.status = hx::ParseLog(s).value ? hx::Ack::Status::kProcessed : hx::Ack::Status::kInvalid;
    pending_.push_back(hx::Format(a));
  } else if (s.address() == "BPRMB") {
    TakeSetpoints(std::string(line), t_s);
  }
  // Other sentences of the interface are not played here: ignored.
}

void FrontseatEmulator::TakeSetpoints(const std::string& line, double t_s) {
  const auto p = backseat::ParseSentence(line);
  const auto r = hx::ParseRmb(*p.value);
  hx::Ack a;
  a.time_s = t_s;
  a.acknowledged = "BPRMB";
  a.command_time_s = r.value ? r.value->time_s : t_s;
  if (!r.value) {
    ++counters_.malformed;
    a.status = hx::Ack::Status::kInvalid;
    a.description = r.error;
    log_.push_back("vehicle " + std::to_string(id_) + ": " + r.error);
  } else if (!r.value->HeadingDepthSpeed()) {
    ++counters_.setpoints_refused;
    a.status = hx::Ack::Status::kInvalid;
    a.description = "only heading-depth-speed setpoints are taken";
  } else if (!control_) {
    ++counters_.setpoints_refused;
    a.status = hx::Ack::Status::kNotProcessed;
    a.description = "the backseat does not have control";
  } else {
    std::vector<std::string> clamped;
    setpoints_ = ClampSetpoints(Setpoints{r.value->heading_rad, r.value->vertical, r.value->speed}, limits_, &clamped);
    ++counters_.setpoints_taken;
    if (!clamped.empty()) ++counters_.clamped;
    a.status = hx::Ack::Status::kProcessed;
    for (const auto& c : clamped) a.description += (a.description.empty() ? "" : "; ") + c;
  }
  pending_.push_back(hx::Format(a));
}

void FrontseatEmulator::UpdateControl(double t_s, std::vector<std::string>& out) {
  const bool heard = t_s - last_heartbeat_s_ <= c_.heartbeat_timeout_s;
  const bool refused = FaultHolds(FrontseatFault::Kind::kRefuse, t_s);
  const bool taken = FaultHolds(FrontseatFault::Kind::kTakeBack, t_s);
  const bool control = connected_ && heard && !refused && !taken;
  const bool changed = control != control_;
  if (changed) {
    std::string why = control ? "handed to the backseat"
                      : taken ? "taken back (abort fault)"
                      : refused ? "refused (refuse fault)"
                      : !connected_ ? "held: no backseat link"
                                    : "taken back: no heartbeat for " + internal::FormatNumber(c_.heartbeat_timeout_s) + " s";
    log_.push_back("vehicle " + std::to_string(id_) + ": control " + why + " at t = " + internal::FormatNumber(t_s) +
                   " s");
  }
  control_ = control;
  if (changed || t_s + 1e-9 >= next_status_s_) {
    out.push_back(hx::Format(hx::Ctl{t_s, control_}));
    out.push_back(hx::Format(hx::Mis{t_s, "auvmap survey", control_ ? "Running, payload control" : "Running"}));
    next_status_s_ = t_s + c_.status_period_s;
  }
}

std::vector<std::string> FrontseatEmulator::Step(double t_s, const NavFix& nav, const VehicleState& truth,
                                                 const std::vector<SampleRecord>& samples) {
  std::vector<std::string> out;
  if (!connected_) {
    UpdateControl(t_s, out);
    return {};
  }
  out.swap(pending_);
  UpdateControl(t_s, out);
  const auto [lat, lon] = frame_.ToGeodetic(nav.p_W);
  hx::Nvg n;
  n.time_s = n.computed_s = t_s;
  n.lat_deg = lat;
  n.lon_deg = lon;
  n.position_quality = nav.at_surface ? 1 : 0;
  n.depth_m = std::max(nav.p_W.z(), -10.0);
  n.heading_rad = truth.eta[5];
  n.roll_rad = truth.eta[3];
  n.pitch_rad = truth.eta[4];
  const std::string nvg = hx::Format(n);
  out.push_back(nvg);
  const Vector3 v_W = RotationZyx(truth.eta[3], truth.eta[4], truth.eta[5]) * truth.nu.head<3>();
  out.push_back(hx::Format(hx::Nvr{t_s, v_W.x(), v_W.y(), v_W.z(), truth.nu[4], truth.nu[3], truth.nu[5]}));
  for (const SampleRecord& s : samples) {
    hx::Ctd c;
    c.time_s = t_s;
    c.sample_s = s.t_s;
    c.temperature_c = s.value;
    c.conductivity_s_m = 2.9 + 0.093 * s.value;  // sea water of 35 PSU, roughly
    c.pressure_pa = 10050.0 * std::max(s.nav.p_W.z(), 0.0);
    out.push_back(hx::Format(c));
  }
  FaultLines(t_s, nvg, out);
  counters_.sent += out.size();
  return out;
}

void FrontseatEmulator::FaultLines(double t_s, const std::string& nvg, std::vector<std::string>& out) {
  for (std::size_t i = 0; i < c_.faults.size(); ++i) {
    const FrontseatFault& f = c_.faults[i];
    if (fired_[i] || Timed(f.kind) || t_s + 1e-9 < f.at_s) continue;
    fired_[i] = true;
    log_.push_back("vehicle " + std::to_string(id_) + ": fault " + ToString(f.kind) + " at t = " +
                   internal::FormatNumber(t_s) + " s");
    if (f.kind == FrontseatFault::Kind::kDrop) {
      drop_due_ = true;
    } else if (f.kind == FrontseatFault::Kind::kMalformed) {
      std::string bad = nvg;
      bad[bad.size() - 1] = bad[bad.size() - 1] == '0' ? '1' : '0';  // a wrong checksum
      out.push_back(bad);
      auto p = backseat::ParseSentence(nvg);
      p.value->fields[8] = "400.000";  // heading
      out.push_back(backseat::FormatSentence("BFNVG", p.value->fields));
    } else if (f.kind == FrontseatFault::Kind::kStale) {
      auto p = backseat::ParseSentence(nvg);
      const std::string old = backseat::FormatTimeOfDay(std::max(t_s - 5.0, 0.0));
      p.value->fields[0] = p.value->fields[11] = old;
      out.push_back(backseat::FormatSentence("BFNVG", p.value->fields));
    }
  }
}

bool FrontseatEmulator::TakeDrop() {
  const bool due = drop_due_;
  drop_due_ = false;
  return due;
}

std::vector<std::string> FrontseatEmulator::TakeLog() {
  std::vector<std::string> out;
  out.swap(log_);
  return out;
}

}  // namespace auvmap::simulator
