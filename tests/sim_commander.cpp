// A scripted commander for the simulator's cross-process tests: it follows
// the Clock and publishes a fixed command pattern for its vehicles, can fall
// silent for one vehicle from a given step, can add malformed commands, and
// writes what it received to a file.
//
// With --security DIR --identity agent-<id> it is that agent (secure), and
// with --forge-as ID a fleet member gone bad besides: every step it also
// writes a command naming vehicle ID (hard over, full power) in each
// partition its identity may write (its own vehicles' and the default
// one), and it tries to make a writer in vehicle ID's own partition;
// it prints whether that writer was refused and how many it forged.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <stdexcept>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "auvmap/dds/participant.hpp"

int main(int argc, char** argv) {
  CLI::App app{"scripted ActuatorCommand publisher for tests"};
  int domain = 0;
  std::vector<int> vehicles;
  int silent_vehicle = -1;
  long long silent_from = -1;
  bool bad = false;
  std::string log_path;
  double idle_timeout_s = 60.0;
  long long last = 0;
  std::string security_dir, identity;
  int forge_as = -1;
  app.add_option("--domain", domain)->required();
  app.add_option("--security", security_dir, "DDS Security files (auvmap certs)");
  app.add_option("--identity", identity, "the identity among them (agent-<id>)");
  app.add_option("--forge-as", forge_as, "also forge commands naming this vehicle");
  app.add_option("--vehicles", vehicles)->required()->delimiter(',');
  app.add_option("--silent-vehicle", silent_vehicle);
  app.add_option("--silent-from-step", silent_from);
  app.add_flag("--bad", bad, "at step 3 also publish malformed commands");
  app.add_option("--log", log_path, "write received clock steps and samples here");
  app.add_option("--idle-timeout-s", idle_timeout_s, "give up after this long without a new step");
  app.add_option("--steps", last, "exit once this step's clock has been seen")->required();
  CLI11_PARSE(app, argc, argv);

  using auvmap::dds::TransportProfile;
  int status = 0;
  {
    auvmap::dds::Participant p(domain, "auvmap-test-commander", TransportProfile::kLocalhost, 0.0, 0,
                               auvmap::dds::Security{security_dir, identity});
    std::vector<std::string> own;
    for (int id : vehicles) own.push_back(auvmap::dds::VehiclePartition(static_cast<std::uint16_t>(id)));
    auto clock_r = p.MakeReader<auvmap::Clock>();
    auto sample_r = p.MakeReader<auvmap::SensorSample>(own);
    auto nav_r = p.MakeReader<auvmap::NavEstimate>(own);
    // The truth is the shore's (an agent's identity may not read it).
    std::optional<auvmap::dds::Reader<auvmap::TruthSnapshot>> truth_r;
    if (security_dir.empty()) truth_r.emplace(p.MakeReader<auvmap::TruthSnapshot>());
    std::vector<auvmap::TruthSnapshot> truths;
    // Each vehicle's commands in its own partition, where the simulator
    // reads them.
    std::map<int, auvmap::dds::Writer<auvmap::ActuatorCommand>> cmd_w;
    for (int id : vehicles)
      cmd_w.emplace(id, p.MakeWriter<auvmap::ActuatorCommand>(auvmap::dds::VehiclePartition(static_cast<std::uint16_t>(id))));
    std::FILE* log = log_path.empty() ? nullptr : std::fopen(log_path.c_str(), "w");
    long long last_step = -1;
    auto last_seen = std::chrono::steady_clock::now();
    auto last_sent = last_seen;
    std::vector<auvmap::Clock> clocks;
    std::vector<auvmap::SensorSample> samples;
    std::vector<auvmap::NavEstimate> navs;
    // The forger's writers: in its own partitions, the default one and
    // the forged vehicle's, where its identity lets it make them.
    std::vector<auvmap::dds::Writer<auvmap::ActuatorCommand>> forge_w;
    std::vector<auvmap::dds::Writer<auvmap::SetpointCommand>> forge_sp_w;
    unsigned long long forged = 0;
    if (forge_as >= 0) {
      std::vector<std::string> partitions = own;
      partitions.push_back("");
      partitions.push_back(auvmap::dds::VehiclePartition(static_cast<std::uint16_t>(forge_as)));
      for (const std::string& partition : partitions) {
        const std::string where = partition.empty() ? "the default partition" : partition;
        try {
          forge_w.push_back(p.MakeWriter<auvmap::ActuatorCommand>(partition));
          std::printf("a writer of actuators in %s: created\n", where.c_str());
        } catch (const std::runtime_error&) {
          std::printf("a writer of actuators in %s: refused\n", where.c_str());
        }
        try {
          forge_sp_w.push_back(p.MakeWriter<auvmap::SetpointCommand>(partition));
          std::printf("a writer of setpoints in %s: created\n", where.c_str());
        } catch (const std::runtime_error&) {
          std::printf("a writer of setpoints in %s: refused\n", where.c_str());
        }
      }
      std::fflush(stdout);
    }
    auto forge = [&](unsigned long long step) {
      for (auto& w : forge_w) {
        auvmap::ActuatorCommand c;
        c.vehicle_id(static_cast<std::uint16_t>(forge_as));
        c.step(step);
        c.rudder_rad(0.4);
        c.stern_rad(-0.3);
        c.rpm(2000.0);
        forged += w.Write(c) ? 1 : 0;
      }
      for (auto& w : forge_sp_w) {
        auvmap::SetpointCommand c;
        c.vehicle_id(static_cast<std::uint16_t>(forge_as));
        c.step(step);
        c.heading_rad(3.0);
        c.depth_m(1.0);
        c.speed_m_s(2.0);
        forged += w.Write(c) ? 1 : 0;
      }
    };
    // `id`'s command, written in `in`'s partition (-1: its own).
    auto send = [&](int id, unsigned long long step, double rudder, double stern, double rpm, int in = -1) {
      auvmap::ActuatorCommand c;
      c.vehicle_id(static_cast<std::uint16_t>(id));
      c.step(step);
      c.rudder_rad(rudder);
      c.stern_rad(stern);
      c.rpm(rpm);
      cmd_w.at(in < 0 ? id : in).Write(c);
    };
    // The commands of the current step again, until the clock moves: a
    // command written before discovery has matched the simulator's reader
    // is lost, and this is how an agent covers that.
    auto send_step = [&](long long k) {
      const auto step = static_cast<unsigned long long>(k);
      if (forge_as >= 0) forge(step);  // before the real ones: the world is still at this step
      for (int id : vehicles) {
        if (id == silent_vehicle && silent_from >= 0 && k >= silent_from) continue;
        send(id, step, 0.2 * std::sin(0.1 * static_cast<double>(k) + id), 0.02, 1000.0 + 10.0 * id);
      }
      last_sent = std::chrono::steady_clock::now();
    };
    // Takes what arrived on the data topics and writes it to the log.
    auto take_and_log = [&] {
      samples.clear();
      sample_r.TakeAll(samples);
      navs.clear();
      nav_r.TakeAll(navs);
      truths.clear();
      if (truth_r) truth_r->TakeAll(truths);
      if (log) {
        for (const auto& s : samples)
          std::fprintf(log, "sample %u %llu %llu %a\n", s.vehicle_id(), static_cast<unsigned long long>(s.step()),
                       static_cast<unsigned long long>(s.seq()), s.value());
        for (const auto& t : truths) {
          double lo = 1e300, hi = -1e300;
          for (float v : t.values()) {
            lo = std::min(lo, static_cast<double>(v));
            hi = std::max(hi, static_cast<double>(v));
          }
          std::fprintf(log, "truth %llu %u %u %u %zu %.3f %.3f\n", static_cast<unsigned long long>(t.step()), t.nx(),
                       t.ny(), t.nz(), t.values().size(), lo, hi);
        }
        for (const auto& n : navs)
          std::fprintf(log, "nav %u %llu %a %a\n", n.vehicle_id(), static_cast<unsigned long long>(n.step()),
                       n.p_W()[0], n.p_W()[1]);
      }
    };
    auto pause = [] { std::this_thread::sleep_for(std::chrono::milliseconds(100)); };
    while (true) {
      clock_r.Wait(0.05);
      clocks.clear();
      clock_r.TakeAll(clocks);
      take_and_log();
      for (const auto& c : clocks) {
        const auto k = static_cast<long long>(c.step());
        if (k <= last_step) continue;
        last_step = k;
        last_seen = std::chrono::steady_clock::now();
        if (log) std::fprintf(log, "clock %lld %a\n", k, c.t_s());
        const auto step = static_cast<unsigned long long>(k);
        if (bad && k == 3) {
          // One at a time (the topic keeps the last command per vehicle),
          // before the step's good commands so the world is still at 3.
          send(vehicles[0], step, std::nan(""), 0.0, 1000.0);  // not finite
          pause();
          send(999, step, 0.0, 0.0, 1000.0, vehicles[0]);  // another vehicle's than its partition's
          pause();
          send(vehicles[0], step - 1, 0.0, 0.0, 1000.0);  // stale
          pause();
          send(vehicles[0], step + 5, 0.0, 0.0, 1000.0);  // future
          pause();
          send(vehicles[0], step, 3.0, 0.0, 1e6);  // clamped
          pause();
        }
        if (k < last) send_step(k);
      }
      if (last_step >= last) {
        // The final step: its samples may still be on the way.
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        take_and_log();
        break;
      }
      const auto now = std::chrono::steady_clock::now();
      if (last_step >= 0 && std::chrono::duration<double>(now - last_sent).count() > 0.2) send_step(last_step);
      if (std::chrono::duration<double>(now - last_seen).count() > idle_timeout_s) {
        status = 1;  // the simulator never came or stopped early
        break;
      }
    }
    if (log) std::fclose(log);
    if (forge_as >= 0) std::printf("forged %llu commands naming vehicle %d\n", forged, forge_as);
  }
  return status;
}
