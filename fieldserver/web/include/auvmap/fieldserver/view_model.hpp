#pragma once
/// \file
/// What the live web view shows, as data (no HTTP, no DDS, no clock of its
/// own: wall times come in as arguments).
///
/// - ViewModel keeps, per vehicle, what the shore knows of it: its latest
///   own measurement's position (the vehicle's estimate at that sample),
///   a trail of the last positions, its latest planned path and status, and
///   when it was last heard. Frame() gives one JSON frame of everything that
///   changes (vehicles, metrics curves, weights, counts); Config() the parts
///   that do not (grid, vehicles, units, the information cap).
/// - MapLayers is a copy of the map's arrays (estimate, variance, the truth
///   when the simulator sent one, the flow's horizontal velocity) at one
///   time, so the HTTP threads never touch the live map; Slice() cuts one
///   depth layer of it for the page.
/// - WeightsFromJson reads an operator's weights and zones as the page
///   posts them, naming the field, the value and the rule of any problem.

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "auvmap/common/field_map.hpp"
#include "auvmap/common/measurement_log.hpp"
#include "auvmap/common/mission_weights.hpp"
#include "auvmap/common/local_frame.hpp"
#include "auvmap/common/scenario.hpp"
#include "auvmap/fieldserver/metrics.hpp"
#include "auvmap/fieldserver/fleet_rows.hpp"

namespace auvmap::fieldserver {

/// A copy of the map's arrays at one time, cells in the grid's linear order.
struct MapLayers {
  std::uint64_t version = 0;  ///< increases with every copy
  std::uint64_t step = 0;
  double t_s = 0.0;
  int nx = 0, ny = 0, nz = 0;
  std::vector<float> estimate, variance, truth;  ///< truth empty when none came
  std::vector<float> flow_north, flow_east;      ///< m/s at the cell centres
};

/// The layers of `map`, with the truth and the flow's north and east
/// components at the cell centres (the field server samples the flow for
/// map.nc already). \pre truth, when given, and the flow components have
/// map.grid().size() values.
MapLayers CopyLayers(const FieldMap& map, std::uint64_t step, double t_s, const std::vector<float>* truth,
                     const std::vector<float>& flow_north, const std::vector<float>& flow_east, std::uint64_t version);

/// One depth layer k of a named layer (estimate, variance, truth, flow: the
/// north then the east component), as nx * ny floats with north index i
/// fastest (value of cell (i, j) at i + nx * j); or the reason, when the
/// name is unknown, k is outside [0, nz) or the truth is absent (missing).
struct SliceResult {
  std::vector<float> values;
  std::string error;     ///< empty when values holds the layer
  bool missing = false;  ///< a known layer that has not come (the truth)
};
SliceResult Slice(const MapLayers& layers, const std::string& name, int k);

class ViewModel {
 public:
  /// trail: how many positions each vehicle's trail keeps.
  ViewModel(const Scenario& s, double r_ref, std::size_t trail = 600);

  /// A measurement the field server accepted: its origin's position and trail.
  void OnMeasurement(const PointMeasurement& m, double wall_s);
  void OnPlan(const PlanRow& plan, double wall_s);
  void OnStatus(const AgentRow& status, double wall_s);

  /// Grid, vehicles, duration, units and the information cap: what the
  /// page needs once (the weights in force come with every frame).
  const nlohmann::json& Config() const { return config_; }

  struct Counts {
    std::uint64_t step = 0, measurements = 0, rejected = 0, layers_version = 0;
    long long clock_step = -1;
    double t_s = 0.0;
  };
  /// One frame: `seq` numbers the frames, wall_s is now (for "last seen").
  /// The metrics curves keep at most max_points points each (evenly thinned).
  nlohmann::json Frame(std::uint64_t seq, double wall_s, const Counts& counts, const std::vector<MapMetrics>& series,
                       const mission::MissionWeights& weights, std::size_t max_points = 400) const;

 private:
  struct Vehicle {
    bool has_position = false;
    Vector3 p = Vector3::Zero();
    double t_s = 0.0;
    std::uint64_t last_seq = 0;
    std::deque<Vector3> trail;
    std::optional<PlanRow> plan;
    std::optional<AgentRow> status;
    double heard_wall = -1.0;
  };
  std::size_t trail_;
  std::map<std::uint16_t, Vehicle> vehicles_;
  nlohmann::json config_;
  // Where the mission is placed on the Earth: positions also go out as
  // latitude and longitude.
  std::shared_ptr<const LocalFrame> frame_;
};

nlohmann::json WeightsToJson(const mission::MissionWeights& w);

/// The operator's weights from the page's JSON: alpha_info, alpha_coll,
/// alpha_zone, alpha_comms (each optional: the current value stays) and
/// zones (optional:
/// the current zones stay), each zone {kind: "high_interest" | "forbidden",
/// weight, depth_min_m, depth_max_m (optional: the whole water column),
/// polygon: [[north, east], ...]}. The result has current.revision + 1 and
/// passes CheckWeights, or error names the first problem.
struct WeightsParse {
  std::optional<mission::MissionWeights> weights;
  std::string error;
};
WeightsParse WeightsFromJson(const nlohmann::json& body, const mission::MissionWeights& current);

}  // namespace auvmap::fieldserver
