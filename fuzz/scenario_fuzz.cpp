// The scenario loader on arbitrary text: a valid scenario or an InputError
// naming the field, never a crash, a hang or undefined behaviour.
#include <cstdint>
#include <string>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auvmap::Scenario s = auvmap::ParseScenario(text, "fuzz");
    s.ValidateOrThrow();
  } catch (const auvmap::InputError&) {
  }
  return 0;
}
