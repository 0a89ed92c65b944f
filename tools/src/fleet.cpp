#include "fleet.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <chrono>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "auvmap/common/comms.hpp"
#include "auvmap/common/config_files.hpp"
#include "auvmap/common/yaml_reader.hpp"
#include "mission_plan.hpp"

#include "auvmap/common/demand.hpp"
#include "auvmap/common/scenario.hpp"

namespace auvmap::tools {
namespace fs = std::filesystem;

namespace {

[[noreturn]] void Fail(const std::string& field, const std::string& value, const std::string& rule) {
  throw InputError(field + " = " + value + ": " + rule);
}

bool IsIpv4(const std::string& a) {
  std::istringstream in(a);
  std::string part;
  int n = 0;
  while (std::getline(in, part, '.')) {
    if (part.empty() || part.size() > 3 || part.find_first_not_of("0123456789") != std::string::npos) return false;
    if (std::stoi(part) > 255) return false;
    ++n;
  }
  return n == 4 && a.back() != '.';
}

// This run's prefix of every name it gives the kernel (namespaces, veths),
// so concurrent runs never meet.
std::string LabToken() { return "am" + std::to_string(getpid() % 100000); }
std::string NetnsName(const FleetHost& h) { return LabToken() + "-" + h.name; }
bool RunsSim(const FleetHost& h) { return std::find(h.runs.begin(), h.runs.end(), "sim") != h.runs.end(); }

// Network namespaces joined by veth pairs to a bridge that lives in a
// namespace of its own; everything is removed by the destructor.
class NetnsLab {
 public:
  NetnsLab(const std::vector<const FleetHost*>& hosts, bool block_multicast, bool with_faults, int server_port,
           std::ostream& log)
      : log_(log), with_faults_(with_faults), server_port_(server_port) {
    token_ = LabToken();
    sw_ = token_ + "-sw";
    Ip({"netns", "add", sw_});
    made_.push_back(sw_);
    InNs(sw_, {"link", "set", "lo", "up"});
    InNs(sw_, {"link", "add", "br0", "type", "bridge"});
    InNs(sw_, {"link", "set", "br0", "up"});
    int i = 0;
    for (const FleetHost* h : hosts) {
      const std::string ns = NetnsName(*h);
      const std::string a = token_ + "a" + std::to_string(i), b = token_ + "b" + std::to_string(i);
      ++i;
      Ip({"netns", "add", ns});
      made_.push_back(ns);
      Ip({"link", "add", a, "type", "veth", "peer", "name", b});
      Ip({"link", "set", a, "netns", ns});
      Ip({"link", "set", b, "netns", sw_});
      InNs(sw_, {"link", "set", b, "master", "br0"});
      InNs(sw_, {"link", "set", b, "up"});
      InNs(ns, {"link", "set", "lo", "up"});
      InNs(ns, {"link", "set", a, "name", "eth0"});
      InNs(ns, {"addr", "add", h->address + "/24", "dev", "eth0"});
      InNs(ns, {"link", "set", "eth0", "up"});
      InNs(ns, {"route", "add", "224.0.0.0/4", "dev", "eth0"});
      if (block_multicast || with_faults) {
        Nft(ns, {"add", "table", "inet", "auvmap"});
        Nft(ns, {"add", "chain", "inet", "auvmap", "out", "{ type filter hook output priority 0; }"});
      }
      CountTraffic(ns);
    }
    block_multicast_ = block_multicast;
    for (const FleetHost* h : hosts) SetRules(*h, {});
  }

  /// Replaces the host's outgoing drop rules: (destination address, share
  /// dropped) pairs, plus the multicast block when the lab has it.
  /// With `budget` (bytes/s > 0), what the host sends to the `limited`
  /// addresses beyond that rate is dropped too. One nft transaction.
  void SetRules(const FleetHost& h, const std::vector<std::pair<std::string, double>>& drops,
                double budget = 0.0, const std::vector<std::string>& limited = {}) {
    if (!block_multicast_ && !with_faults_) return;
    std::string script = "flush chain inet auvmap out\n";
    if (block_multicast_) script += "add rule inet auvmap out ip daddr 224.0.0.0/4 drop\n";
    for (const auto& [addr, share] : drops) {
      script += "add rule inet auvmap out ip daddr " + addr;
      if (share < 1.0)  // a share at random, in thousandths
        script += " numgen random mod 1000 < " + std::to_string(std::lround(share * 1000.0));
      script += " drop\n";
    }
    if (budget > 0.0 && !limited.empty()) {
      std::string set;
      for (const auto& a : limited) set += (set.empty() ? "" : ", ") + a;
      script += "add rule inet auvmap out ip daddr { " + set + " } limit rate over " +
                std::to_string(std::max<long>(1, std::lround(budget))) + " bytes/second drop\n";
    }
    const std::string cmd = "ip netns exec '" + NetnsName(h) + "' nft -f - 2>&1";
    std::FILE* nft = popen(cmd.c_str(), "w");
    if (nft == nullptr || std::fputs(script.c_str(), nft) < 0 || pclose(nft) != 0)
      throw std::runtime_error("auvmap fleet: setting the nftables rules failed: " + cmd + " with\n" + script);
  }
  /// What each host has sent (after the fault rules' drops): UDP packets
  /// and bytes of DDS discovery (the RTPS metatraffic ports, even offsets
  /// from the domain's base port, and a discovery server's port) and of
  /// data (odd offsets), by host name.
  nlohmann::json Traffic(const std::vector<const FleetHost*>& hosts) const {
    nlohmann::json out = nlohmann::json::object();
    for (const FleetHost* h : hosts) {
      const std::string cmd = "ip netns exec '" + NetnsName(*h) + "' nft list counters table inet auvmap_count 2>&1";
      std::FILE* p = popen(cmd.c_str(), "r");
      if (p == nullptr) continue;
      std::string text;
      char buf[512];
      while (std::fgets(buf, sizeof buf, p)) text += buf;
      pclose(p);
      nlohmann::json host;
      for (const char* name : {"discovery", "data"}) {
        const auto at = text.find(std::string("counter ") + name + " ");
        long long packets = -1, bytes = -1;
        if (at != std::string::npos)
          std::sscanf(text.c_str() + text.find("packets", at), "packets %lld bytes %lld", &packets, &bytes);
        host[name] = {{"packets", packets}, {"bytes", bytes}};
      }
      out[h->name] = host;
    }
    return out;
  }

