#include "auvmap/agent/planner.hpp"

#include <cmath>

#include "auvmap/agent/lawnmower.hpp"
#include "auvmap/agent/nmpc.hpp"
#include "auvmap/common/demand.hpp"
#include "auvmap/common/format.hpp"

namespace auvmap::agent {

SolveLimit ParseSolveLimit(const std::string& field, const std::string& value) {
  if (value == "wall") return SolveLimit::kWallTime;
  if (value == "iterations") return SolveLimit::kIterations;
  throw InputError(field + " = " + value + ": must be wall or iterations");
}

const char* ToString(SolveLimit l) { return l == SolveLimit::kWallTime ? "wall" : "iterations"; }

void PlannerSetup::ValidateOrThrow() const {
  if (!(time_budget_s > 0.0 && time_budget_s <= 10.0))
    throw InputError("--time-budget-ms = " + internal::FormatNumber(1000.0 * time_budget_s) +
                     ": must be in (0, 10000]");
}

std::unique_ptr<Planner> MakePlanner(const PlannerSetup& setup, const Scenario& s, const VehicleModel& model,
                                     const FlowField& flow) {
  setup.ValidateOrThrow();
  if (setup.kind == PlannerKind::kLawnmower) return std::make_unique<Lawnmower>(s, setup.vehicle_id, model, GuidanceConfig{}, &flow);
  NmpcConfig c = NmpcConfig::From(s.planner);
  c.time_budget_s = setup.time_budget_s;
  c.solve_limit = setup.solve_limit;
  c.closed_loop = setup.command_mode == CommandMode::kSetpoints;
  return std::make_unique<NmpcPlanner>(s, model, flow, c);
}

}  // namespace auvmap::agent
