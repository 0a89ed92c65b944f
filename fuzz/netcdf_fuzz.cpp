// The NetCDF flow loader on arbitrary bytes: a flow or an InputError.
#include <cstdint>
#include <string>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/netcdf_flow.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = auvmap::fuzz::AsFile(data, size, ".nc");
  try {
    // Placed on an origin, so files in longitude and latitude (regular or
    // curvilinear) are read too; the product layouts are in the corpus.
    auvmap::NetcdfFlowOptions options;
    options.origin = auvmap::GeodeticOrigin{41.52, -70.67};
    auto flow = auvmap::LoadNetcdfFlow(path, options);
    if (flow) {
      flow->Velocity(auvmap::Vector3(1.0, 1.0, 1.0), 0.0);
      flow->Velocity(auvmap::Vector3(-50.0, 120.0, 3.0), 1800.0);
      flow->IsWater(auvmap::Vector3(1.0, 1.0, 1.0));
      (void)flow->Describe();
    }
  } catch (const auvmap::InputError&) {
  }
  return 0;
}
