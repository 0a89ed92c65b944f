#pragma once
/// \file
/// What the field server keeps of each agent: its plans as they came and
/// what it last said about itself (status and digest). Plain rows, stored
/// by MissionRecord and shown by the live view.

#include <cstdint>
#include <string>
#include <vector>

#include "auvmap/common/frames.hpp"

namespace auvmap::fieldserver {

struct PlanRow {
  std::uint16_t agent = 0;
  std::uint64_t step = 0;
  double t0_s = 0.0, ts_s = 1.0;
  std::string planner;
  std::vector<Vector3> path;
};

/// What an agent last said about itself.
struct AgentRow {
  std::uint16_t agent = 0;
  std::uint64_t step = 0;
  double t_s = 0.0;
  std::uint64_t own = 0, peer = 0, rejected = 0;
  std::uint64_t solves = 0;
  double solve_ms_median = 0.0, solve_ms_p99 = 0.0, solve_ms_max = 0.0;
  std::string state;
  std::uint64_t checksum_step = 0;  ///< of its latest digest
  std::uint64_t checksum = 0;
  bool has_checksum = false;
};

}  // namespace auvmap::fieldserver
