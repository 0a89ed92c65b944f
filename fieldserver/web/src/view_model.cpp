#include "auvmap/fieldserver/view_model.hpp"

#include <algorithm>
#include <cmath>

#include "auvmap/common/format.hpp"

namespace auvmap::fieldserver {

using nlohmann::json;

namespace {

json Point(const Vector3& p) { return json::array({p.x(), p.y(), p.z()}); }

// At most max_points rows of a series, evenly thinned, the last one kept.
template <typename Field>
json Curve(const std::vector<MapMetrics>& rows, Field MapMetrics::*field, std::size_t max_points) {
  std::vector<std::pair<double, double>> all;
  for (const auto& r : rows)
    if (const std::optional<double> v = r.*field) all.emplace_back(r.t_s, *v);
  json out = json::array();
  if (all.empty()) return out;
  const std::size_t stride = std::max<std::size_t>(1, (all.size() + max_points - 1) / std::max<std::size_t>(1, max_points));
  for (std::size_t i = 0; i < all.size(); i += stride) out.push_back({all[i].first, all[i].second});
  if ((all.size() - 1) % stride != 0) out.push_back({all.back().first, all.back().second});
  return out;
}

}  // namespace

MapLayers CopyLayers(const FieldMap& map, std::uint64_t step, double t_s, const std::vector<float>* truth,
                     const std::vector<float>& flow_north, const std::vector<float>& flow_east, std::uint64_t version) {
  const Grid3& g = map.grid();
  MapLayers l;
  l.version = version;
  l.step = step;
  l.t_s = t_s;
  l.nx = g.nx();
  l.ny = g.ny();
  l.nz = g.nz();
  const std::size_t n = g.size();
  l.estimate.resize(n);
  l.variance.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    l.estimate[i] = static_cast<float>(map.Estimate(i));
    l.variance[i] = static_cast<float>(map.Variance(i));
  }
  l.flow_north = flow_north;
  l.flow_east = flow_east;
  if (truth && truth->size() == n) l.truth = *truth;
  return l;
}

SliceResult Slice(const MapLayers& l, const std::string& name, int k) {
  SliceResult r;
  if (k < 0 || k >= l.nz) {
    r.error = "k = " + std::to_string(k) + ": must be a depth layer in [0, " + std::to_string(l.nz) + ")";
    return r;
  }
  std::vector<const std::vector<float>*> sources;
  if (name == "estimate") {
    sources = {&l.estimate};
  } else if (name == "variance") {
    sources = {&l.variance};
  } else if (name == "truth") {
    if (l.truth.empty()) {
      r.error = "name = truth: no truth has come (simulation only, with truth snapshots on)";
      r.missing = true;
      return r;
    }
    sources = {&l.truth};
  } else if (name == "flow") {
    sources = {&l.flow_north, &l.flow_east};
  } else {
    r.error = "name = " + name + ": must be estimate, variance, truth or flow";
    return r;
  }
  // Grid3's linear order has i fastest, then j, then k: a depth layer is
  // one contiguous block of nx * ny cells.
  const std::size_t layer = static_cast<std::size_t>(l.nx) * static_cast<std::size_t>(l.ny);
  const std::size_t first = layer * static_cast<std::size_t>(k);
  for (const auto* src : sources)
    r.values.insert(r.values.end(), src->begin() + static_cast<std::ptrdiff_t>(first),
                    src->begin() + static_cast<std::ptrdiff_t>(first + layer));
  return r;
}

namespace {
// [latitude, longitude] in degrees (WGS84) of a local position.
json LatLon(const LocalFrame& frame, const Vector3& p) {
  const auto [lat, lon] = frame.ToGeodetic(p);
  return json::array({lat, lon});
}
}  // namespace

ViewModel::ViewModel(const Scenario& s, double r_ref, std::size_t trail) : trail_(trail) {
  json ids = json::array();
  for (const auto& v : s.vehicles) {
    vehicles_[static_cast<std::uint16_t>(v.id)];
    ids.push_back(v.id);
  }
  config_ = {{"scenario", s.name},
             {"description", s.description},
             {"duration_s", s.duration_s},
             {"time_step_s", s.time_step_s},
             {"units", s.field.units},
             {"r_ref", r_ref},
             {"vehicles", ids},
             {"grid",
              {{"cells", {s.grid.cells[0], s.grid.cells[1], s.grid.cells[2]}},
               {"spacing_m", Point(s.grid.spacing_m)},
               {"origin_m", Point(s.grid.origin_m)}}},
             {"limits", {{"zones", 16}, {"vertices", 32}}},
             {"geodetic_origin", s.geodetic_origin ? json{{"lat_deg", s.geodetic_origin->lat_deg},
                                                          {"lon_deg", s.geodetic_origin->lon_deg}}
                                                    : json(nullptr)}};
  if (s.geodetic_origin) frame_ = std::make_shared<const LocalFrame>(*s.geodetic_origin);
}

