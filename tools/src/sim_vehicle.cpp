#include "sim_vehicle.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <ostream>
#include <sstream>
#include <vector>

#include "auvmap/common/config_files.hpp"
#include "auvmap/common/demand.hpp"
#include "auvmap/common/format.hpp"

namespace auvmap::tools {
namespace {

using internal::FormatNumber;

struct InputRow {
  double t;
  ActuatorState command;
};

std::vector<InputRow> ReadInputs(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("--inputs " + path + ": cannot be read");
  std::string line;
  if (!std::getline(in, line)) throw InputError(path + ": empty; the header must be t,rudder_rad,stern_rad,rpm");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != "t,rudder_rad,stern_rad,rpm")
    throw InputError(path + ":1: header '" + line + "': must be exactly t,rudder_rad,stern_rad,rpm");
  std::vector<InputRow> rows;
  int number = 1;
  static const char* kNames[] = {"t", "rudder_rad", "stern_rad", "rpm"};
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    double v[4];
    std::stringstream ss(line);
    std::string cell;
    int k = 0;
    while (std::getline(ss, cell, ',')) {
      if (k >= 4) throw InputError(path + ":" + std::to_string(number) + ": more than 4 fields");
      char* end = nullptr;
      v[k] = std::strtod(cell.c_str(), &end);
      if (cell.empty() || *end != '\0' || !std::isfinite(v[k]))
        throw InputError(path + ":" + std::to_string(number) + ": " + kNames[k] + " = '" + cell + "': must be a finite number");
      ++k;
    }
    if (k != 4) throw InputError(path + ":" + std::to_string(number) + ": must have 4 fields (t,rudder_rad,stern_rad,rpm)");
    if (rows.empty() && v[0] != 0.0)
      throw InputError(path + ":" + std::to_string(number) + ": t = " + FormatNumber(v[0]) + ": the first row must be at t = 0");
    if (!rows.empty() && !(v[0] > rows.back().t))
      throw InputError(path + ":" + std::to_string(number) + ": t = " + FormatNumber(v[0]) + ": must be greater than the previous row's t");
    rows.push_back(InputRow{v[0], ActuatorState{v[1], v[2], v[3]}});
  }
  if (rows.empty()) throw InputError(path + ": no input rows after the header");
  return rows;
}

}  // namespace

int RunSimVehicle(const SimVehicleOptions& o, std::ostream& log) {
  if (!(o.dt_s > 0.0 && o.dt_s <= 1.0)) throw InputError("--dt = " + FormatNumber(o.dt_s) + ": must be in (0, 1] s");
  if (!(o.sample_s > 0.0)) throw InputError("--sample = " + FormatNumber(o.sample_s) + ": must be > 0");
  const double ratio = o.sample_s / o.dt_s;
  const long steps_per_sample = std::lround(ratio);
  if (steps_per_sample < 1 || std::abs(ratio - static_cast<double>(steps_per_sample)) > 1e-9 * ratio)
    throw InputError("--sample = " + FormatNumber(o.sample_s) + ": must be a whole multiple of --dt = " + FormatNumber(o.dt_s));
  if (!std::isfinite(o.z0_m) || o.z0_m < 0.0) throw InputError("--z0 = " + FormatNumber(o.z0_m) + ": must be >= 0 (depth, m)");
  Integrator integrator;
  if (o.integrator == "rk4")
    integrator = Integrator::kRk4;
  else if (o.integrator == "euler")
    integrator = Integrator::kSemiImplicitEuler;
  else
    throw InputError("--integrator = " + o.integrator + ": must be rk4 or euler");

  const VehicleModel model(FindVehicle(o.vehicle, o.vehicles_dir));
  const std::vector<InputRow> rows = ReadInputs(o.inputs_path);
  const double duration = o.duration_s >= 0.0 ? o.duration_s : rows.back().t;
  if (!std::isfinite(duration) || duration > 86400.0)
    throw InputError("--duration = " + FormatNumber(duration) + ": must be in [0, 86400] s");

  std::ofstream out(o.out_path);
  if (!out) throw InputError("--out " + o.out_path + ": cannot be written");
  out << "t,x,y,z,phi,theta,psi,u,v,w,p,q,r\n";
  VehicleState s;
  s.eta[2] = o.z0_m;
  const long total_steps = std::lround(duration / o.dt_s);
  std::size_t row = 0;
  char line[512];
  auto write = [&](double t) {
    std::snprintf(line, sizeof line, "%.6g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", t, s.eta[0],
                  s.eta[1], s.eta[2], s.eta[3], s.eta[4], s.eta[5], s.nu[0], s.nu[1], s.nu[2], s.nu[3], s.nu[4], s.nu[5]);
    out << line;
  };
  write(0.0);
  for (long k = 0; k < total_steps; ++k) {
    const double t = static_cast<double>(k) * o.dt_s;
    while (row + 1 < rows.size() && rows[row + 1].t <= t + 1e-9 * o.dt_s) ++row;
    model.Step(s, rows[row].command, Vector3::Zero(), o.dt_s, integrator);
    if ((k + 1) % steps_per_sample == 0) write(static_cast<double>(k + 1) * o.dt_s);
  }
  out.flush();
  if (!out) throw InputError("--out " + o.out_path + ": write failed");
  log << "auvmap sim vehicle: " << model.params().name << " (" << FormatNumber(model.mass_kg()) << " kg), "
      << total_steps << " steps of " << FormatNumber(o.dt_s) << " s (" << o.integrator << "), final speed "
      << FormatNumber(s.nu.head<3>().norm()) << " m/s, depth " << FormatNumber(s.eta[2]) << " m, written to "
      << o.out_path << "\n";
  return 0;
}

}  // namespace auvmap::tools
