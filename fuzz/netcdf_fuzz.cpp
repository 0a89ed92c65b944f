// The NetCDF flow loader on arbitrary bytes: a flow or an InputError.
#include <cstdint>
#include <string>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/netcdf_flow.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = auvmap::fuzz::AsFile(data, size, ".nc");
  try {
    auto flow = auvmap::LoadNetcdfFlow(path);
    if (flow) flow->Velocity(auvmap::Vector3(1.0, 1.0, 1.0), 0.0);
  } catch (const auvmap::InputError&) {
  }
  return 0;
}
