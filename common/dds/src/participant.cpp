#include "auvmap/dds/participant.hpp"

#include "auvmap/common/security_files.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <random>
#include <set>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/test_UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/scenario.hpp"
#include "auvmap/common/withdrawals.hpp"

namespace auvmap::dds {

namespace fdds = eprosima::fastdds::dds;

TransportProfile ParseTransport(const std::string& name) {
  if (name == "default") return TransportProfile::kDefault;
  if (name == "localhost") return TransportProfile::kLocalhost;
  throw InputError("--transport = " + name + ": must be default or localhost");
}

namespace {
std::uint32_t EntityKey(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]};
}
}  // namespace

/// Decides, per datagram this participant sends, whether the simulated link
/// loses it: only datagrams with a submessage sent by one of the marked
/// (vehicle-link) endpoints, each with probability `share`. Called from
/// the middleware's sending threads, hence the lock.
class LinkLossGate {
 public:
  LinkLossGate(double share, std::uint64_t seed) : share_(share), rng_(seed) {}

  void Mark(const eprosima::fastrtps::rtps::EntityId_t& id) {
    std::lock_guard<std::mutex> lock(mutex_);
    lossy_.insert(EntityKey(id.value));
  }

  /// The RTPS message: a 20-byte header, then submessages of a 4-byte
  /// header (id, flags with the byte order in bit 0, length) and a body.
  /// Writers send DATA (0x15), DATA_FRAG (0x16), HEARTBEAT (0x07), GAP
  /// (0x08) and HEARTBEAT_FRAG (0x13), naming themselves as writerId;
  /// readers send ACKNACK (0x06) and NACK_FRAG (0x12) as readerId.
  bool Drop(const std::uint8_t* buf, std::uint32_t len) {
    if (len < 20 || buf[0] != 'R' || buf[1] != 'T' || buf[2] != 'P' || buf[3] != 'S') return false;
    std::lock_guard<std::mutex> lock(mutex_);
    std::uint32_t pos = 20;
    bool on_link = false;
    while (!on_link && pos + 4 <= len) {
      const std::uint8_t id = buf[pos];
      const bool little = (buf[pos + 1] & 1u) != 0;
      const std::uint32_t b2 = buf[pos + 2], b3 = buf[pos + 3];
      const std::uint32_t sub_len = little ? (b2 | (b3 << 8)) : ((b2 << 8) | b3);
      const std::uint32_t body = pos + 4;
      int sender_at = -1;  // offset of the sending endpoint's entity id in the body
      switch (id) {
        case 0x15: case 0x16: sender_at = 8; break;
        case 0x07: case 0x08: case 0x13: sender_at = 4; break;
        case 0x06: case 0x12: sender_at = 0; break;
        default: break;
      }
      if (sender_at >= 0 && body + static_cast<std::uint32_t>(sender_at) + 4 <= len)
        on_link = lossy_.count(EntityKey(buf + body + sender_at)) > 0;
      if (sub_len == 0) break;  // the last submessage runs to the end
      pos = body + sub_len;
    }
    if (!on_link) return false;
    const bool drop = std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < share_;
    (drop ? dropped_ : sent_).fetch_add(1);
    return drop;
  }

  std::atomic<std::uint64_t> dropped_{0}, sent_{0};

 private:
  double share_;
  std::mutex mutex_;
  std::mt19937_64 rng_;
  std::set<std::uint32_t> lossy_;
};

namespace {
/// Records where each discovered remote writer publishes, and who each
/// remote participant is.
class DiscoveryListener : public fdds::DomainParticipantListener {
 public:
  DiscoveryListener(WriterPartitions& writers, RemoteIdentities& identities) : writers_(writers), identities_(identities) {}
  void on_participant_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
    if (info.status != Status::DISCOVERED_PARTICIPANT && info.status != Status::CHANGED_QOS_PARTICIPANT) return;
    // The subject of the certificate it authenticated with (DDS Security's
    // identity token, "dds.cert.sn"); none without security.
    const std::string* subject =
        eprosima::fastrtps::rtps::DataHolderHelper::find_property_value(info.info.identity_token_, "dds.cert.sn");
    if (subject) identities_.Set(info.info.m_guid.guidPrefix, *subject);
  }
  void on_publisher_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERY_STATUS;
    if (info.status == Status::DISCOVERED_WRITER || info.status == Status::CHANGED_QOS_WRITER)
      writers_.Set(info.info.guid(), info.info.m_qos.m_partition.names());
  }

 private:
  WriterPartitions& writers_;
  RemoteIdentities& identities_;
};
}  // namespace