  ~NetnsLab() {
    for (auto it = made_.rbegin(); it != made_.rend(); ++it) {
      const std::string cmd = "ip netns del '" + *it + "' 2>/dev/null";
      if (std::system(cmd.c_str()) != 0) log_ << "auvmap fleet: could not remove network namespace " << *it << "\n";
    }
  }
  NetnsLab(const NetnsLab&) = delete;
  NetnsLab& operator=(const NetnsLab&) = delete;


 private:
  void Run(const std::vector<std::string>& argv) {
    std::string cmd;
    for (const auto& a : argv) cmd += "'" + a + "' ";
    cmd += "2>&1";
    if (std::system(cmd.c_str()) != 0)
      throw std::runtime_error("auvmap fleet: setting up the test network failed: " + cmd +
                               " (network namespaces need root: run as root or with CAP_NET_ADMIN)");
  }
  void Ip(std::vector<std::string> args) {
    args.insert(args.begin(), "ip");
    Run(args);
  }
  void Nft(const std::string& ns, std::vector<std::string> args) {
    args.insert(args.begin(), {"ip", "netns", "exec", ns, "nft"});
    Run(args);
  }
  /// Two counters of what the host sends (Traffic()), after the drops.
  /// RTPS ports are 7400 + 250 x domain + 10 + 2 x participant for
  /// discovery, + 11 + 2 x participant for data (+ 0 and + 1 multicast): an
  /// even port is discovery's; a discovery server listens on its own port.
  void CountTraffic(const std::string& ns) {
    const std::string script = "table inet auvmap_count {\n  counter discovery { }\n  counter data { }\n"
                               "  chain out {\n    type filter hook output priority 10;\n"
                               "    udp dport " + std::to_string(server_port_) + " counter name \"discovery\" accept\n"
                               "    udp dport & 1 == 0 counter name \"discovery\" accept\n"
                               "    meta l4proto udp counter name \"data\"\n  }\n}\n";
    const std::string cmd = "ip netns exec '" + ns + "' nft -f - 2>&1";
    std::FILE* nft = popen(cmd.c_str(), "w");
    if (nft == nullptr || std::fputs(script.c_str(), nft) < 0 || pclose(nft) != 0)
      throw std::runtime_error("auvmap fleet: setting the traffic counters failed: " + cmd);
  }
  void InNs(const std::string& ns, std::vector<std::string> args) {
    args.insert(args.begin(), {"ip", "-n", ns});
    Run(args);
  }
  std::ostream& log_;
  bool with_faults_ = false, block_multicast_ = false;
  int server_port_ = 11811;  // a discovery server's, counted as discovery
  std::string token_, sw_;
  std::vector<std::string> made_;
};

std::string FindDeploy(const std::string& option) {
  if (!option.empty()) return option;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec).parent_path();
  for (const fs::path& d : {self.parent_path() / "share/auvmap/deploy", self.parent_path().parent_path().parent_path() / "deploy"})
    if (fs::exists(d / "dds-multicast.xml")) return d.string();
  throw InputError("cannot find deploy/dds-multicast.xml (pass --deploy-dir)");
}

std::string DiscoveryServerProfile(const std::string& template_path, const std::string& address, int port) {
  std::ifstream in(template_path);
  if (!in) throw InputError("cannot read " + template_path);
  std::stringstream buf;
  buf << in.rdbuf();
  std::string xml = buf.str();
  // The server's locator: the one address and port of the RemoteServer.
  const auto server = xml.find("<RemoteServer");
  const auto a = xml.find("<address>", server), b = xml.find("</address>", server);
  const auto p = xml.find("<port>", server), q = xml.find("</port>", server);
  if (server == std::string::npos || a == std::string::npos || b == std::string::npos || p == std::string::npos ||
      q == std::string::npos || !(a < b && b < p && p < q))
    throw InputError(template_path + ": no RemoteServer address and port to fill");
  return xml.substr(0, a) + "<address>" + address + xml.substr(b, p - b) + "<port>" + std::to_string(port) + xml.substr(q);
}

std::string UnicastProfile(const std::string& template_path, const std::vector<std::string>& addresses,
                           int per_host) {
  std::ifstream in(template_path);
  if (!in) throw InputError("cannot read " + template_path);
  std::stringstream buf;
  buf << in.rdbuf();
  std::string xml = buf.str();
  const std::string open = "<initialPeersList>", close = "</initialPeersList>";
  const auto a = xml.find(open), b = xml.find(close);
  if (a == std::string::npos || b == std::string::npos) throw InputError(template_path + ": no initialPeersList to fill");
  std::string peers = open + "\n";
  for (const auto& addr : addresses)
    peers += "            <locator><udpv4><address>" + addr + "</address></udpv4></locator>\n";
  peers += "          ";
  xml = xml.substr(0, a) + peers + xml.substr(b);
  // Each address is tried at the ports of its first participants only
  // (Fast DDS: 4): two hosts' fifth processes would never meet.
  const std::string type = "<type>UDPv4</type>";
  const auto t = xml.find(type);
  if (t == std::string::npos) throw InputError(template_path + ": no UDPv4 transport to give the hosts' port range");
  if (xml.find("<maxInitialPeersRange>") == std::string::npos)
    xml.insert(t + type.size(), "\n        <maxInitialPeersRange>" + std::to_string(per_host) + "</maxInitialPeersRange>");
  return xml;
}

}  // namespace

