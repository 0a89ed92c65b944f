#pragma once
/// \file
/// The names of the DDS partitions, made in this one place for the
/// participants (which write and read in them) and `auvmap certs` (whose
/// permissions grant them).
///
/// What belongs to one vehicle is in that vehicle's partition,
/// "vehicle-<id>": its navigation and samples and what its modem heard
/// (written by the simulator, read by its agent alone); its agent's
/// commands and modem frames (read by the simulator); its agent's plans
/// and statuses (read by every peer and the field server). The field
/// server's own, "fieldserver", holds what the shore gateway's modem
/// heard. Everything else (the clock, the gossip, the weights) is in the
/// default partition. Header-only; names only.

#include <cstdint>
#include <optional>
#include <string>

#include "auvmap/common/scenario.hpp"

namespace auvmap::partition {

/// Every vehicle's partition, as a pattern (a reader of all).
inline constexpr const char* kEveryVehicle = "vehicle-*";
/// The field server's partition (its modem, the shore gateway's).
inline constexpr const char* kFieldServer = "fieldserver";

/// The partition of vehicle `id`, or kFieldServer for kFieldServerId.
inline std::string Of(int id) { return id == kFieldServerId ? kFieldServer : "vehicle-" + std::to_string(id); }

/// The vehicle whose partition `name` is: "vehicle-<id>" exactly (id in
/// [0, 65534], no leading zero) or kFieldServer; nullopt for any other
/// name, a pattern among them.
inline std::optional<std::uint16_t> VehicleOf(const std::string& name) {
  if (name == kFieldServer) return static_cast<std::uint16_t>(kFieldServerId);
  const std::string prefix = "vehicle-";
  if (name.compare(0, prefix.size(), prefix) != 0) return std::nullopt;
  const std::string digits = name.substr(prefix.size());
  if (digits.empty() || digits.size() > 5 || digits.find_first_not_of("0123456789") != std::string::npos ||
      (digits.size() > 1 && digits[0] == '0'))
    return std::nullopt;
  const long id = std::stol(digits);
  if (id >= kFieldServerId) return std::nullopt;
  return static_cast<std::uint16_t>(id);
}

}  // namespace auvmap::partition