void WriterPartitions::Set(const eprosima::fastrtps::rtps::GUID_t& writer, std::vector<std::string> partitions) {
  std::lock_guard<std::mutex> lock(mutex_);
  partitions_[writer] = std::move(partitions);
}

void RemoteIdentities::Set(const eprosima::fastrtps::rtps::GuidPrefix_t& participant, const std::string& subject) {
  std::lock_guard<std::mutex> lock(mutex_);
  subjects_[participant] = SubjectKey(subject);
}

std::size_t RemoteIdentities::Withdraw(const std::vector<std::string>& subjects) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const std::string& s : subjects) {
    const std::string key = SubjectKey(s);
    if (!key.empty()) withdrawn_.insert(key);
  }
  any_.store(!withdrawn_.empty(), std::memory_order_release);
  std::size_t cut = 0;
  for (const auto& [prefix, subject] : subjects_) cut += withdrawn_.count(subject);
  return cut;
}

bool RemoteIdentities::Drop(const eprosima::fastrtps::rtps::GUID_t& writer, const char* topic) {
  if (!any_.load(std::memory_order_acquire)) return false;
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = subjects_.find(writer.guidPrefix);
  if (it == subjects_.end() || withdrawn_.count(it->second) == 0) return false;
  ++dropped_[topic];
  return true;
}

std::map<std::string, std::uint64_t> RemoteIdentities::dropped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

std::optional<std::uint16_t> WriterPartitions::VehicleOf(const eprosima::fastrtps::rtps::GUID_t& writer) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = partitions_.find(writer);
  if (it == partitions_.end() || it->second.size() != 1) return std::nullopt;
  return PartitionVehicle(it->second.front());
}

void Security::Check() const {
  if (!on()) return;
  if (identity.empty()) throw InputError("security identity: must name the participant (sim, fieldserver, operator, agent-<id>)");
  for (const std::string& f : security::ParticipantFiles(identity)) {
    const std::string path = dir + "/" + f;
    if (::access(path.c_str(), R_OK) != 0)
      throw InputError("--security = " + dir + ": " + f + " is missing or unreadable (make the files with `auvmap certs`)");
  }
}