namespace {

// The fleet file's sections, each read by the strict reader (unknown and
// duplicate keys refused, every message naming the field).
void ReadNetns(yaml::Section n, Fleet& f) {
  f.subnet = n.String("subnet", f.subnet);
  if (!IsIpv4(f.subnet + ".1")) Fail(n.P("subnet"), f.subnet, "must be the first three numbers of an IPv4 address");
  f.block_multicast = n.Boolean("block_multicast", f.block_multicast);
  n.Done();
}

FleetHost ReadHost(yaml::Section h, std::size_t index, const Fleet& f) {
  FleetHost host;
  host.name = h.RequiredString("name");
  if (host.name.empty() || host.name.size() > 12 ||
      host.name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789-") != std::string::npos)
    Fail(h.P("name"), host.name, "must be 1 to 12 characters of a-z, 0-9 and -");
  host.kind = h.String("kind", "netns");
  if (host.kind != "netns" && host.kind != "ssh") Fail(h.P("kind"), host.kind, "must be netns or ssh");
  host.address = host.kind == "ssh" ? h.RequiredString("address")
                                    : h.String("address", f.subnet + "." + std::to_string(10 + index));
  if (!IsIpv4(host.address)) Fail(h.P("address"), host.address, "must be an IPv4 address");
  if (host.kind == "netns" && host.address.rfind(f.subnet + ".", 0) != 0)
    Fail(h.P("address"), host.address, "must lie in the netns subnet " + f.subnet + ".0/24");
  host.ssh = host.kind == "ssh" ? h.RequiredString("ssh") : h.String("ssh", "");
  host.prefix = h.String("prefix", host.prefix);
  const std::vector<YAML::Node> runs = h.List("runs");
  if (runs.empty()) Fail(h.P("runs"), "(missing)", "must list what runs there");
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const std::string where = h.P("runs") + "[" + std::to_string(r) + "]";
    const std::string v = runs[r].IsScalar() ? runs[r].Scalar() : yaml::Section::Text(runs[r]);
    const bool agent = v.rfind("agent:", 0) == 0 && v.size() > 6 &&
                       v.find_first_not_of("0123456789", 6) == std::string::npos && v.size() <= 11;
    if (!runs[r].IsScalar() || (v != "sim" && v != "fieldserver" && !agent))
      Fail(where, v, "must be sim, fieldserver or agent:<vehicle id>");
    host.runs.push_back(v);
  }
  host.links = h.String("links", "");
  if (h.Has("links")) {
    if (host.links != "ip" && host.links != "acoustic") Fail(h.P("links"), host.links, "must be ip or acoustic");
    if (std::none_of(host.runs.begin(), host.runs.end(), [](const std::string& r) { return r.rfind("agent:", 0) == 0; }))
      Fail(h.P("links"), host.links, "only for a host that runs agents (the vehicles' links)");
  }
  h.Done();
  return host;
}

// kill, stop, pause and leave: a process of a netns host, on the simulated clock.
ProcessFault ReadProcessFault(yaml::Section n, const std::string& kind, const Fleet& f) {
  const char* after = kind == "kill" ? "restart_after_wall_s" : "resume_after_wall_s";
  ProcessFault p;
  p.kind = kind;
  const std::string runs = n.RequiredString("process");
  const auto it = std::find_if(f.hosts.begin(), f.hosts.end(), [&](const FleetHost& h) {
    return std::find(h.runs.begin(), h.runs.end(), runs) != h.runs.end();
  });
  if (runs == "sim") Fail(n.P("process"), runs, "the simulator stands in for the vehicles: fault an agent or the field server");
  if (it == f.hosts.end()) Fail(n.P("process"), runs, "must be run by a host of the fleet (agent:<id> or fieldserver)");
  if (it->kind != "netns") Fail(n.P("process"), runs, "must run on a netns host (faults are injected there)");
  p.process = runs == "fieldserver" ? "auvmap-fieldserver" : "auvmap-agent-" + runs.substr(6);
  if (!n.Has("at_s")) Fail(n.P("at_s"), "(missing)", "is required");
  p.at_s = n.Number("at_s", -1.0);
  const bool timed = kind == "kill" || kind == "pause";
  const bool given = timed && n.Has(after);
  p.after_wall_s = timed ? n.Number(after, -1.0) : -1.0;
  if (const auto bad = CheckProcessFault(p)) {
    const std::string key = bad->field == "after_wall_s" ? std::string(after) : bad->field;
    Fail(n.P(key), bad->field == "kind" ? kind : (key == after && !given ? "(missing)" : internal::FormatNumber(
                                                                                              bad->field == "at_s" ? p.at_s : p.after_wall_s)),
         bad->rule);
  }
  if (kind == "kill" && given && !(p.after_wall_s >= 0.0))
    Fail(n.P(after), internal::FormatNumber(p.after_wall_s), "must be >= 0 wall seconds (leave it out: never restarted)");
  n.Done();
  return p;
}

// loss and cut: the links between two netns hosts over a window of simulated time.
FleetFault ReadLinkFault(yaml::Section n, const std::string& kind, const Fleet& f) {
  FleetFault x;
  x.kind = kind;
  const std::vector<YAML::Node> b = n.List("between");
  if (b.size() != 2 || !b[0].IsScalar() || !b[1].IsScalar())
    Fail(n.P("between"), b.empty() ? "(missing)" : "a list of " + std::to_string(b.size()), "must name two hosts");
  x.a = b[0].Scalar();
  x.b = b[1].Scalar();
  auto netns_host = [&](const std::string& name, bool star) {
    if (star && name == "*") return;
    const auto it = std::find_if(f.hosts.begin(), f.hosts.end(), [&](const FleetHost& h) { return h.name == name; });
    if (it == f.hosts.end()) Fail(n.P("between"), name, "must be a host of the fleet");
    if (it->kind != "netns") Fail(n.P("between"), name, "must be a netns host (faults are injected there)");
    if (RunsSim(*it)) Fail(n.P("between"), name, "runs the simulator, whose links stay lossless");
  };
  netns_host(x.a, false);
  netns_host(x.b, true);
  if (x.a == x.b) Fail(n.P("between"), x.a, "must name two different hosts");
  const bool given = n.Has("share");
  x.share = n.Number("share", x.kind == "cut" ? 1.0 : -1.0);
  if (x.kind == "cut" && x.share != 1.0) Fail(n.P("share"), internal::FormatNumber(x.share), "a cut drops everything (1)");
  if (!(x.share > 0.0 && x.share <= 1.0))
    Fail(n.P("share"), given ? internal::FormatNumber(x.share) : "(missing)", "must be in (0, 1]");
  x.from_s = n.Number("from_s", 0.0);
  x.until_s = n.Number("until_s", 1e300);
  if (!(x.from_s >= 0.0 && x.until_s > x.from_s))
    Fail(n.P("until_s"), internal::FormatNumber(x.until_s), "must be after from_s (" + internal::FormatNumber(x.from_s) + ")");
  n.Done();
  return x;
}

void ReadDiscoveryServer(yaml::Section n, Fleet& f) {
  f.discovery_host = n.String("host", "");
  if (n.Has("host") && f.discovery_host.empty()) Fail(n.P("host"), "(empty)", "must name one of the hosts");
  f.discovery_port = n.Integer("port", f.discovery_port);
  if (f.discovery_port < 1024 || f.discovery_port > 65535)
    Fail(n.P("port"), std::to_string(f.discovery_port), "must be in [1024, 65535]");
  n.Done();
}

/// The discovery server's host: the one named, else the field server's.
void PlaceDiscoveryServer(Fleet& f) {
  if (f.discovery_host.empty()) {
    for (const FleetHost& h : f.hosts)
      if (std::find(h.runs.begin(), h.runs.end(), "fieldserver") != h.runs.end()) f.discovery_host = h.name;
    if (f.discovery_host.empty()) Fail("discovery_server.host", "(none)", "must be given when no host runs the field server");
    return;
  }
  for (const FleetHost& h : f.hosts)
    if (h.name == f.discovery_host) return;
  Fail("discovery_server.host", f.discovery_host, "must name one of the hosts");
}

void ReadFaults(yaml::Section& root, Fleet& f) {
  const std::vector<YAML::Node> faults = root.List("faults");
  if (faults.size() > 256) Fail("faults", "a list of " + std::to_string(faults.size()), "must hold at most 256 faults");
  for (std::size_t i = 0; i < faults.size(); ++i) {
    yaml::Section n(faults[i], "faults[" + std::to_string(i) + "]", "fleet file");
    const std::string kind = n.RequiredString("kind");
    if (kind == "kill" || kind == "stop" || kind == "pause" || kind == "leave")
      f.process_faults.push_back(ReadProcessFault(std::move(n), kind, f));
    else if (kind == "loss" || kind == "cut")
      f.faults.push_back(ReadLinkFault(std::move(n), kind, f));
    else
      Fail(n.P("kind"), kind, "must be loss, cut, kill, stop, pause or leave");
  }
}

}  // namespace

