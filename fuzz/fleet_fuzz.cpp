// The fleet-file loader on arbitrary text (its scenario path resolved
// beside it): a fleet or an InputError, never a crash.
#include <cstdint>
#include <string>

#include "auvmap/common/demand.hpp"
#include "fleet.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = auvmap::fuzz::AsFile(data, size, ".fleet.yaml");
  try {
    auvmap::tools::LoadFleet(path);
  } catch (const auvmap::InputError&) {
  }
  return 0;
}
