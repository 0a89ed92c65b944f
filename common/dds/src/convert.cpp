#include "auvmap/dds/convert.hpp"

#include <algorithm>
#include <cmath>

#include "auvmap/common/format.hpp"

namespace auvmap::dds {

std::array<double, 6> PackCovariance(const Matrix3& c) {
  return {c(0, 0), c(0, 1), c(0, 2), c(1, 1), c(1, 2), c(2, 2)};
}

Matrix3 UnpackCovariance(const std::array<double, 6>& u) {
  Matrix3 c;
  c << u[0], u[1], u[2], u[1], u[3], u[4], u[2], u[4], u[5];
  return c;
}

::auvmap::Measurement ToIdl(const PointMeasurement& m) {
  ::auvmap::Measurement out;
  out.origin_id(m.origin);
  out.seq(m.seq);
  out.t_s(m.t_s);
  out.p_W({m.p_W.x(), m.p_W.y(), m.p_W.z()});
  out.p_cov(PackCovariance(m.p_cov));
  out.value(m.value);
  out.noise_variance(m.noise_variance);
  std::copy(m.signature.begin(), m.signature.end(), out.signature().begin());
  return out;
}

PointMeasurement FromIdl(const ::auvmap::Measurement& m) {
  PointMeasurement out;
  out.origin = m.origin_id();
  out.seq = m.seq();
  out.t_s = m.t_s();
  out.p_W = Vector3(m.p_W()[0], m.p_W()[1], m.p_W()[2]);
  out.p_cov = UnpackCovariance(m.p_cov());
  out.value = m.value();
  out.noise_variance = m.noise_variance();
  std::copy(m.signature().begin(), m.signature().end(), out.signature.begin());
  return out;
}

::auvmap::Digest MakeDigest(std::uint16_t agent, std::uint64_t step, std::uint64_t checksum,
                            const std::vector<OriginSeq>& progress) {
  ::auvmap::Digest d;
  d.agent_id(agent);
  d.step(step);
  d.map_checksum(checksum);
  for (const OriginSeq& p : progress) {
    if (d.progress().size() == 256) break;  // the IDL bound; the rest in the next digest's order
    ::auvmap::OriginProgress o;
    o.origin_id(p.origin);
    o.contiguous_seq(p.seq);
    o.highest_seq(std::max(p.seq, p.highest));
    d.progress().push_back(o);
  }
  return d;
}

Parsed<std::vector<OriginSeq>> FromIdl(const ::auvmap::Digest& d) {
  Parsed<std::vector<OriginSeq>> r;
  const std::string who = "digest[agent " + std::to_string(d.agent_id()) + "]";
  if (d.progress().size() > 256) {
    r.error = who + ".progress: " + std::to_string(d.progress().size()) + " entries: must be at most 256";
    return r;
  }
  std::vector<OriginSeq> out;
  for (const auto& p : d.progress()) {
    if (p.origin_id() == 0) {
      r.error = who + ".progress.origin_id = 0: must be >= 1";
      return r;
    }
    if (p.highest_seq() < p.contiguous_seq()) {
      r.error = who + ".progress[origin " + std::to_string(p.origin_id()) + "].highest_seq = " +
                std::to_string(p.highest_seq()) + ": must be >= contiguous_seq (" + std::to_string(p.contiguous_seq()) + ")";
      return r;
    }
    out.push_back({p.origin_id(), p.contiguous_seq(), p.highest_seq()});
  }
  r.value = out;
  return r;
}

::auvmap::RepairRequest MakeRequest(std::uint16_t requester, const RepairAsk& ask) {
  ::auvmap::RepairRequest q;
  q.requester_id(requester);
  q.request_id(ask.request_id);
  q.target_id(ask.target);
  for (const SeqSpan& s : ask.ranges) {
    if (q.ranges().size() == 64) break;
    ::auvmap::SeqRange r;
    r.origin_id(s.origin);
    r.first_seq(s.first);
    r.last_seq(s.last);
    q.ranges().push_back(r);
  }
  return q;
}

Parsed<std::vector<SeqSpan>> FromIdl(const ::auvmap::RepairRequest& q) {
  Parsed<std::vector<SeqSpan>> r;
  const std::string who = "repair_request[requester " + std::to_string(q.requester_id()) + ", id " +
                          std::to_string(q.request_id()) + "]";
  if (q.ranges().size() > 64) {
    r.error = who + ".ranges: " + std::to_string(q.ranges().size()) + " entries: must be at most 64";
    return r;
  }
  std::vector<SeqSpan> out;
  for (std::size_t i = 0; i < q.ranges().size(); ++i) {
    const auto& s = q.ranges()[i];
    if (s.first_seq() == 0 || s.last_seq() < s.first_seq()) {
      r.error = who + ".ranges[" + std::to_string(i) + "] = [" + std::to_string(s.first_seq()) + ", " +
                std::to_string(s.last_seq()) + "]: must satisfy 1 <= first <= last";
      return r;
    }
    out.push_back({s.origin_id(), s.first_seq(), s.last_seq()});
  }
  r.value = out;
  return r;
}

::auvmap::MeasurementBatch MakeBatch(std::uint16_t requester, std::uint16_t responder,
                                     const std::vector<PointMeasurement>& batch) {
  ::auvmap::MeasurementBatch b;
  b.requester_id(requester);
  b.responder_id(responder);
  for (const auto& m : batch) {
    if (b.measurements().size() == 256) break;
    b.measurements().push_back(ToIdl(m));
  }
  return b;
}

Parsed<std::vector<PointMeasurement>> FromIdl(const ::auvmap::MeasurementBatch& b) {
  Parsed<std::vector<PointMeasurement>> r;
  if (b.measurements().size() > 256) {
    r.error = "repair[responder " + std::to_string(b.responder_id()) + "].measurements: " +
              std::to_string(b.measurements().size()) + " entries: must be at most 256";
    return r;
  }
  std::vector<PointMeasurement> out;
  for (const auto& m : b.measurements()) out.push_back(FromIdl(m));
  r.value = out;
  return r;
}

::auvmap::PlannedPath MakePlan(std::uint16_t agent, std::uint64_t step, double t0, double ts,
                               const std::string& planner, const std::vector<Vector3>& path,
                               std::uint64_t measured_through) {
  ::auvmap::PlannedPath p;
  p.agent_id(agent);
  p.step(step);
  p.measured_through_seq(measured_through);
  p.t0_s(t0);
  p.ts_s(ts);
  p.planner(planner.substr(0, 16));
  for (std::size_t k = 0; k < path.size() && k < 128; ++k) {
    ::auvmap::Waypoint w;
    w.t_s(t0 + ts * static_cast<double>(k));
    w.p_W({path[k].x(), path[k].y(), path[k].z()});
    p.waypoints().push_back(w);
  }
  return p;
}

Parsed<PeerPlan> FromIdl(const ::auvmap::PlannedPath& p) {
  Parsed<PeerPlan> r;
  const std::string who = "plan[agent " + std::to_string(p.agent_id()) + "]";
  if (p.waypoints().size() > 128) {
    r.error = who + ".waypoints: " + std::to_string(p.waypoints().size()) + " entries: must be at most 128";
    return r;
  }
  if (!std::isfinite(p.t0_s()) || !std::isfinite(p.ts_s()) || p.ts_s() <= 0.0) {
    r.error = who + ".ts_s = " + internal::FormatNumber(p.ts_s()) + ": t0_s and ts_s must be finite, ts_s > 0";
    return r;
  }
  PeerPlan out;
  out.agent = p.agent_id();
  out.step = p.step();
  out.t0_s = p.t0_s();
  out.ts_s = p.ts_s();
  out.measured_through = p.measured_through_seq();
  for (std::size_t k = 0; k < p.waypoints().size(); ++k) {
    const auto& w = p.waypoints()[k].p_W();
    for (int a = 0; a < 3; ++a)
      if (!std::isfinite(w[static_cast<std::size_t>(a)]) || std::abs(w[static_cast<std::size_t>(a)]) > 1e5) {
        r.error = who + ".waypoints[" + std::to_string(k) + "].p_W[" + std::to_string(a) + "] = " +
                  internal::FormatNumber(w[static_cast<std::size_t>(a)]) + ": must be finite and within 100 km";
        return r;
      }
    out.path.push_back(Vector3(w[0], w[1], w[2]));
  }
  r.value = out;
  return r;
}

::auvmap::CommsLinks ToIdl(const LinkTable& t) {
  ::auvmap::CommsLinks l;
  l.step(t.step);
  l.t_s(t.t_s);
  l.bandwidth_bytes_s(t.bandwidth_bytes_s);
  for (const auto& [pair, share] : t.loss) {
    ::auvmap::LinkShare x;
    x.from_id(pair.first);
    x.to_id(pair.second);
    x.loss(static_cast<float>(share));
    l.links().push_back(x);
  }
  return l;
}

Parsed<LinkTable> FromIdl(const ::auvmap::CommsLinks& l) {
  Parsed<LinkTable> r;
  const std::string who = "links[step " + std::to_string(l.step()) + "]";
  if (!(std::isfinite(l.bandwidth_bytes_s()) && l.bandwidth_bytes_s() >= 0.0)) {
    r.error = who + ".bandwidth_bytes_s = " + std::to_string(l.bandwidth_bytes_s()) + ": must be finite and >= 0";
    return r;
  }
  LinkTable t;
  t.step = l.step();
  t.t_s = l.t_s();
  t.bandwidth_bytes_s = l.bandwidth_bytes_s();
  for (std::size_t i = 0; i < l.links().size(); ++i) {
    const auto& x = l.links()[i];
    if (!(x.loss() >= 0.0f && x.loss() <= 1.0f)) {
      r.error = who + ".links[" + std::to_string(i) + "].loss = " + std::to_string(x.loss()) + ": must be in [0, 1]";
      return r;
    }
    t.loss[{x.from_id(), x.to_id()}] = x.loss();
  }
  r.value = std::move(t);
  return r;
}

Parsed<mission::MissionWeights> FromIdl(const ::auvmap::MissionWeights& w) {
  Parsed<mission::MissionWeights> r;
  const std::string who = "weights[revision " + std::to_string(w.revision()) + "]";
  if (w.zones().size() > 16) {
    r.error = who + ".zones: " + std::to_string(w.zones().size()) + " entries: must be at most 16";
    return r;
  }
  mission::MissionWeights out;
  out.revision = w.revision();
  out.alpha_info = w.alpha_info();
  out.alpha_coll = w.alpha_coll();
  out.alpha_zone = w.alpha_zone();
  out.alpha_comms = w.alpha_comms();
  for (std::size_t i = 0; i < w.zones().size(); ++i) {
    const auto& z = w.zones()[i];
    if (z.polygon().size() > 32) {
      r.error = who + ".zones[" + std::to_string(i) + "].polygon: " + std::to_string(z.polygon().size()) +
                " vertices: must be at most 32";
      return r;
    }
    mission::Zone zone;
    zone.kind = z.kind() == ::auvmap::FORBIDDEN ? mission::Zone::Kind::kForbidden : mission::Zone::Kind::kHighInterest;
    zone.weight = z.weight();
    zone.depth_min_m = z.depth_min_m();
    zone.depth_max_m = z.depth_max_m();
    for (const auto& v : z.polygon()) zone.polygon.emplace_back(v.north_m(), v.east_m());
    out.zones.push_back(zone);
  }
  r.value = out;
  return r;
}

::auvmap::MissionWeights ToIdl(const mission::MissionWeights& w) {
  ::auvmap::MissionWeights out;
  out.revision(w.revision);
  out.alpha_info(w.alpha_info);
  out.alpha_coll(w.alpha_coll);
  out.alpha_zone(w.alpha_zone);
  out.alpha_comms(w.alpha_comms);
  for (const mission::Zone& z : w.zones) {
    ::auvmap::Zone iz;
    iz.kind(z.kind == mission::Zone::Kind::kForbidden ? ::auvmap::FORBIDDEN : ::auvmap::HIGH_INTEREST);
    iz.weight(z.weight);
    iz.depth_min_m(z.depth_min_m);
    iz.depth_max_m(z.depth_max_m);
    for (const auto& v : z.polygon) {
      ::auvmap::PointNE p;
      p.north_m(v.x());
      p.east_m(v.y());
      iz.polygon().push_back(p);
    }
    out.zones().push_back(iz);
  }
  return out;
}

::auvmap::ActuatorCommand MakeCommand(std::uint16_t vehicle, std::uint64_t step, const ActuatorState& c) {
  ::auvmap::ActuatorCommand a;
  a.vehicle_id(vehicle);
  a.step(step);
  a.rudder_rad(c.rudder_rad);
  a.stern_rad(c.stern_rad);
  a.rpm(c.rpm);
  return a;
}

}  // namespace auvmap::dds
