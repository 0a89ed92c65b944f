// DDS Security with the files `auvmap certs` made (the directory is the
// first argument): on one domain, over this host's loopback,
//
// - agent-1 (secure) publishes measurements, the field server (secure)
//   receives them all;
// - a rogue participant without credentials on the same domain receives
//   none of them, and the measurements it publishes on the same topic
//   reach nobody;
// - access control holds: the simulator's identity may not write
//   measurements (the writer is refused), the operator's may write
//   weights;
// - a participant whose permissions were signed by another authority
//   (the second argument: another fleet's files) is refused;
// - every secure participant deletes its entities explicitly and the
//   process exits cleanly with the rogue still present (Fast DDS 2.9.1 can
//   crash at exit otherwise).
//
//   auvmap-test-security CERTS_DIR OTHER_FLEET_CERTS_DIR DOMAIN
//   auvmap-test-security --rogue DOMAIN SECONDS
//
// --rogue: an unauthenticated participant during a secure mission: it
// listens on the measurement, plan, status and clock topics and publishes
// forged measurements of vehicle 1 (seq from 1000000, value 99) for
// SECONDS, then prints what it heard ("rogue heard N samples").
//
//   auvmap-test-security --expired EXPIRED_CERTS_DIR CERTS_DIR DOMAIN
//   auvmap-test-security --flood DOMAIN SECONDS [CERTS_DIR]
//
// --flood: a participant publishing 1,000 measurements a second (about 80
// times the fleet's own rate at 4x; a flooder with a computer of its own,
// not one taking the fleet's CPU on this host) during a mission (with
// CERTS_DIR: a fleet member gone bad, agent-2's valid DDS identity, in a
// secure mission): replays of what it hears (valid, already
// held), a made-up vehicle, seqs beyond any sensor rate, times outside the
// mission, non-finite values, positions outside the grid and made-up
// values under vehicle 1's name, and repair batches of them. Prints how
// many it sent.
//   auvmap-test-security --latency CERTS_DIR DOMAIN N
//
// --latency: the one-way latency of a measurement from agent-1 to the
// field server over this host's loopback, one at a time, N each without
// and with security, printed side by side (`./auvmap bench security`).
//   auvmap-test-security --relay-forger CERTS_DIR DOMAIN SECONDS
//
// --relay-forger: a fleet member gone bad, with agent-2's valid DDS
// identity: for each measurement of vehicle 1 it hears it relays, as a
// repair answer, a forgery of the seq after next (value 99, vehicle 1's
// signature of the real one kept), so an unverifying receiver would take
// the forgery before the real measurement comes. Prints how many it sent.
//   auvmap-test-security --withdrawn WITHDRAWN_DIR OLD_DIR DOMAIN
//
// --withdrawn: the field server with the files of WITHDRAWN_DIR (agent-2
// withdrawn: its crl.pem) and agents 1 and 2 with OLD_DIR (a vehicle that
// never got the list): agent-1 still matches the field server, agent-2's
// identity is refused at the handshake and matches nothing.
//   auvmap-test-security --listen DOMAIN SECONDS
//
// --listen: a plain participant without credentials that prints, for each
// participant it discovers on the domain, all its announcement says: the
// participant's name, user data and properties, the identity and
// permissions tokens (class and properties), and the names of the
// binary properties. One line per participant ("announced: ...").
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "auvmap/dds/participant.hpp"

namespace {

using auvmap::dds::Participant;
using auvmap::dds::Security;
using auvmap::dds::TransportProfile;

int failures = 0;

void Check(bool ok, const std::string& what) {
  std::printf("%s: %s\n", ok ? "ok" : "FAIL", what.c_str());
  if (!ok) ++failures;
}

::auvmap::Measurement Sample(std::uint16_t origin, std::uint64_t seq) {
  ::auvmap::Measurement m;
  m.origin_id(origin);
  m.seq(seq);
  m.t_s(static_cast<double>(seq));
  m.p_W({1.0, 2.0, 3.0});
  m.p_cov({0.25, 0.0, 0.0, 0.25, 0.0, 0.01});
  m.value(10.0 + 0.01 * static_cast<double>(seq));
  m.noise_variance(0.01);
  return m;
}

template <typename T>
std::size_t Drain(auvmap::dds::Reader<T>& r, double seconds, std::vector<T>& got) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    r.Wait(0.1);
    r.TakeAll(got);
  }
  return got.size();
}

}  // namespace

