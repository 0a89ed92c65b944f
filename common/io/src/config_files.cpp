#include "auvmap/common/config_files.hpp"

#include <fstream>
#include <sstream>

#include "auvmap/common/cavity_cache.hpp"
#include "auvmap/common/channel_flow.hpp"
#include "auvmap/common/demand.hpp"
#include "auvmap/common/flow_error.hpp"
#include "auvmap/common/host.hpp"
#include "auvmap/common/lid_driven_cavity.hpp"
#include "auvmap/common/netcdf_flow.hpp"

namespace auvmap {

std::string ReadTextFile(const std::string& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw InputError(what + " '" + path + "': cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Scenario LoadScenario(const std::string& path) {
  Scenario s = ParseScenario(ReadTextFile(path, "scenario file"), "scenario file '" + path + "'");
  const auto slash = path.find_last_of('/');
  s.source_dir = slash == std::string::npos ? "." : path.substr(0, slash);
  s.map.transport = HostTransportTuning();
  return s;
}

std::unique_ptr<FlowField> MakeFlow(const Scenario& s) { return MakeFlow(s, s.flow); }

std::unique_ptr<FlowField> MakeForecastFlow(const Scenario& s) {
  std::unique_ptr<FlowField> base = MakeFlow(s, s.forecast.flow ? *s.forecast.flow : s.flow);
  if (!s.forecast.error.Any()) return base;
  return std::make_unique<ErroneousFlow>(std::move(base), s.forecast.error, s.grid.ToGrid());
}

std::unique_ptr<FlowField> MakeFlow(const Scenario& s, const FlowConfig& f) {
  if (f.kind == "uniform") return std::make_unique<UniformFlow>(f.velocity_m_s);
  if (f.kind == "lid_driven_cavity")
    return std::make_unique<LidDrivenCavity>(f.cavity, [](double re, int n) { return CavityPsi(re, n); });
  if (f.kind == "channel") return std::make_unique<ChannelFlow>(f.channel);
  if (f.kind == "netcdf") {
    const std::string path = (!f.file.empty() && f.file[0] == '/') ? f.file : s.source_dir + "/" + f.file;
    NetcdfFlowOptions o;
    o.origin = s.geodetic_origin;
    o.start_utc = f.start_utc;
    o.section = &f == &s.flow ? "flow" : "forecast.flow";
    return LoadNetcdfFlow(path, o);
  }
  throw InputError("flow.kind = " + f.kind + ": must be one of uniform, lid_driven_cavity, channel, netcdf");
}

VehicleParams LoadVehicle(const std::string& path) {
  return ParseVehicle(ReadTextFile(path, "vehicle file"), "vehicle file '" + path + "'");
}

VehicleParams FindVehicle(const std::string& name_or_path, const std::string& vehicles_dir) {
  const bool is_path = name_or_path.find('/') != std::string::npos ||
                       (name_or_path.size() > 5 && name_or_path.substr(name_or_path.size() - 5) == ".yaml");
  return LoadVehicle(is_path ? name_or_path : vehicles_dir + "/" + name_or_path + ".yaml");
}

namespace yaml {
Section LoadYamlFile(const std::string& path, const std::string& what) {
  const YAML::Node root = LoadYaml(ReadTextFile(path, what), what + " '" + path + "'");
  if (!root.IsMap()) throw InputError(what + " '" + path + "': must be a mapping");
  return Section(root, "", what);
}
}  // namespace yaml

}  // namespace auvmap