Participant::Participant(int domain_id, const std::string& name, TransportProfile transport, double link_loss,
                         std::uint64_t loss_seed, const Security& security, int mission_processes)
    : domain_id_(domain_id), secure_(security.on()), link_loss_(link_loss) {
  security.Check();
  if (security.on() && link_loss > 0.0)
    throw InputError("--link-loss = " + std::to_string(link_loss) +
                     ": needs security off (the loss gate reads the RTPS submessages, which security encrypts)");
  if (!(link_loss >= 0.0 && link_loss < 1.0))
    throw InputError("--link-loss = " + std::to_string(link_loss) + ": must be in [0, 1)");
  if (link_loss > 0.0 && transport != TransportProfile::kLocalhost)
    throw InputError("--link-loss = " + std::to_string(link_loss) +
                     ": needs --transport localhost (Fast DDS's test transport is UDP on this host; on a network, "
                     "inject loss with nftables)");
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // The XML profiles (FASTRTPS_DEFAULT_PROFILES_FILE, or
  // DEFAULT_FASTRTPS_PROFILES.xml here) before the default QoS is read, so
  // the default transport takes a deployment's profile.
  factory->load_profiles();
  fdds::DomainParticipantQos qos;
  factory->get_default_participant_qos(qos);
  // With security the announcement, which DDS Security leaves in clear,
  // names no vehicle or role: no name at all.
  qos.name(security.on() ? "" : name);
  // Receive buffers of 4 MiB (the kernel caps them at net.core.rmem_max):
  // with the default 208 KiB a burst from one peer, a flood or a repair
  // batch overflows the socket and drops the other writers' packets too,
  // which reliable delivery then has to repair. A deployment's XML profile
  // that sets its own size keeps it.
  constexpr std::uint32_t kSocketBuffer = 4u << 20;
  if (qos.transport().listen_socket_buffer_size == 0) qos.transport().listen_socket_buffer_size = kSocketBuffer;
  // A lost packet is resent after the reader's NACK, which answers the
  // writer's heartbeat: Fast DDS's default period of 3 s makes every loss
  // cost seconds on a lossy link, so 250 ms. Each heartbeat goes to every
  // matched reader and is acknowledged, and the readers are the fleet: so
  // beyond 16 participants the period grows with the fleet (the fleet's
  // heartbeats a second stay those of 16; at 250 ms they were a fifth of a
  // 32-agent fleet's datagrams).
  double heartbeat_s = 0.25 * std::max(1.0, mission_processes / 16.0);
  if (transport == TransportProfile::kLocalhost) {
    qos.transport().use_builtin_transports = false;
    auto local = [&](auto udp) {
      udp->receiveBufferSize = kSocketBuffer;
      udp->interfaceWhiteList.push_back("127.0.0.1");
      // Unicast discovery reaches the participants of this many indices on
      // the host: a mission of N agents has N + 2 (with 32, the field
      // server never met the simulator beyond Fast DDS's 4, then 32). Each
      // announcement goes to every port of the range, so a mission's own
      // size and a few more rather than 100 (a fleet of 8 sent twice the
      // datagrams it needed).
      udp->maxInitialPeersRange = static_cast<std::uint32_t>(
          mission_processes > 0 ? std::min(100, mission_processes + kSpareParticipants) : 100);
      qos.transport().user_transports.push_back(udp);
    };
    if (link_loss > 0.0) {
      gate_ = std::make_shared<LinkLossGate>(link_loss, loss_seed);
      auto udp = std::make_shared<eprosima::fastdds::rtps::test_UDPv4TransportDescriptor>();
      std::shared_ptr<LinkLossGate> gate = gate_;
      udp->messages_filter_ = [gate](eprosima::fastrtps::rtps::CDRMessage_t& msg) {
        return gate->Drop(msg.buffer, msg.length);
      };
      local(udp);
    } else {
      local(std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>());
    }
    // On this host's loopback nothing is lost but to a full socket buffer:
    // at least 1 s, unless the loss gate drops datagrams (a 1 s heartbeat
    // under 30% loss held the lockstep barrier past its lease).
    if (link_loss == 0.0) heartbeat_s = std::max(heartbeat_s, 1.0);
    eprosima::fastrtps::rtps::Locator_t peer;
    peer.kind = LOCATOR_KIND_UDPv4;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, 127, 0, 0, 1);
    qos.wire_protocol().builtin.initialPeersList.push_back(peer);
    // Unicast discovery has no multicast to fall back on: announce often
    // at first, so a participant that started first finds a late one
    // quickly; then every 2 s (each announcement goes to every port of the
    // range and is parsed by every participant on the host, so a period
    // of 250 ms cost a fleet of 32 a fifth of its datagrams).
    auto& disc = qos.wire_protocol().builtin.discovery_config;
    disc.initial_announcements.count = 20;
    disc.initial_announcements.period = eprosima::fastrtps::Duration_t(0, 250000000);
    disc.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(2, 0);
  }
  if (security.on()) {
    auto& props = qos.properties().properties();
    // Fast DDS announces the host's name, the user and the process id
    // (fastdds.physical_data.*) in the announcement, which DDS Security
    // leaves in clear: not with security.
    props.erase(std::remove_if(props.begin(), props.end(),
                               [](const eprosima::fastrtps::rtps::Property& p) {
                                 return p.name().rfind("fastdds.physical_data.", 0) == 0;
                               }),
                props.end());
    const std::string file = "file://" + security.dir + "/";
    props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", file + security::kCaFile);
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", file + security::CertificateFile(security.identity));
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", file + security::PrivateKeyFile(security.identity));
    // The identities the fleet's authority withdrew (`auvmap withdraw`):
    // refused at every handshake of this participant.
    if (::access((security.dir + "/" + security::kRevocationFile).c_str(), R_OK) == 0)
      props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_crl", file + security::kRevocationFile);
    props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca", file + security::kCaFile);
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", file + security::kGovernanceFile);
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions",
                       file + security::PermissionsFile(security.identity));
    props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  }
  heartbeat_period_ = ToDuration(heartbeat_s);
  // Discovery is reported whatever the mask; no other status is wanted.
  discovery_ = std::make_unique<DiscoveryListener>(*writers_, *identities_);
  participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(domain_id), qos, discovery_.get(),
                                             fdds::StatusMask::none());
  if (!participant_)
    throw std::runtime_error("cannot create the DDS participant on domain " + std::to_string(domain_id) +
                             (security.on() ? " (security: the files in " + security.dir + " for " + security.identity +
                                                  " were not accepted; see the middleware's log)"
                                            : std::string()));
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw std::runtime_error("cannot create the DDS publisher and subscriber");
  }
}