int Rogue(int domain, double seconds) {
  Participant rogue(domain, "rogue", TransportProfile::kLocalhost);
  auto m_r = rogue.MakeReader<::auvmap::Measurement>();
  auto p_r = rogue.MakeReader<::auvmap::PlannedPath>();
  auto s_r = rogue.MakeReader<::auvmap::AgentStatus>();
  auto c_r = rogue.MakeReader<::auvmap::Clock>();
  auto m_w = rogue.MakeWriter<::auvmap::Measurement>();
  std::vector<::auvmap::Measurement> m;
  std::vector<::auvmap::PlannedPath> p;
  std::vector<::auvmap::AgentStatus> st;
  std::vector<::auvmap::Clock> c;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  std::uint64_t seq = 1000000;
  while (std::chrono::steady_clock::now() < end) {
    auto forged = Sample(1, seq++);
    forged.value(99.0);
    m_w.Write(forged);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    m_r.TakeAll(m);
    p_r.TakeAll(p);
    s_r.TakeAll(st);
    c_r.TakeAll(c);
  }
  std::size_t heard = 0;  // of the mission's measurements, not its own forgeries
  for (const auto& x : m) heard += x.seq() < 1000000 ? 1 : 0;
  std::printf("rogue heard %zu samples (measurements %zu, plans %zu, statuses %zu, clock %zu); sent %llu forged\n",
              heard + p.size() + st.size() + c.size(), heard, p.size(), st.size(), c.size(),
              static_cast<unsigned long long>(seq - 1000000));
  std::fflush(stdout);  // before the participant goes: a teardown killed by the test's timeout keeps it
  return 0;
}

namespace {
namespace fdds = eprosima::fastdds::dds;

class AnnouncementPrinter : public fdds::DomainParticipantListener {
 public:
  void on_participant_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
    if (info.status != Status::DISCOVERED_PARTICIPANT) return;
    const auto& d = info.info;
    std::string line = "announced: name '" + std::string(d.m_participantName.c_str()) + "'; user data " +
                       std::to_string(d.m_userData.size()) + " bytes '" +
                       std::string(d.m_userData.begin(), d.m_userData.end()) + "'; properties";
    for (const auto& p : d.m_properties) line += " " + p.first() + "=" + p.second();
    auto token = [&](const char* what, const eprosima::fastrtps::rtps::Token& t) {
      line += std::string("; ") + what + " '" + t.class_id() + "'";
      for (const auto& p : t.properties()) line += " " + p.name() + "=" + p.value();
      for (const auto& b : t.binary_properties()) line += " " + b.name() + "=(" + std::to_string(b.value().size()) + " bytes)";
    };
    token("identity token", d.identity_token_);
    token("permissions token", d.permissions_token_);
    std::lock_guard<std::mutex> lock(mutex_);
    lines_.push_back(line);
  }
  std::vector<std::string> lines() {
    std::lock_guard<std::mutex> lock(mutex_);
    return lines_;
  }

 private:
  std::mutex mutex_;
  std::vector<std::string> lines_;
};
}  // namespace

