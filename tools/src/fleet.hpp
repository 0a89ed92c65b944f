#pragma once
/// \file
/// `auvmap fleet FLEET.yaml`: the processes of one mission placed on named
/// hosts. Two kinds of host:
///
/// - netns: a test host on this machine, a network namespace the command
///   creates, with its own address on a bridge (in a namespace of its own,
///   so the machine's own network is untouched); removed at the end, also
///   after Ctrl-C or a failure.
/// - ssh: a real computer (a vehicle's, the shore station's), reached with
///   ssh, with auvmap installed under its prefix; the command prints and
///   runs the command lines there (`--dry-run` only prints).
///
/// The fleet file:
///
///     scenario: ../scenarios/vortex.yaml   # relative to the fleet file
///     discovery: multicast                 # or unicast (initial peers), or server
///     discovery_server: {host: shore, port: 11811}   # discovery: server (default: the field server's host)
///     security: certs                      # DDS Security on (`auvmap certs` wrote it)
///     netns: {subnet: 10.231.0, block_multicast: false}
///     hosts:
///       - {name: sim, kind: netns, runs: [sim]}
///       - {name: auv1, kind: netns, address: 10.231.0.11, runs: ["agent:1"]}
///       - {name: asv2, kind: netns, links: ip, runs: ["agent:2"]}   # with modems: on IP
///       - {name: shore, kind: ssh, ssh: ops@10.0.0.5, address: 10.0.0.5,
///          prefix: /opt/auvmap, runs: [fieldserver]}
///     faults:                               # netns hosts only
///       - {kind: loss, between: [auv1, auv2], share: 0.3}
///       - {kind: cut, between: [auv1, "*"], from_s: 20, until_s: 80}
///       - {kind: kill, process: "agent:2", at_s: 30, restart_after_wall_s: 2}
///       - {kind: kill, process: fieldserver, at_s: 40, restart_after_wall_s: 2}
///       - {kind: pause, process: "agent:1", at_s: 50, resume_after_wall_s: 6}
///       - {kind: stop, process: "agent:3", at_s: 60}
///
/// Every vehicle of the fleet (the scenario's first --agents N) has exactly
/// one agent; at most one simulator (none: the vehicles' own navigation and
/// sensors publish) and one field server. The DDS profile is deploy/'s
/// dds-multicast.xml, or for unicast a copy of dds-unicast.xml with every
/// host's address as an initial peer, or for server a copy of
/// dds-discovery-server.xml with the server's address and port, written to
/// the results directory. With a discovery server the command starts Fast
/// DDS's (fast-discovery-server, of fastdds-tools) on its host before the
/// mission and stops it after.

#include <ostream>
#include <string>
#include <vector>

#include "auvmap/common/scenario.hpp"
#include "launch.hpp"

namespace auvmap::tools {

struct FleetHost {
  std::string name;
  std::string kind;     ///< netns | ssh
  std::string address;  ///< IPv4
  std::string ssh;      ///< ssh destination (ssh hosts)
  std::string prefix = "/opt/auvmap";  ///< ssh hosts: where auvmap is installed
  std::vector<std::string> runs;       ///< sim, fieldserver, agent:<id>
  /// With the scenario's modems: whether its vehicles' links are `ip` (the
  /// full-rate path always up to the other ip hosts and the shore) or
  /// `acoustic` (IP only at the surface or in a full-link window); empty:
  /// as the scenario's comms.ip_vehicles say.
  std::string links;
};

/// A fault on the links between two netns hosts, both directions, over a
/// window of simulated time: `loss` drops a share of the packets at random
/// (nftables numgen), `cut` drops them all (a partition). `b` = "*" is every
/// host but `a` and the simulator's (a vehicle cut off from the fleet). The
/// simulator's links stay lossless: it stands in for each vehicle's own
/// navigation and sensors.
struct FleetFault {
  std::string kind;  ///< loss | cut
  std::string a, b;
  double share = 1.0;
  double from_s = 0.0, until_s = 1e300;
};

// Process faults (kill, stop, pause) are the launcher's ProcessFault, on
// processes of netns hosts: see launch.hpp.

struct Fleet {
  std::string path;      ///< of the fleet file
  std::string scenario;  ///< resolved against the fleet file's folder
  std::string discovery = "multicast";  ///< multicast | unicast | server
  std::string discovery_host;  ///< discovery: server: the host that runs it (default: the field server's)
  int discovery_port = 11811;
  /// DDS Security on: the directory of `auvmap certs` (resolved against the
  /// fleet file's folder; ssh hosts read their copy in /etc/auvmap/certs).
  std::string security;
  std::string subnet = "10.231.0";  ///< netns hosts without an address get subnet.(10 + index)
  bool block_multicast = false;     ///< netns: drop multicast (to prove unicast discovery)
  std::vector<FleetHost> hosts;
  std::vector<FleetFault> faults;
  std::vector<ProcessFault> process_faults;  ///< process names as the launcher's (auvmap-agent-<id>)
};

/// \throws InputError naming the field, the value and the rule.
Fleet LoadFleet(const std::string& path);

/// The simulator's --ip-vehicles from the hosts' `links` (empty when no
/// host is marked: the scenario's comms.ip_vehicles hold): the scenario's
/// list, with the vehicles of hosts marked ip added and those of hosts
/// marked acoustic taken out; "none" when none is left.
/// \throws InputError for a mark where the scenario has no modems.
std::string IpVehicles(const Fleet& f, const Scenario& s);

struct FleetOptions {
  std::string fleet;
  std::string deploy_dir;  ///< the DDS profiles (default: beside the launcher or the source tree)
  RunOptions run;          ///< scenario, transport, placement and dry_run are set from the fleet
};

int RunFleet(const FleetOptions& o, std::ostream& log);

}  // namespace auvmap::tools