Fleet LoadFleet(const std::string& path) try {
  yaml::Section root = yaml::LoadYamlFile(path, "fleet file");
  Fleet f;
  f.path = path;
  const std::string scenario = root.RequiredString("scenario");
  f.scenario = (fs::path(path).parent_path() / scenario).lexically_normal().string();
  f.discovery = root.String("discovery", f.discovery);
  if (f.discovery != "multicast" && f.discovery != "unicast" && f.discovery != "server")
    Fail("discovery", f.discovery, "must be multicast, unicast or server");
  const bool server_given = root.Has("discovery_server");
  if (server_given && f.discovery != "server") Fail("discovery_server", "(given)", "needs discovery: server");
  if (server_given) ReadDiscoveryServer(root.Sub("discovery_server"), f);
  if (root.Has("security")) {
    const std::string dir = root.String("security", "");
    if (dir.empty()) Fail("security", dir, "must name the directory `auvmap certs` wrote");
    f.security = (fs::path(path).parent_path() / dir).lexically_normal().string();
  }
  ReadNetns(root.Sub("netns"), f);
  const std::vector<YAML::Node> hosts = root.List("hosts");
  if (hosts.empty() || hosts.size() > 64)
    Fail("hosts", hosts.empty() ? "(missing)" : "a list of " + std::to_string(hosts.size()), "must be a list of 1 to 64 hosts");
  std::set<std::string> names, addresses;
  for (std::size_t i = 0; i < hosts.size(); ++i) {
    FleetHost host = ReadHost(yaml::Section(hosts[i], "hosts[" + std::to_string(i) + "]", "fleet file"), i, f);
    if (!names.insert(host.name).second) Fail("hosts[" + std::to_string(i) + "].name", host.name, "must be unique");
    if (!addresses.insert(host.address).second)
      Fail("hosts[" + std::to_string(i) + "].address", host.address, "must be unique");
    f.hosts.push_back(std::move(host));
  }
  ReadFaults(root, f);
  root.Done();
  if (f.discovery == "server") PlaceDiscoveryServer(f);
  if (f.discovery == "server" && !f.security.empty())
    Fail("discovery", f.discovery,
         "cannot go with security (Fast DDS's discovery server holds no identity of the fleet, so secure participants "
         "refuse it): use multicast or unicast");
  return f;
} catch (const YAML::Exception& e) {  // a node of the wrong kind where a value was read
  throw InputError("fleet file '" + path + "': " + e.what());
}

