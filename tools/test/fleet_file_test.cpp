// The fleet file through the one strict reader: every rule names the
// field, the value and the rule; unknown and duplicate keys are refused,
// in every section, as in scenarios and vehicle files.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include <unistd.h>

#include "auvmap/common/config_files.hpp"
#include "auvmap/common/demand.hpp"
#include "auvmap/common/source_dir.hpp"
#include "fleet.hpp"

namespace auvmap::tools {
namespace {

std::string Load(const std::string& body) {
  char name[] = "/tmp/auvmap-fleet-XXXXXX";
  const int fd = mkstemp(name);
  EXPECT_GE(fd, 0);
  close(fd);
  std::ofstream(name) << "scenario: " << SourceDir() << "/tests/data/fleet3.yaml\n" << body;
  std::string message = "accepted";
  try {
    LoadFleet(name);
  } catch (const InputError& e) {
    message = e.what();
  }
  std::remove(name);
  return message;
}

const char* kHosts =
    "hosts:\n"
    "  - {name: sim, kind: netns, runs: [sim]}\n"
    "  - {name: auv1, kind: netns, runs: [\"agent:1\", \"agent:2\", \"agent:3\"]}\n"
    "  - {name: shore, kind: netns, runs: [fieldserver]}\n";

TEST(FleetFile, AWellFormedFleetIsAccepted) {
  EXPECT_EQ(Load(std::string(kHosts) + "faults:\n  - {kind: leave, process: \"agent:2\", at_s: 30}\n"), "accepted");
}

TEST(FleetFile, UnknownAndDuplicateKeysAreRefusedInEverySection) {
  EXPECT_EQ(Load(std::string(kHosts) + "colour: blue\n").rfind("colour: unknown key (known here:", 0), 0u);
  EXPECT_EQ(Load(std::string("discovery: unicast\ndiscovery: multicast\n") + kHosts), "discovery: duplicate key");
  EXPECT_EQ(Load("hosts:\n  - {name: sim, kind: netns, runs: [sim], cpu: 4}\n").rfind("hosts[0].cpu: unknown key", 0), 0u);
  EXPECT_EQ(Load("hosts:\n  - {name: sim, name: sim2, runs: [sim]}\n"), "hosts[0].name: duplicate key");
  EXPECT_EQ(Load(std::string(kHosts) + "netns: {subnet: 10.9.9, mtu: 9000}\n").rfind("netns.mtu: unknown key", 0), 0u);
  // A stop has no restart time: the key is unknown there.
  EXPECT_EQ(Load(std::string(kHosts) + "faults:\n  - {kind: stop, process: \"agent:2\", at_s: 30, resume_after_wall_s: 2}\n")
                .rfind("faults[0].resume_after_wall_s: unknown key", 0),
            0u);
}

TEST(FleetFile, ADiscoveryServerRunsOnTheFieldServersHostOrTheOneNamed) {
  char name[] = "/tmp/auvmap-fleet-XXXXXX";
  const int fd = mkstemp(name);
  ASSERT_GE(fd, 0);
  close(fd);
  std::ofstream(name) << "scenario: " << SourceDir() << "/tests/data/fleet3.yaml\ndiscovery: server\n" << kHosts;
  EXPECT_EQ(LoadFleet(name).discovery_host, "shore");
  std::ofstream(name) << "scenario: " << SourceDir()
                      << "/tests/data/fleet3.yaml\ndiscovery: server\ndiscovery_server: {host: sim, port: 12000}\n" << kHosts;
  const Fleet f = LoadFleet(name);
  EXPECT_EQ(f.discovery_host, "sim");
  EXPECT_EQ(f.discovery_port, 12000);
  std::remove(name);
  EXPECT_EQ(Load(std::string("discovery: server\ndiscovery_server: {host: ship}\n") + kHosts),
            "discovery_server.host = ship: must name one of the hosts");
  EXPECT_EQ(Load(std::string("discovery: server\ndiscovery_server: {port: 80}\n") + kHosts),
            "discovery_server.port = 80: must be in [1024, 65535]");
  EXPECT_EQ(Load(std::string("discovery: unicast\ndiscovery_server: {port: 12000}\n") + kHosts),
            "discovery_server = (given): needs discovery: server");
  EXPECT_EQ(Load(std::string("discovery: gossip\n") + kHosts), "discovery = gossip: must be multicast, unicast or server");
}

TEST(FleetFile, EveryRuleNamesTheFieldTheValueAndTheRule) {
  EXPECT_EQ(Load("hosts:\n  - {name: Sim, kind: netns, runs: [sim]}\n"),
            "hosts[0].name = Sim: must be 1 to 12 characters of a-z, 0-9 and -");
  EXPECT_EQ(Load("hosts:\n  - {name: sim, kind: vm, runs: [sim]}\n"), "hosts[0].kind = vm: must be netns or ssh");
  EXPECT_EQ(Load("hosts:\n  - {name: sim, runs: [simulator]}\n"),
            "hosts[0].runs[0] = simulator: must be sim, fieldserver or agent:<vehicle id>");
  EXPECT_EQ(Load("hosts:\n  - {name: a, kind: ssh, runs: [sim]}\n"), "hosts[0].address = (missing): is required");
  EXPECT_EQ(Load("hosts: []\n"), "hosts = (missing): must be a list of 1 to 64 hosts");
  EXPECT_EQ(Load(std::string(kHosts) + "faults:\n  - {kind: melt, process: \"agent:2\", at_s: 30}\n"),
            "faults[0].kind = melt: must be loss, cut, kill, stop, pause or leave");
  EXPECT_EQ(Load(std::string(kHosts) + "faults:\n  - {kind: kill, process: \"agent:2\"}\n"), "faults[0].at_s = (missing): is required");
  EXPECT_EQ(Load(std::string(kHosts) + "faults:\n  - {kind: pause, process: \"agent:2\", at_s: 5}\n"),
            "faults[0].resume_after_wall_s = (missing): a pause must end: must be > 0 wall seconds");
  EXPECT_EQ(Load(std::string(kHosts) + "faults:\n  - {kind: loss, between: [auv1, shore], share: 1.5}\n"),
            "faults[0].share = 1.5: must be in (0, 1]");
  EXPECT_EQ(Load(std::string(kHosts) + "faults:\n  - {kind: cut, between: [auv1, sim]}\n"),
            "faults[0].between = sim: runs the simulator, whose links stay lossless");
  EXPECT_EQ(Load(std::string(kHosts) + "faults:\n  - {kind: loss, between: [auv1, shore], share: .nan}\n"),
            "faults[0].share = .nan: must be a finite number");
}

// A host's links: ip or acoustic, with the scenario's modems only; the
// simulator then gets the vehicles on IP.
TEST(FleetFile, HostsMarkTheirVehiclesLinksIpOrAcoustic) {
  const std::string hosts =
      "hosts:\n"
      "  - {name: sim, kind: netns, runs: [sim]}\n"
      "  - {name: auv1, kind: netns, links: acoustic, runs: [\"agent:1\"]}\n"
      "  - {name: asv, kind: netns, links: ip, runs: [\"agent:2\", \"agent:3\"]}\n"
      "  - {name: shore, kind: netns, runs: [fieldserver]}\n";
  EXPECT_EQ(Load(hosts), "accepted");
  EXPECT_EQ(Load("hosts:\n  - {name: sim, links: radio, runs: [sim]}\n"), "hosts[0].links = radio: must be ip or acoustic");
  EXPECT_EQ(Load("hosts:\n  - {name: sim, links: ip, runs: [sim]}\n"),
            "hosts[0].links = ip: only for a host that runs agents (the vehicles' links)");
  char name[] = "/tmp/auvmap-fleet-XXXXXX";
  const int fd = mkstemp(name);
  ASSERT_GE(fd, 0);
  close(fd);
  std::ofstream(name) << "scenario: " << SourceDir() << "/tests/data/fleet3.yaml\n" << hosts;
  const Fleet f = LoadFleet(name);
  std::remove(name);
  Scenario s = LoadScenario(f.scenario);
  try {
    IpVehicles(f, s);
    ADD_FAILURE() << "a mark without modems was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "hosts[1].links = acoustic: needs acoustic modems in the scenario (comms.modem of "
                                     "fleet3): without them every link is IP");
  }
  s.comms.enabled = true;
  s.comms.modem.enabled = true;
  EXPECT_EQ(IpVehicles(f, s), "2,3");
  s.comms.ip_vehicles = {1};  // the hosts' marks replace the scenario's
  EXPECT_EQ(IpVehicles(f, s), "2,3");
  Fleet unmarked = f;
  for (auto& h : unmarked.hosts) h.links.clear();
  EXPECT_EQ(IpVehicles(unmarked, s), "");  // the scenario's hold
  Fleet all_acoustic = f;
  all_acoustic.hosts[2].links = "acoustic";
  EXPECT_EQ(IpVehicles(all_acoustic, s), "none");
}

}  // namespace
}  // namespace auvmap::tools
