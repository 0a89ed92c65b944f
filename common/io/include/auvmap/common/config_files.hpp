#pragma once
/// \file
/// Configuration from files, and what only the files and the environment
/// can make: the scenario and vehicle files read (through the pure parsers
/// ParseScenario and ParseVehicle, so a file is checked by the same rules
/// as text built in code), the scenario's flow built (a NetCDF file read,
/// the lid-driven cavity solved or taken from its disk cache), and the
/// strict reader's whole-file helpers.

#include <memory>
#include <string>

#include "auvmap/common/flow_field.hpp"
#include "auvmap/common/scenario.hpp"
#include "auvmap/common/vehicle_model.hpp"
#include "auvmap/common/yaml_reader.hpp"

namespace auvmap {

/// A whole text file; `what` names it in the error ("scenario file").
/// \throws InputError when it cannot be read.
std::string ReadTextFile(const std::string& path, const std::string& what);

/// Reads and parses a scenario file; its folder becomes source_dir (flow
/// files and vehicle files are found beside it) and the map's transport is
/// tuned for this host (HostTransportTuning). \throws InputError.
Scenario LoadScenario(const std::string& path);

/// Builds the scenario's true flow (`flow`, the simulator's): the cavity
/// through its disk cache (cavity_cache.hpp), a NetCDF file read relative
/// to source_dir. \throws InputError.
std::unique_ptr<FlowField> MakeFlow(const Scenario& s);
/// Builds one flow section of the scenario (`flow` or `forecast.flow`).
std::unique_ptr<FlowField> MakeFlow(const Scenario& s, const FlowConfig& f);
/// Builds the agents' flow, the forecast (`forecast`): its own flow or the
/// truth's, plus its error model. Without a forecast section: the truth.
/// The agents' maps and planners and the field server's map run on it.
std::unique_ptr<FlowField> MakeForecastFlow(const Scenario& s);

/// Reads a vehicle file. \throws InputError when unreadable or invalid.
VehicleParams LoadVehicle(const std::string& path);
/// `name_or_path` is a path to a .yaml file or the name of a file in
/// `vehicles_dir` (remus100 -> vehicles_dir/remus100.yaml).
VehicleParams FindVehicle(const std::string& name_or_path, const std::string& vehicles_dir);

namespace yaml {
/// A YAML file's top-level mapping; `what` names the document ("fleet
/// file") in every message about its top level.
Section LoadYamlFile(const std::string& path, const std::string& what);
}  // namespace yaml

}  // namespace auvmap