std::string IpVehicles(const Fleet& f, const Scenario& s) {
  std::vector<int> ip = s.comms.ip_vehicles;
  bool marked = false;
  for (std::size_t i = 0; i < f.hosts.size(); ++i) {
    const FleetHost& h = f.hosts[i];
    if (h.links.empty()) continue;
    if (!s.comms.enabled || !s.comms.modem.enabled)
      Fail("hosts[" + std::to_string(i) + "].links", h.links,
           "needs acoustic modems in the scenario (comms.modem of " + s.name + "): without them every link is IP");
    marked = true;
    for (const std::string& r : h.runs) {
      if (r.rfind("agent:", 0) != 0) continue;
      const int id = std::stoi(r.substr(6));
      ip.erase(std::remove(ip.begin(), ip.end(), id), ip.end());
      if (h.links == "ip") ip.push_back(id);
    }
  }
  if (!marked) return "";
  std::sort(ip.begin(), ip.end());
  std::string list;
  for (int id : ip) list += (list.empty() ? "" : ",") + std::to_string(id);
  return list.empty() ? "none" : list;
}

namespace {

std::string ProcessName(const std::string& runs) {
  return runs == "sim" ? "auvmap-sim" : runs == "fieldserver" ? "auvmap-fieldserver" : "auvmap-agent-" + runs.substr(6);
}

/// Every process placed once; every vehicle of the fleet has its agent, and
/// every agent placed is a vehicle of the fleet. Process name -> host.
std::map<std::string, const FleetHost*> PlaceProcesses(const Fleet& f, const Scenario& s) {
  std::map<std::string, const FleetHost*> where;
  for (const auto& h : f.hosts)
    for (const auto& r : h.runs) {
      const std::string name = ProcessName(r);
      if (where.count(name)) Fail("hosts[].runs", r, "runs on " + where[name]->name + " already: each process runs once");
      where[name] = &h;
    }
  for (const auto& v : s.vehicles)
    if (!where.count("auvmap-agent-" + std::to_string(v.id)))
      Fail("hosts[].runs", "agent:" + std::to_string(v.id), "missing: vehicle " + std::to_string(v.id) + " of the fleet needs an agent");
  for (const auto& [name, h] : where)
    if (name.rfind("auvmap-agent-", 0) == 0) {
      const int id = std::stoi(name.substr(13));
      bool known = false;
      for (const auto& v : s.vehicles) known = known || v.id == id;
      if (!known) Fail("hosts[].runs", "agent:" + std::to_string(id), "not a vehicle of the fleet (scenario " + s.name + ")");
    }
  if (!where.count("auvmap-sim") || !where.count("auvmap-fieldserver"))
    Fail("hosts[].runs", "(none)", "this version needs one sim and one fieldserver placed");
  return where;
}

const FleetHost& DiscoveryServerHost(const Fleet& f) {
  for (const FleetHost& h : f.hosts)
    if (h.name == f.discovery_host) return h;
  throw std::logic_error("the discovery server's host " + f.discovery_host + " is not a host of the fleet");
}

/// The DDS profile every process uses: deploy/'s multicast one, or for
/// unicast a copy of the unicast one with every host's address as an
/// initial peer, written to the results directory. Its absolute path.
std::string PrepareProfile(const Fleet& f, const std::string& deploy, const std::string& out, bool dry_run) {
  if (f.discovery == "multicast") return fs::absolute(deploy + "/dds-multicast.xml").string();
  std::string xml, name;
  if (f.discovery == "unicast") {
    std::vector<std::string> addrs;
    for (const auto& h : f.hosts) addrs.push_back(h.address);
    // The most processes on one host, and two more (a restarted process
    // before its old port is free).
    std::size_t most = 0;
    for (const auto& h : f.hosts) most = std::max(most, h.runs.size());
    xml = UnicastProfile(deploy + "/dds-unicast.xml", addrs, std::max(4, static_cast<int>(most) + 2));
    name = "dds-unicast.xml";
  } else {
    xml = DiscoveryServerProfile(deploy + "/dds-discovery-server.xml", DiscoveryServerHost(f).address, f.discovery_port);
    name = "dds-discovery-server.xml";
  }
  // Test hosts share this machine's cores: a start of 64 agents starved
  // some for longer than the profiles' 10 s lease, and the discovery
  // server dropped them. So a large fleet of test hosts leases 60 s (a
  // small one keeps 10 s: a partition longer than the lease is what the
  // repair protocol is tested against).
  std::size_t processes = 0;
  for (const auto& h : f.hosts) processes += h.runs.size();
  const bool lab = processes > 16 &&
                   std::all_of(f.hosts.begin(), f.hosts.end(), [](const FleetHost& h) { return h.kind == "netns"; });
  const std::string open = "<leaseDuration>", close = "</leaseDuration>";
  const auto a = xml.find(open), b = xml.find(close);
  if (lab && a != std::string::npos && b != std::string::npos && a < b)
    xml = xml.substr(0, a + open.size()) + "<sec>60</sec>" + xml.substr(b);
  if (!dry_run) {
    MakeDirectories(out, "--out");
    std::ofstream(out + "/" + name) << xml;
  }
  return fs::absolute(out + "/" + name).string();
}

/// A process that serves the mission (the discovery server): started
/// before it, its output in `log_path`, stopped (SIGTERM, then SIGKILL
/// after 5 s) when this goes.
class Service {
 public:
  Service(const std::vector<std::string>& argv, const std::string& log_path) {
    pid_ = fork();
    if (pid_ < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    if (pid_ == 0) {
      setpgid(0, 0);
      const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        dup2(fd, 1);
        dup2(fd, 2);
        close(fd);
      }
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      execvp(args[0], args.data());
      std::fprintf(stderr, "cannot run %s: %s\n", args[0], std::strerror(errno));
      _exit(127);
    }
  }
  ~Service() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    for (int i = 0; i < 50; ++i) {
      if (waitpid(pid_, nullptr, WNOHANG) == pid_) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
  Service(const Service&) = delete;
  Service& operator=(const Service&) = delete;
  /// False when it has exited already (its log says why).
  bool Running() {
    if (pid_ > 0 && waitpid(pid_, nullptr, WNOHANG) == pid_) pid_ = -1;  // reaped: not to be signalled
    return pid_ > 0;
  }

 private:
  pid_t pid_ = -1;
};

/// A process's command line on its host: `ip netns exec` on a netns host;
/// on an ssh host the installed binaries, scenarios and vehicle files under
/// the host's prefix, results and journals under /var/lib/auvmap.
std::vector<std::string> OnHost(const FleetHost& h, const Fleet& f, const std::vector<std::string>& argv,
                                const std::string& local_prefix) {
  if (h.kind == "netns") {
    std::vector<std::string> a = {"/usr/sbin/ip", "netns", "exec", NetnsName(h)};
    if (!fs::exists(a[0])) a[0] = "/sbin/ip";
    a.insert(a.end(), argv.begin(), argv.end());
    return a;
  }
  std::vector<std::string> remote = argv;
  remote[0] = h.prefix + "/bin/" + fs::path(argv[0]).filename().string();
  for (std::size_t i = 1; i + 1 < remote.size(); ++i) {
    const std::string& k = remote[i];
    std::string& v = remote[i + 1];
    if (k == "--scenario") v = h.prefix + "/share/auvmap/scenarios/" + fs::path(v).filename().string();
    if (k == "--vehicles-dir") v = h.prefix + "/share/auvmap/vehicles";
    if (k == "--security") v = "/etc/auvmap/certs";
    if (k == "--journal" || k == "--events" || k == "--out")
      v = "/var/lib/auvmap/" + (v.rfind(local_prefix, 0) == 0 ? v.substr(local_prefix.size() + 1) : fs::path(v).filename().string());
  }
  std::string cmd = "FASTRTPS_DEFAULT_PROFILES_FILE=" + h.prefix + "/share/auvmap/deploy/dds-" +
                    (f.discovery == "server" ? std::string("discovery-server") : f.discovery) + ".xml";
  for (const auto& a : remote) cmd += " '" + a + "'";
  return {"ssh", "-tt", "-o", "BatchMode=yes", h.ssh, cmd};
}

/// Fast DDS's discovery server on its host, listening on the host's
/// address: `fast-discovery-server` is what `fastdds discovery` runs (on
/// an ssh host from the PATH, not the install prefix). On a netns host it
/// runs at nice -10: every participant's discovery goes through it, and
/// the test hosts share this machine's cores. At its fair share (one
/// process of 67 in a 64-agent fleet) it had used 5 s of CPU in the first
/// 94 s, its socket held 7.9 MB of unread announcements and had dropped
/// 21,000, and the agents never matched the simulator (one start in five
/// completed); at nice -10 the mission started within 8 s.
std::vector<std::string> DiscoveryServerLine(const Fleet& f) {
  const FleetHost& h = DiscoveryServerHost(f);
  const std::vector<std::string> argv = {"fast-discovery-server", "-i", "0", "-l", h.address, "-p",
                                         std::to_string(f.discovery_port)};
  if (h.kind == "netns") {
    std::vector<std::string> raised = {"nice", "-n", "-10"};
    raised.insert(raised.end(), argv.begin(), argv.end());
    return OnHost(h, f, raised, "");
  }
  std::string cmd;
  for (const auto& a : argv) cmd += (cmd.empty() ? "" : " ") + a;
  return {"ssh", "-tt", "-o", "BatchMode=yes", h.ssh, cmd};
}

/// The netns hosts' packet rules over the mission: the fleet file's link
/// faults on the simulated clock and the comms model's losses (from the
/// simulator's links.json), combined as independent losses per host and
/// destination, set when they change by 2% or more; each heal (a fault's
/// end) timed until the fleet agrees again on everything taken before it.
class LinkRules {
 public:
  LinkRules(const Fleet& f, const Scenario& s, const RunOptions& run, std::vector<const FleetHost*> netns, NetnsLab& lab,
            std::string out, std::ostream& log)
      : f_(f), s_(s), run_(run), netns_(std::move(netns)), lab_(lab), out_(std::move(out)), log_(log),
        comms_(s.comms.enabled), state_(f.faults.size()), t0_(std::chrono::steady_clock::now()) {
    // Before any process starts, the links at the vehicles' start: an
    // acoustic host must not talk IP while the simulator writes its first
    // table.
    if (!comms_) return;
    std::vector<std::pair<std::uint16_t, Vector3>> at_start;
    for (const auto& v : s.vehicles) at_start.emplace_back(static_cast<std::uint16_t>(v.id), v.start_m);
    for (const auto& [pair, share] : LinkTable::Compute(at_start, s.comms, 0, 0.0).loss)
      comms_loss_[{pair.first, pair.second}] = share;
    Apply(Kept());
  }