void ViewModel::OnMeasurement(const PointMeasurement& m, double wall_s) {
  auto it = vehicles_.find(m.origin);
  if (it == vehicles_.end()) return;  // not a vehicle of the fleet (the field server's own)
  Vehicle& v = it->second;
  v.heard_wall = std::max(v.heard_wall, wall_s);
  // Repairs bring old measurements late: only a newer one moves the vehicle.
  if (v.has_position && m.seq <= v.last_seq) return;
  v.has_position = true;
  v.p = m.p_W;
  v.t_s = m.t_s;
  v.last_seq = m.seq;
  v.trail.push_back(m.p_W);
  while (v.trail.size() > trail_) v.trail.pop_front();
}

void ViewModel::OnPlan(const PlanRow& plan, double wall_s) {
  auto it = vehicles_.find(plan.agent);
  if (it == vehicles_.end()) return;
  if (!it->second.plan || plan.step >= it->second.plan->step) it->second.plan = plan;
  it->second.heard_wall = std::max(it->second.heard_wall, wall_s);
}

void ViewModel::OnStatus(const AgentRow& status, double wall_s) {
  auto it = vehicles_.find(status.agent);
  if (it == vehicles_.end()) return;
  it->second.status = status;
  it->second.heard_wall = std::max(it->second.heard_wall, wall_s);
}

json ViewModel::Frame(std::uint64_t seq, double wall_s, const Counts& c, const std::vector<MapMetrics>& series,
                      const mission::MissionWeights& weights, std::size_t max_points) const {
  json vehicles = json::array();
  for (const auto& [id, v] : vehicles_) {
    json trail = json::array();
    for (const auto& p : v.trail) trail.push_back(Point(p));
    json plan = json::array();
    if (v.plan)
      for (const auto& p : v.plan->path) plan.push_back(Point(p));
    json item = {{"id", id},
                 {"position", v.has_position ? Point(v.p) : json(nullptr)},
                 {"lat_lon", v.has_position && frame_ ? LatLon(*frame_, v.p) : json(nullptr)},
                 {"position_t_s", v.t_s},
                 {"trail", trail},
                 {"plan", plan},
                 {"plan_step", v.plan ? json(v.plan->step) : json(nullptr)},
                 {"planner", v.plan ? json(v.plan->planner) : json(nullptr)},
                 {"last_seen_s", v.heard_wall >= 0.0 ? json(wall_s - v.heard_wall) : json(nullptr)}};
    if (v.status) {
      item["step"] = v.status->step;
      item["own"] = v.status->own;
      item["peer"] = v.status->peer;
      item["rejected"] = v.status->rejected;
      item["state"] = v.status->state;
      item["solve_ms_median"] = v.status->solve_ms_median;
    }
    vehicles.push_back(item);
  }
  double share = 0.0;
  if (!series.empty()) share = series.back().information_share;
  return {{"seq", seq},
          {"step", c.step},
          {"clock_step", c.clock_step},
          {"t_s", c.t_s},
          {"measurements", c.measurements},
          {"rejected", c.rejected},
          {"layers_version", c.layers_version},
          {"information_share", share},
          {"curves",
           {{"information_share", Curve(series, &MapMetrics::information_share, max_points)},
            {"rmse", Curve(series, &MapMetrics::rmse, max_points)}}},
          {"weights", WeightsToJson(weights)},
          {"vehicles", vehicles}};
}

