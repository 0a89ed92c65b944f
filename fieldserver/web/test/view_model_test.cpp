// The live view's model: layers cut by hand-checked index, trails and
// positions from measurements, frames, and the operator's weights parsed
// with errors that name the field, the value and the rule.
#include <gtest/gtest.h>

#include "auvmap/fieldserver/view_model.hpp"

namespace auvmap::fieldserver {
namespace {

using nlohmann::json;

Scenario TwoVehicles() {
  Scenario s = ParseScenario(R"(
name: view
duration_s: 100
grid: {cells: [4, 3, 2], spacing_m: [2, 1, 5], origin_m: [10, 20, 0]}
flow: {kind: uniform, velocity_m_s: [0.5, -0.25, 0]}
vehicles:
  - {id: 4, start_m: [12, 21, 2]}
  - {id: 7, start_m: [14, 22, 2]}
)");
  return s;
}

TEST(ViewModel, SliceOfADepthLayerHasNorthFastestAndTheFlowComponents) {
  const Scenario s = TwoVehicles();
  const Grid3 g = s.grid.ToGrid();
  FieldMap map(g, s.map);
  for (std::size_t c = 0; c < g.size(); ++c) map.SetCell(c, static_cast<double>(c), 1.0 + static_cast<double>(c));
  const std::vector<float> north(g.size(), 0.5f), east(g.size(), -0.25f);  // a uniform flow
  const MapLayers l = CopyLayers(map, 3, 3.0, nullptr, north, east, 1);
  const SliceResult top = Slice(l, "estimate", 1);
  ASSERT_TRUE(top.error.empty()) << top.error;
  ASSERT_EQ(top.values.size(), 12u);
  // Cell (i, j, k) = (1, 2, 1) is linear 1 + 4 * (2 + 3 * 1) = 21; in the slice at i + nx * j = 9.
  EXPECT_FLOAT_EQ(top.values[9], 21.0f);
  const SliceResult var = Slice(l, "variance", 0);
  EXPECT_FLOAT_EQ(var.values[5], 6.0f);
  const SliceResult f = Slice(l, "flow", 0);
  ASSERT_EQ(f.values.size(), 24u);
  EXPECT_FLOAT_EQ(f.values[0], 0.5f);
  EXPECT_FLOAT_EQ(f.values[12], -0.25f);
  EXPECT_EQ(Slice(l, "truth", 0).error, "name = truth: no truth has come (simulation only, with truth snapshots on)");
  EXPECT_EQ(Slice(l, "estimate", 2).error, "k = 2: must be a depth layer in [0, 2)");
  EXPECT_EQ(Slice(l, "salinity", 0).error, "name = salinity: must be estimate, variance, truth or flow");
  const std::vector<float> truth(g.size(), 7.5f);
  EXPECT_FLOAT_EQ(Slice(CopyLayers(map, 3, 3.0, &truth, north, east, 2), "truth", 1).values[11], 7.5f);
}

PointMeasurement At(int origin, std::uint64_t seq, double n, double e) {
  PointMeasurement m;
  m.origin = static_cast<std::uint16_t>(origin);
  m.seq = seq;
  m.t_s = static_cast<double>(seq);
  m.p_W = Vector3(n, e, 2.0);
  return m;
}

TEST(ViewModel, VehiclesFollowTheirNewestMeasurementsAndKeepABoundedTrail) {
  ViewModel vm(TwoVehicles(), 0.01, 3);
  for (std::uint64_t k = 1; k <= 5; ++k) vm.OnMeasurement(At(4, k, 10.0 + static_cast<double>(k), 21.0), 100.0);
  vm.OnMeasurement(At(4, 2, 99.0, 99.0), 101.0);  // a late repair: no jump back
  vm.OnMeasurement(At(9, 1, 0.0, 0.0), 101.0);    // not of the fleet
  PlanRow plan{7, 12, 12.0, 1.0, "nmpc", {Vector3(14, 22, 2), Vector3(15, 22, 2)}};
  vm.OnPlan(plan, 102.0);
  AgentRow st;
  st.agent = 7;
  st.own = 11;
  st.rejected = 2;
  st.state = "planning";
  vm.OnStatus(st, 103.0);
  ViewModel::Counts c;
  c.measurements = 6;
  std::vector<MapMetrics> series(3);
  for (int i = 0; i < 3; ++i) {
    series[static_cast<std::size_t>(i)].t_s = 10.0 * i;
    series[static_cast<std::size_t>(i)].information_share = 0.1 * i;
  }
  const json f = vm.Frame(8, 104.0, c, series, mission::MissionWeights{});
  EXPECT_EQ(f["seq"], 8);
  ASSERT_EQ(f["vehicles"].size(), 2u);
  const json& v4 = f["vehicles"][0];
  EXPECT_EQ(v4["id"], 4);
  EXPECT_EQ(v4["position"], json::array({15.0, 21.0, 2.0}));
  EXPECT_EQ(v4["trail"].size(), 3u);
  EXPECT_EQ(v4["trail"][0], json::array({13.0, 21.0, 2.0}));
  EXPECT_DOUBLE_EQ(v4["last_seen_s"].get<double>(), 3.0);
  const json& v7 = f["vehicles"][1];
  EXPECT_TRUE(v7["position"].is_null());
  EXPECT_EQ(v7["plan"].size(), 2u);
  EXPECT_EQ(v7["own"], 11);
  EXPECT_EQ(v7["rejected"], 2);
  EXPECT_EQ(v7["state"], "planning");
  EXPECT_DOUBLE_EQ(v7["last_seen_s"].get<double>(), 1.0);
  EXPECT_EQ(f["curves"]["information_share"].size(), 3u);
  EXPECT_DOUBLE_EQ(f["information_share"].get<double>(), 0.2);
  EXPECT_EQ(vm.Config()["vehicles"], json::array({4, 7}));
  EXPECT_EQ(vm.Config()["grid"]["cells"], json::array({4, 3, 2}));
}

// Placed on the Earth, the config says where and each vehicle's position
// also goes out as latitude and longitude (GeographicLib's); without an
// origin they are null.
TEST(ViewModel, PositionsGoOutAsLatitudeAndLongitudeWhereThePlaceIsKnown) {
  Scenario s = TwoVehicles();
  ViewModel plain(s, 0.01);
  plain.OnMeasurement(At(4, 1, 10.0, 21.0), 100.0);
  EXPECT_TRUE(plain.Config()["geodetic_origin"].is_null());
  EXPECT_TRUE(plain.Frame(1, 100.0, {}, {}, mission::MissionWeights{})["vehicles"][0]["lat_lon"].is_null());
  s.geodetic_origin = GeodeticOrigin{41.52, -70.67};
  ViewModel placed(s, 0.01);
  placed.OnMeasurement(At(4, 1, 10.0, 21.0), 100.0);
  EXPECT_DOUBLE_EQ(placed.Config()["geodetic_origin"]["lat_deg"].get<double>(), 41.52);
  const json ll = placed.Frame(1, 100.0, {}, {}, mission::MissionWeights{})["vehicles"][0]["lat_lon"];
  const auto [lat, lon] = LocalFrame(*s.geodetic_origin).ToGeodetic(Vector3(10.0, 21.0, 2.0));
  EXPECT_DOUBLE_EQ(ll[0].get<double>(), lat);
  EXPECT_DOUBLE_EQ(ll[1].get<double>(), lon);
  EXPECT_GT(lat, 41.52);   // 10 m north
  EXPECT_GT(lon, -70.67);  // 21 m east
}

TEST(ViewModel, CurvesAreThinnedToTheirLimitKeepingTheLastPoint) {
  ViewModel vm(TwoVehicles(), 0.01);
  std::vector<MapMetrics> series(1001);
  for (std::size_t i = 0; i < series.size(); ++i) {
    series[i].t_s = static_cast<double>(i);
    series[i].information_share = static_cast<double>(i) / 1000.0;
  }
  const json f = vm.Frame(1, 0.0, ViewModel::Counts{}, series, mission::MissionWeights{}, 100);
  const json& curve = f["curves"]["information_share"];
  EXPECT_LE(curve.size(), 101u);
  EXPECT_GE(curve.size(), 90u);
  EXPECT_DOUBLE_EQ(curve.back()[0].get<double>(), 1000.0);
  EXPECT_TRUE(f["curves"]["rmse"].empty());  // no truth: no RMSE
}

TEST(ViewModel, WeightsFromThePageReplaceTheSetWithTheNextRevision) {
  mission::MissionWeights now;
  now.revision = 4;
  now.alpha_coll = 12.0;
  const json body = json::parse(R"({"alpha_info": 2.5, "zones": [
      {"kind": "forbidden", "weight": 2, "polygon": [[0, 0], [0, 5], [5, 5]]},
      {"polygon": [[10, 10], [10, 15], [15, 15], [15, 10]], "depth_min_m": 1, "depth_max_m": 4}]})");
  const WeightsParse p = WeightsFromJson(body, now);
  ASSERT_TRUE(p.weights) << p.error;
  EXPECT_EQ(p.weights->revision, 5u);
  EXPECT_DOUBLE_EQ(p.weights->alpha_info, 2.5);
  EXPECT_DOUBLE_EQ(p.weights->alpha_coll, 12.0);  // kept
  ASSERT_EQ(p.weights->zones.size(), 2u);
  EXPECT_EQ(p.weights->zones[0].kind, mission::Zone::Kind::kForbidden);
  EXPECT_EQ(p.weights->zones[1].kind, mission::Zone::Kind::kHighInterest);
  EXPECT_DOUBLE_EQ(p.weights->zones[1].weight, 1.0);
  EXPECT_DOUBLE_EQ(p.weights->zones[1].depth_max_m, 4.0);
  EXPECT_TRUE(p.weights->zones[1].Contains(12.0, 12.0, 2.0));
  // Round trip through the JSON the frames carry.
  const WeightsParse again = WeightsFromJson(WeightsToJson(*p.weights), now);
  ASSERT_TRUE(again.weights) << again.error;
  EXPECT_EQ(WeightsToJson(*again.weights), WeightsToJson(*p.weights));
}