  void Tick(const nlohmann::json& progress) {
    const double t = progress.is_object() ? std::max(0.0, progress.value("clock_step", 0.0)) * s_.time_step_s : 0.0;
    bool changed = FollowFaults(t, progress);
    if (comms_) changed = ReadLinks() || changed;
    if (!changed && rules_set_) return;
    Apply(Kept());
  }

  /// summary.json's faults, with each heal's time to agreement.
  void Annotate(nlohmann::json& summary) const {
    nlohmann::json list = nlohmann::json::array();
    for (std::size_t i = 0; i < f_.faults.size(); ++i) {
      const FleetFault& x = f_.faults[i];
      nlohmann::json j = {{"kind", x.kind}, {"between", {x.a, x.b}}, {"share", x.share}, {"from_s", x.from_s}};
      if (x.until_s < 1e299) j["until_s"] = x.until_s;
      if (state_[i].heal_wall >= 0.0)
        j["heal_to_agreement_wall_s"] = state_[i].agreed_wall >= 0.0
                                            ? nlohmann::json(state_[i].agreed_wall - state_[i].heal_wall)
                                            : nlohmann::json(nullptr);
      list.push_back(j);
    }
    summary["faults"] = list;
  }

 private:
  struct FaultState {
    bool active = false;
    double heal_wall = -1.0, agreed_wall = -1.0, heal_sim = 0.0;
  };
  using Keep = std::map<std::string, std::map<std::string, double>>;  // host -> address -> share kept

