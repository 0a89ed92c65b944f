#include "auvmap/agent/vehicle_driver.hpp"

#include <iterator>

namespace auvmap::agent {

namespace {
template <typename T>
void Append(std::vector<T>& from, std::vector<T>& into) {
  into.insert(into.end(), std::make_move_iterator(from.begin()), std::make_move_iterator(from.end()));
}
}  // namespace

std::vector<LogEvent> Merge(VehicleArrivals&& from, Arrivals& into) {
  Append(from.clock_steps, into.clock_steps);
  Append(from.navs, into.navs);
  Append(from.samples, into.samples);
  Append(from.rejects, into.rejects);
  if (from.frontseat) into.frontseat = std::move(from.frontseat);
  return std::move(from.events);
}

}  // namespace auvmap::agent