Participant::~Participant() {
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

std::vector<std::uint16_t> FleetVehicles(const Scenario& s, std::optional<std::uint16_t> except) {
  std::vector<std::uint16_t> ids;
  for (const VehicleConfig& v : s.vehicles)
    if (static_cast<std::uint16_t>(v.id) != except) ids.push_back(static_cast<std::uint16_t>(v.id));
  return ids;
}

std::string WrongPartition(const std::string& what, const std::string& field, std::uint16_t named,
                           std::optional<std::uint16_t> writer_vehicle) {
  if (writer_vehicle == named) return "";
  const std::string where = writer_vehicle ? "in the partition " + VehiclePartition(*writer_vehicle)
                                           : std::string("outside any one vehicle's partition");
  return what + " refused: " + field + " = " + std::to_string(named) + ", written " + where + ": a vehicle's " + what +
         " is taken only from its own partition (" + VehiclePartition(named) + ")";
}

namespace {
/// The publisher or subscriber of `partitions`, made on first use with
/// `make` from a QoS naming them.
template <typename Entity, typename Qos, typename Make>
Entity* InPartition(std::map<std::string, Entity*>& made, const std::vector<std::string>& partitions, Qos qos,
                    Make make) {
  std::string key;
  for (const auto& p : partitions) key += (key.empty() ? "" : ",") + p;
  Entity*& e = made[key];
  if (e == nullptr) {
    for (const auto& p : partitions) qos.partition().push_back(p.c_str());
    e = make(qos);
    if (e == nullptr) throw std::runtime_error("cannot create a DDS publisher or subscriber in partition " + key);
  }
  return e;
}
}  // namespace

fdds::Publisher* Participant::PublisherIn(const std::string& partition) {
  if (partition.empty()) return publisher_;
  return InPartition(partition_publishers_, {partition}, fdds::PUBLISHER_QOS_DEFAULT,
                     [&](const fdds::PublisherQos& q) { return participant_->create_publisher(q); });
}

fdds::Subscriber* Participant::SubscriberIn(const std::vector<std::string>& partitions) {
  if (partitions.empty()) return subscriber_;
  return InPartition(partition_subscribers_, partitions, fdds::SUBSCRIBER_QOS_DEFAULT,
                     [&](const fdds::SubscriberQos& q) { return participant_->create_subscriber(q); });
}

void Participant::MarkLossy(const eprosima::fastrtps::rtps::GUID_t& guid) {
  if (gate_) gate_->Mark(guid.entityId);
}

std::uint64_t Participant::link_datagrams_dropped() const { return gate_ ? gate_->dropped_.load() : 0; }
std::uint64_t Participant::link_datagrams_sent() const { return gate_ ? gate_->sent_.load() : 0; }

namespace {
template <typename Qos>
void Apply(Qos& q, const TopicQos& t) {
  q.reliability().kind = t.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  q.durability().kind = t.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  if (t.keep_all) {
    q.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  } else {
    q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = t.depth;
  }
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  const int per_instance = t.keep_all ? kMaxKeepAll : t.depth;
  q.resource_limits().max_instances = kMaxInstances;
  q.resource_limits().max_samples_per_instance = per_instance;
  q.resource_limits().max_samples = per_instance * kMaxInstances;
  q.resource_limits().allocated_samples = std::min(per_instance, 64);
}
}  // namespace

fdds::DataWriterQos Participant::WriterQos(const TopicQos& t) const {
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  Apply(q, t);
  q.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(0, 100000000);
  q.reliable_writer_qos().times.heartbeatPeriod = heartbeat_period_;
  return q;
}

fdds::DataReaderQos Participant::ReaderQos(const TopicQos& t) {
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  Apply(q, t);
  return q;
}

}  // namespace auvmap::dds