  double wall() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }
  const FleetHost& host(const std::string& name) const {
    return *std::find_if(f_.hosts.begin(), f_.hosts.end(), [&](const FleetHost& h) { return h.name == name; });
  }
  static int IdOf(const std::string& runs) { return runs == "fieldserver" ? 65535 : std::stoi(runs.substr(6)); }

  /// Each fault begins and ends on the simulated clock; agreement counts
  /// once the field server hears every agent again. True when one changed.
  bool FollowFaults(double t, const nlohmann::json& progress) {
    bool changed = false;
    for (std::size_t i = 0; i < f_.faults.size(); ++i) {
      const bool now = t >= f_.faults[i].from_s && t < f_.faults[i].until_s;
      if (now != state_[i].active) {
        changed = true;
        state_[i].active = now;
        if (!now) {
          state_[i].heal_wall = wall();
          state_[i].heal_sim = t;
        }
        log_ << "auvmap fleet: t = " << t << " s: " << f_.faults[i].kind << " between " << f_.faults[i].a << " and "
             << f_.faults[i].b << (now ? " begins" : " ends") << "\n";
      }
      if (state_[i].heal_wall >= 0.0 && state_[i].agreed_wall < 0.0 && progress.is_object() &&
          progress.value("agents_heard", 0) >= static_cast<int>(s_.vehicles.size()) &&
          progress.value("agreed_through_s", 0.0) >= state_[i].heal_sim)
        state_[i].agreed_wall = wall();
    }
    return changed;
  }

  /// The comms model's table as the simulator last wrote it: (from, to) ->
  /// share, per process id (65535: the field server). True when it changed.
  bool ReadLinks() {
    std::ifstream in(out_ + "/links.json");
    if (!in) return false;
    try {
      const nlohmann::json j = nlohmann::json::parse(in);
      std::map<std::pair<int, int>, double> next;
      for (const auto& l : j.at("links")) next[{l.at(0).get<int>(), l.at(1).get<int>()}] = l.at(2).get<double>();
      comms_budget_ = j.value("bandwidth_bytes_s", 0.0);
      const bool changed = next != comms_loss_;
      comms_loss_ = std::move(next);
      return changed;
    } catch (const nlohmann::json::exception&) {
      return false;  // being replaced: the next tick reads it
    }
  }

  /// Per host and destination, the share kept: the active faults and the
  /// comms model (between hosts, the worst link of the processes they
  /// run; the simulator's host keeps its links).
  Keep Kept() {
    Keep keep;
    auto lose = [&](const std::string& from, const std::string& to_addr, double share) {
      auto [it, fresh] = keep[from].try_emplace(to_addr, 1.0);
      it->second *= 1.0 - share;
    };
    for (std::size_t i = 0; i < f_.faults.size(); ++i) {
      if (!state_[i].active) continue;
      const FleetFault& x = f_.faults[i];
      std::vector<std::string> others = {x.b};
      if (x.b == "*") {
        others.clear();
        for (const auto& h : f_.hosts)
          if (h.name != x.a && h.kind == "netns" && !RunsSim(h)) others.push_back(h.name);
      }
      for (const auto& o2 : others) {
        lose(x.a, host(o2).address, x.share);
        lose(o2, host(x.a).address, x.share);
      }
    }
    limited_.clear();
    for (const FleetHost* a : netns_)
      for (const FleetHost* b : netns_) {
        if (!comms_ || a == b || RunsSim(*a) || RunsSim(*b)) continue;
        limited_[a->name].push_back(b->address);
        double worst = 0.0;
        for (const auto& ra : a->runs)
          for (const auto& rb : b->runs) {
            const auto it = comms_loss_.find({IdOf(ra), IdOf(rb)});
            if (it != comms_loss_.end()) worst = std::max(worst, it->second);
          }
        if (worst > 0.0) lose(a->name, b->address, worst);
      }
    return keep;
  }