int Withdrawn(const std::string& withdrawn, const std::string& old, int domain) {
  const auto local = TransportProfile::kLocalhost;
  Participant shore(domain, "", local, 0.0, 0, Security{withdrawn, "fieldserver"});
  [[maybe_unused]] auto reader = shore.MakeReader<::auvmap::Measurement>();  // what the writers match
  auto matches = [&](const std::string& identity) {
    Participant p(domain, "", local, 0.0, 0, Security{old, identity});
    auto w = p.MakeWriter<::auvmap::Measurement>();
    for (int i = 0; i < 60 && w.matched() < 1; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    return w.matched();
  };
  const int one = matches("agent-1");
  Check(one == 1, "agent-1 still matches the field server that holds the revocation list (" + std::to_string(one) + ")");
  const int two = matches("agent-2");
  Check(two == 0, "the withdrawn agent-2 is refused at the handshake and matches nothing (" + std::to_string(two) + ")");
  return failures == 0 ? 0 : 1;
}

// What a listener without credentials learns from the announcements, as
// the fleet's own localhost participants discover each other.
int Listen(int domain, double seconds) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos;
  factory->get_default_participant_qos(qos);
  qos.name("listener");
  qos.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.push_back("127.0.0.1");
  udp->maxInitialPeersRange = 100;
  qos.transport().user_transports.push_back(udp);
  eprosima::fastrtps::rtps::Locator_t peer;
  peer.kind = LOCATOR_KIND_UDPv4;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, 127, 0, 0, 1);
  qos.wire_protocol().builtin.initialPeersList.push_back(peer);
  AnnouncementPrinter printer;
  fdds::DomainParticipant* p = factory->create_participant(static_cast<fdds::DomainId_t>(domain), qos, &printer,
                                                           fdds::StatusMask::none());
  if (p == nullptr) return 1;
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  p->set_listener(nullptr);
  factory->delete_participant(p);
  const auto lines = printer.lines();
  for (const auto& l : lines) std::printf("%s\n", l.c_str());
  std::printf("listener: %zu participants announced\n", lines.size());
  return 0;
}

int RelayForger(const std::string& dir, int domain, double seconds) {
  Participant bad(domain, "relay-forger", TransportProfile::kLocalhost, 0.0, 0, Security{dir, "agent-2"});
  auto m_r = bad.MakeReader<::auvmap::Measurement>();
  auto b_w = bad.MakeWriter<::auvmap::MeasurementBatch>();
  std::vector<::auvmap::Measurement> heard;
  std::uint64_t sent = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    m_r.Wait(0.1);
    heard.clear();
    m_r.TakeAll(heard);
    for (auto m : heard) {
      if (m.origin_id() != 1) continue;
      m.seq(m.seq() + 2);
      m.value(99.0);
      ::auvmap::MeasurementBatch b;
      b.requester_id(0);
      b.responder_id(2);
      b.measurements().push_back(m);
      b_w.Write(b);
      ++sent;
    }
  }
  std::printf("relay forger sent %llu forgeries\n", static_cast<unsigned long long>(sent));
  std::fflush(stdout);  // before the participant goes: a teardown killed by the test's timeout keeps it
  return 0;
}

// --expired DIR GOOD_DIR DOMAIN: agent-1's certificate in DIR expired;
// the participant must not be created, or must match nobody of the fleet.
int Expired(const std::string& dir, const std::string& good, int domain) {
  Participant shore(domain, "fieldserver", TransportProfile::kLocalhost, 0.0, 0, Security{good, "fieldserver"});
  auto reader = shore.MakeReader<::auvmap::Measurement>();
  bool refused = false;
  try {
    Participant late(domain, "expired", TransportProfile::kLocalhost, 0.0, 0, Security{dir, "agent-1"});
    auto w = late.MakeWriter<::auvmap::Measurement>();
    std::this_thread::sleep_for(std::chrono::seconds(3));
    refused = w.matched() == 0;
  } catch (const std::runtime_error& e) {
    refused = true;
    std::printf("expired identity refused at creation: %s\n", e.what());
  }
  std::vector<::auvmap::Measurement> got;
  reader.TakeAll(got);
  Check(refused && got.empty(), "a participant with an expired certificate is refused");
  return failures == 0 ? 0 : 1;
}

