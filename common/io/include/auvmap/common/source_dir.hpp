#pragma once
/// \file
/// Where tests and benchmarks find the repository's data files: the
/// AUVMAP_SOURCE_DIR environment variable (set by auvmap_add_test and the
/// ./auvmap bench command), else the working directory. Header-only.

#include <cstdlib>
#include <string>

#include "auvmap/common/config_files.hpp"
#include "auvmap/common/vehicle_model.hpp"

namespace auvmap {

inline std::string SourceDir() {
  const char* d = std::getenv("AUVMAP_SOURCE_DIR");
  return d ? d : ".";
}

/// The reference vehicle of the tests: vehicles/remus100.yaml.
inline VehicleParams ReferenceVehicle() { return LoadVehicle(SourceDir() + "/vehicles/remus100.yaml"); }

}  // namespace auvmap
