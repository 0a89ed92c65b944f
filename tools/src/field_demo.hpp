#pragma once
/// \file
/// The field-estimation demo: the scenario's flow and true field, synthetic
/// survey tracks, the map predicted and updated every step, the region
/// information and the RMSE against the carried truth over time.

#include <ostream>

#include "auvmap/common/scenario.hpp"

namespace auvmap::tools {

struct FieldDemoOptions {
  double duration_s = 0.0;  ///< 0: the scenario's duration
  double report_every_s = 30.0;
};

/// Runs the demo and prints a table to `out`. Returns 0.
int RunFieldDemo(const Scenario& scenario, const FieldDemoOptions& options, std::ostream& out);

}  // namespace auvmap::tools