TEST(ViewModel, BadWeightsNameTheFieldTheValueAndTheRule) {
  const mission::MissionWeights now;
  auto error = [&](const char* text) { return WeightsFromJson(json::parse(text), now).error; };
  EXPECT_EQ(error("[1, 2]"), "weights: must be a JSON object (alpha_info, alpha_coll, alpha_zone, alpha_comms, zones)");
  EXPECT_EQ(error(R"({"alpha_info": "high"})"), "weights.alpha_info = \"high\": must be a number");
  EXPECT_EQ(error(R"({"alpha_coll": -1})"), "weights[revision 1].alpha_coll = -1: must be finite and >= 0");
  EXPECT_EQ(error(R"({"beta": 1})"), "weights.beta: not a field (alpha_info, alpha_coll, alpha_zone, alpha_comms, zones)");
  EXPECT_EQ(error(R"({"zones": {}})"), "weights.zones = {}: must be a list");
  EXPECT_EQ(error(R"({"zones": [{"kind": "keep_out", "polygon": [[0,0],[0,1],[1,1]]}]})"),
            "weights.zones[0].kind = \"keep_out\": must be high_interest or forbidden");
  EXPECT_EQ(error(R"({"zones": [{"polygon": [[0,0],[0,1]]}]})"),
            "weights[revision 1].zones[0].polygon: 2 vertices: must be 3 to 32");
  EXPECT_EQ(error(R"({"zones": [{"polygon": [[0,0],[0,1],[1]]}]})"),
            "weights.zones[0].polygon[2] = [1]: must be [north, east] in m");
  EXPECT_EQ(error(R"({"zones": [{"polygon": [[0,0],[0,1],[1,1]], "depth_min_m": 5, "depth_max_m": 1}]})"),
            "weights[revision 1].zones[0].depth_min_m = 5: must be finite and <= depth_max_m (1)");
}

}  // namespace
}  // namespace auvmap::fieldserver