json WeightsToJson(const mission::MissionWeights& w) {
  json zones = json::array();
  for (const auto& z : w.zones) {
    json poly = json::array();
    for (const auto& p : z.polygon) poly.push_back({p.x(), p.y()});
    zones.push_back({{"kind", z.kind == mission::Zone::Kind::kForbidden ? "forbidden" : "high_interest"},
                     {"weight", z.weight},
                     {"depth_min_m", z.depth_min_m},
                     {"depth_max_m", z.depth_max_m},
                     {"polygon", poly}});
  }
  return {{"revision", w.revision},
          {"alpha_info", w.alpha_info},
          {"alpha_coll", w.alpha_coll},
          {"alpha_zone", w.alpha_zone},
          {"alpha_comms", w.alpha_comms},
          {"zones", zones}};
}

namespace {

// A finite number at body[key] (absent: fallback), or the problem.
std::optional<std::string> NumberAt(const json& body, const std::string& where, const char* key, double fallback,
                                    double& out) {
  if (!body.contains(key)) {
    out = fallback;
    return std::nullopt;
  }
  const json& v = body.at(key);
  if (!v.is_number()) return where + "." + key + " = " + v.dump() + ": must be a number";
  out = v.get<double>();
  return std::nullopt;
}

}  // namespace

WeightsParse WeightsFromJson(const json& body, const mission::MissionWeights& current) {
  WeightsParse r;
  const std::string who = "weights";
  if (!body.is_object()) {
    r.error = who + ": must be a JSON object (alpha_info, alpha_coll, alpha_zone, alpha_comms, zones)";
    return r;
  }
  for (const auto& [key, value] : body.items())
    if (key != "alpha_info" && key != "alpha_coll" && key != "alpha_zone" && key != "alpha_comms" &&
        key != "zones" && key != "revision") {
      r.error = who + "." + key + ": not a field (alpha_info, alpha_coll, alpha_zone, alpha_comms, zones)";
      return r;
    }
  mission::MissionWeights w = current;
  w.revision = current.revision + 1;
  if (auto e = NumberAt(body, who, "alpha_info", current.alpha_info, w.alpha_info)) return {std::nullopt, *e};
  if (auto e = NumberAt(body, who, "alpha_coll", current.alpha_coll, w.alpha_coll)) return {std::nullopt, *e};
  if (auto e = NumberAt(body, who, "alpha_zone", current.alpha_zone, w.alpha_zone)) return {std::nullopt, *e};
  if (auto e = NumberAt(body, who, "alpha_comms", current.alpha_comms, w.alpha_comms)) return {std::nullopt, *e};
  if (body.contains("zones")) {
    const json& zs = body.at("zones");
    if (!zs.is_array()) return {std::nullopt, who + ".zones = " + zs.dump() + ": must be a list"};
    w.zones.clear();
    for (std::size_t i = 0; i < zs.size(); ++i) {
      const json& zj = zs[i];
      const std::string zw = who + ".zones[" + std::to_string(i) + "]";
      if (!zj.is_object()) return {std::nullopt, zw + ": must be an object (kind, weight, polygon)"};
      mission::Zone z;
      const json kind = zj.value("kind", json("high_interest"));
      if (kind == "high_interest") {
        z.kind = mission::Zone::Kind::kHighInterest;
      } else if (kind == "forbidden") {
        z.kind = mission::Zone::Kind::kForbidden;
      } else {
        return {std::nullopt, zw + ".kind = " + kind.dump() + ": must be high_interest or forbidden"};
      }
      if (auto e = NumberAt(zj, zw, "weight", 1.0, z.weight)) return {std::nullopt, *e};
      if (auto e = NumberAt(zj, zw, "depth_min_m", 0.0, z.depth_min_m)) return {std::nullopt, *e};
      if (auto e = NumberAt(zj, zw, "depth_max_m", 1e4, z.depth_max_m)) return {std::nullopt, *e};
      const json poly = zj.value("polygon", json::array());
      if (!poly.is_array()) return {std::nullopt, zw + ".polygon = " + poly.dump() + ": must be a list of [north, east]"};
      for (std::size_t k = 0; k < poly.size(); ++k) {
        const json& p = poly[k];
        if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
          return {std::nullopt, zw + ".polygon[" + std::to_string(k) + "] = " + p.dump() + ": must be [north, east] in m"};
        z.polygon.emplace_back(p[0].get<double>(), p[1].get<double>());
      }
      w.zones.push_back(std::move(z));
      if (w.zones.size() > 16) break;  // CheckWeights names the count
    }
  }
  if (auto why = mission::CheckWeights(w)) return {std::nullopt, *why};
  r.weights = std::move(w);
  return r;
}

}  // namespace auvmap::fieldserver