  /// Shares in steps of 2%, so rules change as the vehicles move, not at
  /// every step. The budget is per simulated second and nftables counts
  /// wall seconds: in lockstep there is no fixed ratio, so only the agents'
  /// own pacing holds it then.
  void Apply(Keep keep) {
    auto step_of = [](double kept) { return std::lround((1.0 - kept) * 50.0); };
    std::map<std::string, long> now_set;
    for (const auto& [h, m] : keep)
      for (const auto& [addr, kept] : m) now_set[h + "|" + addr] = step_of(kept);
    if (rules_set_ && now_set == applied_) return;
    rules_set_ = true;
    applied_ = now_set;
    for (const FleetHost* h : netns_) {
      std::vector<std::pair<std::string, double>> drops;
      for (const auto& [addr, kept] : keep[h->name])
        if (step_of(kept) > 0) drops.emplace_back(addr, static_cast<double>(step_of(kept)) / 50.0);
      lab_.SetRules(*h, drops, comms_ && run_.realtime > 0.0 ? comms_budget_ * run_.realtime : 0.0, limited_[h->name]);
    }
  }

  const Fleet& f_;
  const Scenario& s_;
  const RunOptions& run_;
  std::vector<const FleetHost*> netns_;
  NetnsLab& lab_;
  std::string out_;
  std::ostream& log_;
  bool comms_;
  std::vector<FaultState> state_;
  std::chrono::steady_clock::time_point t0_;
  std::map<std::pair<int, int>, double> comms_loss_;
  double comms_budget_ = 0.0;
  std::map<std::string, long> applied_;  // host|address -> share in 2% steps (the last rules set)
  std::map<std::string, std::vector<std::string>> limited_;  // host -> the vehicle-link addresses
  bool rules_set_ = false;
};

}  // namespace

int RunFleet(const FleetOptions& o, std::ostream& log) {
  const Fleet f = LoadFleet(o.fleet);
  Scenario s = LoadScenario(f.scenario);
  KeepFirstVehicles(s, o.run.agents);
  const std::map<std::string, const FleetHost*> where = PlaceProcesses(f, s);
  RunOptions run = o.run;
  run.scenario = f.scenario;
  if (!f.security.empty()) run.security = f.security;
  run.transport = "default";
  run.title = "auvmap fleet";
  run.process_faults.insert(run.process_faults.end(), f.process_faults.begin(), f.process_faults.end());
  run.out = run.out.empty() ? "results/" + s.name + "-fleet" : run.out;
  run.ip_vehicles = IpVehicles(f, s);
  if (!run.ip_vehicles.empty()) SetIpVehicles(s, "hosts[].links", run.ip_vehicles);
  const std::string out = run.out;
  const std::string profile = PrepareProfile(f, FindDeploy(o.deploy_dir), out, run.dry_run);
  setenv("FASTRTPS_DEFAULT_PROFILES_FILE", profile.c_str(), 1);

  std::vector<const FleetHost*> netns;
  for (const auto& h : f.hosts)
    if (h.kind == "netns") netns.push_back(&h);
  const bool comms = s.comms.enabled;
  run.comms_in_network = comms && !netns.empty();
  if (run.comms_in_network && s.comms.bandwidth_bytes_s > 0.0 && run.realtime <= 0.0)
    log << "auvmap fleet: lockstep: the network does not apply the sending budget (no fixed wall-clock rate); "
           "the agents pace themselves to it\n";
  std::unique_ptr<NetnsLab> lab;
  if (!netns.empty() && !run.dry_run)
    lab = std::make_unique<NetnsLab>(netns, f.block_multicast, !f.faults.empty() || comms, f.discovery_port, log);
  const std::string local_prefix = fs::absolute(out).string();
  run.place = [&](const std::string& name, const std::vector<std::string>& argv) {
    return OnHost(*where.at(name), f, argv, local_prefix);
  };
  std::unique_ptr<LinkRules> rules;
  if (lab && (!f.faults.empty() || comms)) {
    rules = std::make_unique<LinkRules>(f, s, run, netns, *lab, out, log);
    run.on_tick = [&](const nlohmann::json& progress) { rules->Tick(progress); };
  }
  if (lab)
    run.annotate = [&](nlohmann::json& summary) {
      if (rules) rules->Annotate(summary);
      summary["network"] = {{"discovery", f.discovery}, {"sent_by_host", lab->Traffic(netns)}};
    };
  if (run.dry_run) {
    log << "auvmap fleet: " << f.hosts.size() << " hosts, discovery " << f.discovery << ", DDS profile " << profile << "\n";
    for (const auto& h : f.hosts)
      if (h.kind == "ssh" && f.discovery != "multicast")
        log << "auvmap fleet: copy " << profile << " to " << h.ssh << ":" << h.prefix << "/share/auvmap/deploy/"
            << fs::path(profile).filename().string() << "\n";
    if (f.discovery == "server") log << "discovery server: " << ShellLine(DiscoveryServerLine(f)) << "\n";
  }
  std::unique_ptr<Service> server;
  if (f.discovery == "server" && !run.dry_run) {
    MakeDirectories(out + "/logs", "--out");
    const std::string server_log = out + "/logs/discovery-server.log";
    server = std::make_unique<Service>(DiscoveryServerLine(f), server_log);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // listening before the first client asks
    if (!server->Running()) {
      std::ifstream in(server_log);
      std::stringstream why;
      why << in.rdbuf();
      throw std::runtime_error("the discovery server did not start on " + f.discovery_host + ": " + why.str());
    }
    log << "auvmap fleet: discovery server on " << f.discovery_host << " (" << DiscoveryServerHost(f).address << ":"
        << f.discovery_port << ")\n";
  }
  return RunMission(run, log);
}

}  // namespace auvmap::tools
