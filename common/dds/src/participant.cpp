#include "auvmap/dds/participant.hpp"

#include <algorithm>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "auvmap/common/demand.hpp"

namespace auvmap::dds {

namespace fdds = eprosima::fastdds::dds;

TransportProfile ParseTransport(const std::string& name) {
  if (name == "default") return TransportProfile::kDefault;
  if (name == "localhost") return TransportProfile::kLocalhost;
  throw InputError("--transport = " + name + ": must be default or localhost");
}

Participant::Participant(int domain_id, const std::string& name, TransportProfile transport) : domain_id_(domain_id) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // The XML profiles (FASTRTPS_DEFAULT_PROFILES_FILE, or
  // DEFAULT_FASTRTPS_PROFILES.xml here) before the default QoS is read, so
  // the default transport takes a deployment's profile.
  factory->load_profiles();
  fdds::DomainParticipantQos qos;
  factory->get_default_participant_qos(qos);
  qos.name(name);
  if (transport == TransportProfile::kLocalhost) {
    qos.transport().use_builtin_transports = false;
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.push_back("127.0.0.1");
    udp->maxInitialPeersRange = 32;
    qos.transport().user_transports.push_back(udp);
    eprosima::fastrtps::rtps::Locator_t peer;
    peer.kind = LOCATOR_KIND_UDPv4;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, 127, 0, 0, 1);
    qos.wire_protocol().builtin.initialPeersList.push_back(peer);
    // Unicast discovery has no multicast to fall back on: announce often
    // so a participant that started first finds a late one quickly.
    auto& disc = qos.wire_protocol().builtin.discovery_config;
    disc.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(0, 250000000);
    disc.initial_announcements.count = 10;
  }
  participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(domain_id), qos);
  if (!participant_) throw std::runtime_error("cannot create the DDS participant on domain " + std::to_string(domain_id));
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

fdds::DataWriterQos Participant::WriterQos(const TopicQos& t) {
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  Apply(q, t);
  q.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(0, 100000000);
  // A lost packet is resent after the reader's NACK, which answers the
  // writer's heartbeat: Fast DDS's default heartbeat of 3 s makes every
  // loss cost seconds on a lossy link. 250 ms keeps repair in step with the
  // mission at little cost (one small message per matched reader).
  q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 250000000);
  return q;
}

fdds::DataReaderQos Participant::ReaderQos(const TopicQos& t) {
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  Apply(q, t);
  return q;
}

}  // namespace auvmap::dds