int Latency(const std::string& dir, int domain, int n) {
  std::printf("%-10s %10s %10s %10s %8s\n", "security", "median", "p99", "max", "samples");
  for (const bool secure : {false, true}) {
    const Security none{}, a_sec{dir, "agent-1"}, b_sec{dir, "fieldserver"};
    Participant a(domain, "latency-a", TransportProfile::kLocalhost, 0.0, 0, secure ? a_sec : none);
    Participant b(domain, "latency-b", TransportProfile::kLocalhost, 0.0, 0, secure ? b_sec : none);
    auto w = a.MakeWriter<::auvmap::Measurement>();
    auto r = b.MakeReader<::auvmap::Measurement>();
    for (int i = 0; i < 200 && w.matched() < 1; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (w.matched() < 1) {
      std::fprintf(stderr, "latency: no match (security %s)\n", secure ? "on" : "off");
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    std::vector<double> us;
    std::vector<::auvmap::Measurement> got;
    const auto clock_s = [] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    };
    for (int k = 0; k < n; ++k) {
      auto m = Sample(1, static_cast<std::uint64_t>(k + 1));
      m.t_s(clock_s());
      w.Write(m);
      got.clear();
      const double deadline = clock_s() + 1.0;
      while (got.empty() && clock_s() < deadline) {
        r.Wait(0.05);
        r.TakeAll(got);
      }
      if (!got.empty()) us.push_back(1e6 * (clock_s() - got.front().t_s()));
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::sort(us.begin(), us.end());
    if (us.empty()) return 1;
    auto at = [&](double q) { return us[static_cast<std::size_t>(q * static_cast<double>(us.size() - 1))]; };
    std::printf("%-10s %8.0f us %7.0f us %7.0f us %8zu\n", secure ? "on" : "off", at(0.5), at(0.99), us.back(), us.size());
    ++domain;  // a fresh domain: no participant of the other setting left in discovery
  }
  return 0;
}

int Flood(int domain, double seconds, const std::string& dir) {
  Participant p(domain, "flood", TransportProfile::kLocalhost, 0.0, 0, dir.empty() ? Security{} : Security{dir, "agent-2"});
  auto heard_r = p.MakeReader<::auvmap::Measurement>();
  auto m_w = p.MakeWriter<::auvmap::Measurement>();
  auto b_w = p.MakeWriter<::auvmap::MeasurementBatch>();
  std::vector<::auvmap::Measurement> heard;
  std::uint64_t sent = 0, n = 0;
  constexpr double kRate = 1000.0;  // measurements per second
  const auto start = std::chrono::steady_clock::now();
  const auto end = start + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_until(start + std::chrono::duration<double>(static_cast<double>(sent) / kRate));
    heard.clear();
    heard_r.TakeAll(heard);
    for (const auto& m : heard) {
      m_w.Write(m);  // a replay: valid, held already
      ++sent;
    }
    ::auvmap::MeasurementBatch batch;
    batch.requester_id(0);
    batch.responder_id(1);
    for (int k = 0; k < 6; ++k, ++n) {
      auto m = Sample(1, 2 + n % 50);
      switch (k) {
        case 0: m.origin_id(99); break;                          // not a vehicle of the fleet
        case 1: m.seq(1000000000ULL + n); break;                 // beyond the sensor's rate
        case 2: m.t_s(1.0e6); m.seq(3000000000ULL + n); break;  // after the mission
        case 3: m.value(std::nan("")); break;                    // not finite
        case 4: m.p_W({-500.0, 20.0, 3.0}); break;               // outside the grid
        default: m.noise_variance(-1.0); break;                  // not a variance
      }
      if (m_w.Write(m)) ++sent;
      batch.measurements().push_back(m);
    }
    if (b_w.Write(batch)) sent += batch.measurements().size();
  }
  std::printf("flood sent %llu measurements\n", static_cast<unsigned long long>(sent));
  std::fflush(stdout);  // before the participant goes: a teardown killed by the test's timeout keeps it
  return 0;
}

int main(int argc, char** argv) {
  if ((argc == 4 || argc == 5) && std::string(argv[1]) == "--flood")
    return Flood(std::atoi(argv[2]), std::atof(argv[3]), argc == 5 ? argv[4] : "");
  if (argc == 5 && std::string(argv[1]) == "--latency") return Latency(argv[2], std::atoi(argv[3]), std::atoi(argv[4]));
  if (argc == 5 && std::string(argv[1]) == "--expired") return Expired(argv[2], argv[3], std::atoi(argv[4]));
  if (argc == 5 && std::string(argv[1]) == "--relay-forger")
    return RelayForger(argv[2], std::atoi(argv[3]), std::atof(argv[4]));
  if (argc == 4 && std::string(argv[1]) == "--rogue") return Rogue(std::atoi(argv[2]), std::atof(argv[3]));
  if (argc == 4 && std::string(argv[1]) == "--listen") return Listen(std::atoi(argv[2]), std::atof(argv[3]));
  if (argc == 5 && std::string(argv[1]) == "--withdrawn") return Withdrawn(argv[2], argv[3], std::atoi(argv[4]));
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s CERTS_DIR OTHER_FLEET_CERTS_DIR DOMAIN\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1], other = argv[2];
  const int domain = std::atoi(argv[3]);
  const auto local = TransportProfile::kLocalhost;
  {
    Participant rogue(domain, "rogue", local);
    auto rogue_reader = rogue.MakeReader<::auvmap::Measurement>();
    auto rogue_writer = rogue.MakeWriter<::auvmap::Measurement>();

    Participant agent(domain, "agent-1", local, 0.0, 0, Security{dir, "agent-1"});
    Participant shore(domain, "fieldserver", local, 0.0, 0, Security{dir, "fieldserver"});
    Check(agent.secure() && shore.secure(), "the fleet's files are accepted (agent-1, fieldserver)");
    auto writer = agent.MakeWriter<::auvmap::Measurement>();
    auto reader = shore.MakeReader<::auvmap::Measurement>();
    for (int i = 0; i < 100 && writer.matched() < 1; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    Check(writer.matched() == 1, "agent-1's writer matches the field server's reader and only it (" +
                                     std::to_string(writer.matched()) + " matched)");
    Check(rogue_writer.matched() == 1, "the rogue's writer matches its own reader only (" +
                                           std::to_string(rogue_writer.matched()) + " matched)");
    for (std::uint64_t s = 1; s <= 20; ++s) {
      writer.Write(Sample(1, s));
      rogue_writer.Write(Sample(1, 1000 + s));  // a forgery on the same key
    }
    writer.WaitForAcks(5.0);
    std::vector<::auvmap::Measurement> got, stolen;
    Drain(reader, 1.0, got);
    std::vector<::auvmap::Measurement> heard;
    Drain(rogue_reader, 0.5, heard);
    for (const auto& m : heard)
      if (m.seq() <= 20) stolen.push_back(m);  // not its own forgeries
    bool only_ours = got.size() == 20;
    for (const auto& m : got) only_ours = only_ours && m.seq() <= 20;
    Check(only_ours, "the field server got agent-1's 20 measurements and no forged one (" + std::to_string(got.size()) +
                         " received)");
    Check(stolen.empty(), "the rogue read none of them (" + std::to_string(stolen.size()) + ")");

    Participant sim(domain, "sim", local, 0.0, 0, Security{dir, "sim"});
    bool refused = false;
    try {
      sim.MakeWriter<::auvmap::Measurement>();
    } catch (const std::runtime_error&) {
      refused = true;
    }
    Check(refused, "the simulator's identity may not write measurements");
    Participant op(domain, "operator", local, 0.0, 0, Security{dir, "operator"});
    bool allowed = true;
    try {
      op.MakeWriter<::auvmap::MissionWeights>();
    } catch (const std::runtime_error&) {
      allowed = false;
    }
    Check(allowed, "the operator's identity may write mission weights");

    // Another fleet's CA signed these permissions: not accepted here.
    bool foreign_refused = false;
    try {
      // Credentials of the same name from another fleet (its own CA): the
      // handshake with this fleet's participants fails.
      Participant foreign(domain, "foreign", local, 0.0, 0, Security{other, "agent-1"});
      auto w = foreign.MakeWriter<::auvmap::Measurement>();
      std::this_thread::sleep_for(std::chrono::seconds(2));
      foreign_refused = w.matched() == 0;
    } catch (const std::runtime_error&) {
      foreign_refused = true;
    }
    Check(foreign_refused, "a participant with another fleet's credentials matches no reader of this fleet");
    // Leaving the scope deletes every participant's entities explicitly,
    // the secure ones while the rogue is still on the domain.
  }
  std::printf("%d failures\n", failures);
  return failures == 0 ? 0 : 1;
}
