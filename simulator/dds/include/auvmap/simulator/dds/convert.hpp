#pragma once
/// \file
/// Converters between the simulator core and the IDL types. Outgoing
/// messages are built from checked core values; an incoming command is only
/// unpacked here, the CommandBoard judges it.

#include <cstdint>
#include <vector>

#include "auvmapPubSubTypes.h"
#include "auvmap/common/navigation.hpp"
#include "auvmap/common/vehicle_model.hpp"
#include "auvmap/simulator/command_board.hpp"
#include "auvmap/simulator/world.hpp"

namespace auvmap::simulator::dds {

::auvmap::Clock MakeClock(std::uint64_t step, double t_s, double dt_s, bool lockstep);
::auvmap::NavEstimate MakeNav(int vehicle_id, std::uint64_t step, double t_s, const NavFix& nav,
                              const VehicleState& truth);
::auvmap::SensorSample ToIdl(const SampleRecord& s, std::uint64_t step);
::auvmap::TruthSnapshot MakeTruth(std::uint64_t step, double t_s, const Grid3& map_grid,
                                  const std::vector<double>& values);
ReceivedCommand FromIdl(const ::auvmap::ActuatorCommand& c);
ReceivedCommand FromIdl(const ::auvmap::SetpointCommand& c);

}  // namespace auvmap::simulator::dds
