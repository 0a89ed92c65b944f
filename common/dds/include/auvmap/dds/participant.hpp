#pragma once
/// \file
/// Participant: one process's DDS participant with the auvmap topics, their
/// QoS as the topic table of the README states, and typed readers and
/// writers.
///
/// Transports. `kDefault` leaves Fast DDS's defaults (shared memory plus
/// UDPv4 with multicast discovery) or whatever the XML profile named by
/// FASTRTPS_DEFAULT_PROFILES_FILE sets: the choice for vehicles and hosts on
/// a network. `kLocalhost` keeps every packet on this host: UDPv4 bound to
/// 127.0.0.1 only, with unicast discovery to the well-known ports of the
/// first 32 participants of the domain there. Tests and single-host runs
/// use it.
///
/// Lossy links without namespaces. With `link_loss` > 0 (localhost only)
/// the UDP transport is Fast DDS's test transport, and the participant drops
/// that share of the datagrams it sends on the topics that cross the links
/// between vehicles and to shore (TopicQos::vehicle_link), chosen at random
/// per datagram: data, heartbeats, gaps and acknowledgements alike, so the
/// reliable protocol and the anti-entropy have to repair the losses as on a
/// real link. A datagram is recognised by the sending endpoint of each of
/// its submessages. The links to the simulator (navigation, samples, clock,
/// commands, truth) and discovery stay lossless, as the vehicle's internal
/// network would be.
///
/// Lifetime: readers and writers belong to the participant; the destructor
/// deletes every entity it made before the participant itself (needed for
/// clean exits, and with DDS Security). Readers never call back into user
/// code: the owner takes samples from its own loop.
///
/// Thread safety: one thread per participant, except Reader::Wait, which may
/// block while other threads write.

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "auvmap/common/partitions.hpp"
#include "auvmapPubSubTypes.h"

namespace auvmap {
struct Scenario;
}

namespace auvmap::dds {

enum class TransportProfile { kDefault, kLocalhost };

/// DDS Security with Fast DDS's built-in plugins (PKI-DH authentication,
/// Access-Permissions, AES-GCM-GMAC encryption) for one participant, from
/// the files `auvmap certs` writes into `dir`: ca.pem, governance.p7s and
/// the identity's <identity>.pem, .key and .permissions.p7s. The identity
/// is the participant's role: sim, fieldserver, operator or agent-<id>.
/// An empty dir: security off.
struct Security {
  std::string dir;
  std::string identity;
  bool on() const { return !dir.empty(); }
  /// \throws InputError naming the first file missing.
  void Check() const;
};

/// "default" | "localhost". \throws InputError naming the value.
TransportProfile ParseTransport(const std::string& name);

/// The DDS partition of what belongs to one vehicle alone (partitions.hpp):
/// with security each agent's permissions name its own partition alone, so
/// no other identity can write there.
inline std::string VehiclePartition(std::uint16_t vehicle_id) { return partition::Of(vehicle_id); }
/// The vehicle whose partition `name` is (partition::VehicleOf).
inline std::optional<std::uint16_t> PartitionVehicle(const std::string& name) { return partition::VehicleOf(name); }
/// Every vehicle's partition (a reader of all: tests, tools).
inline constexpr const char* kEveryVehicle = partition::kEveryVehicle;

/// Where each remote writer this participant discovered publishes: its
/// partitions by GUID, kept for the participant's life (a writer's samples
/// may still be waiting after it left). Fed by the middleware's discovery
/// thread before the writer is matched (so before any of its samples is
/// received); read by the owner's loop, hence the lock.
class WriterPartitions {
 public:
  void Set(const eprosima::fastrtps::rtps::GUID_t& writer, std::vector<std::string> partitions);
  /// The vehicle whose partition alone the writer publishes in; nullopt
  /// for a writer in none, in several, in a pattern, or not discovered.
  std::optional<std::uint16_t> VehicleOf(const eprosima::fastrtps::rtps::GUID_t& writer) const;

 private:
  mutable std::mutex mutex_;
  std::map<eprosima::fastrtps::rtps::GUID_t, std::vector<std::string>> partitions_;
};

/// Who each remote participant is, and which of them the fleet's authority
/// withdrew (security on). A participant's identity is its certificate's
/// subject, from the identity token it announces; authentication checks
/// that the certificate it proves it holds has that subject, so a
/// participant cannot pass for another. Withdraw names subjects (the
/// withdrawal list's); from then on every sample written by a
/// participant with one of them is dropped before its owner takes it, on
/// every topic but two (kKeptFromWithdrawn), and counted by topic: its
/// measurements, digests and repair requests and answers, so it can no
/// longer feed the maps nor draw the fleet's repair traffic. Its vehicle's
/// plans and statuses are still taken: the vehicle is still in the water,
/// its peers must still avoid it and the operator see where it is, and
/// each is checked against the partition its writer publishes in, so it
/// speaks for its own vehicle alone. This ends at once what a withdrawn
/// participant already authenticated can write, which Fast DDS 2.9 cannot
/// (its identity_crl is read when a participant is created and checked at
/// handshakes; ignore_participant is not implemented). Fed by the
/// middleware's discovery thread; read by the owner's loop, hence the lock.
class RemoteIdentities {
 public:
  void Set(const eprosima::fastrtps::rtps::GuidPrefix_t& participant, const std::string& subject);
  /// Adds subjects (either printed form: SubjectKey) to those withdrawn;
  /// returns how many participants discovered so far are now cut off.
  std::size_t Withdraw(const std::vector<std::string>& subjects);
  /// True (and counted under `topic`) when `writer` belongs to a
  /// withdrawn participant.
  bool Drop(const eprosima::fastrtps::rtps::GUID_t& writer, const char* topic);
  /// Samples dropped so far, by topic.
  std::map<std::string, std::uint64_t> dropped() const;

 private:
  mutable std::mutex mutex_;
  std::map<eprosima::fastrtps::rtps::GuidPrefix_t, std::string> subjects_;  // SubjectKey form
  std::set<std::string> withdrawn_;
  std::map<std::string, std::uint64_t> dropped_;
  std::atomic<bool> any_{false};  // fast path without the lock: nothing withdrawn yet
};

/// A sample with the vehicle whose partition its writer publishes in
/// (WriterPartitions::VehicleOf).
template <typename T>
struct Sourced {
  T sample;
  std::optional<std::uint16_t> writer_vehicle;
};

/// Empty when a sample that names vehicle `named` (in `field`) was written
/// in that vehicle's partition; else why `what` is refused, naming the
/// field, the value, where it was written and the rule.
std::string WrongPartition(const std::string& what, const std::string& field, std::uint16_t named,
                           std::optional<std::uint16_t> writer_vehicle);

/// The scenario's vehicles' ids, but `except` (an agent's own).
std::vector<std::uint16_t> FleetVehicles(const Scenario& s, std::optional<std::uint16_t> except = std::nullopt);

/// Participants on the host beyond a mission's own that its unicast
/// discovery reaches first (an operator's console, a test tool, a restarted
/// process before its old port is free). One beyond them still finds the
/// mission: its own announcements reach every port below 100, and those it
/// reaches answer it.
inline constexpr int kSpareParticipants = 8;
/// The mission's participants: one agent per vehicle, the simulator and
/// the field server.
inline int MissionProcesses(std::size_t vehicles) { return static_cast<int>(vehicles) + 2; }

/// The QoS intent of one topic (README topic table).
struct TopicQos {
  bool reliable = true;
  bool transient_local = false;
  bool keep_all = false;
  int depth = 1;  ///< keep-last depth per instance when !keep_all
  /// Crosses the links between vehicles and to shore (not the vehicle's
  /// own network to its navigation and sensors).
  bool vehicle_link = false;
};

/// Resource limits on every reader and writer, so a flood of samples or of
/// new keys cannot exhaust memory: at most kMaxInstances keys (vehicle,
/// origin or agent ids; the Digest's bound) and, for keep-all topics,
/// kMaxKeepAll samples held per key (a reliable writer then waits for the
/// reader, up to 100 ms). Memory is taken as samples arrive, not up front.
constexpr int kMaxInstances = 256;
constexpr int kMaxKeepAll = 4096;

/// The name and QoS of the topic of each message type.
template <typename T>
struct TopicOf;

#define AUVMAP_TOPIC(Type, Name, Reliable, TransientLocal, KeepAll, Depth, VehicleLink)         \
  template <>                                                                                \
  struct TopicOf<::auvmap::Type> {                                                           \
    using PubSub = ::auvmap::Type##PubSubType;                                               \
    static constexpr const char* kName = Name;                                              \
    static TopicQos Qos() { return TopicQos{Reliable, TransientLocal, KeepAll, Depth, VehicleLink}; } \
  };
AUVMAP_TOPIC(Clock, "auvmap/clock", true, true, false, 1, false)
AUVMAP_TOPIC(NavEstimate, "auvmap/nav", true, false, false, 1, false)
// Samples: the last 4096 per vehicle stay with the writer (transient
// local), so an agent that starts late or restarts gets those it missed;
// it skips the ones it has already turned into measurements by their seq.
AUVMAP_TOPIC(SensorSample, "auvmap/sample", true, true, false, 4096, false)
AUVMAP_TOPIC(ActuatorCommand, "auvmap/actuators", true, false, false, 1, false)
AUVMAP_TOPIC(SetpointCommand, "auvmap/setpoints", true, false, false, 1, false)
// Truth snapshots: the last 4 (transient local), so a field server whose
// loop is slow at its start does not lose step 0's to step 10's before it
// takes it (keep-last 1 did, in a fast lockstep mission, and step 0 then
// had no RMSE).
AUVMAP_TOPIC(TruthSnapshot, "auvmap/truth", true, true, false, 4, false)
// Measurements: a late joiner gets each origin's last 4096 from every
// writer (transient local); older ones come by repair.
AUVMAP_TOPIC(Measurement, "auvmap/measurement", true, true, false, 4096, true)
AUVMAP_TOPIC(MeasurementBatch, "auvmap/repair", true, false, false, 16, true)
AUVMAP_TOPIC(RepairRequest, "auvmap/repair_request", true, false, false, 4, true)
AUVMAP_TOPIC(Digest, "auvmap/digest", false, false, false, 1, true)
AUVMAP_TOPIC(PlannedPath, "auvmap/plan", true, true, false, 4, true)
AUVMAP_TOPIC(MissionWeights, "auvmap/weights", true, true, false, 1, true)
AUVMAP_TOPIC(Withdrawals, "auvmap/withdrawals", true, true, false, 1, true)
AUVMAP_TOPIC(AgentStatus, "auvmap/status", false, false, false, 1, true)
AUVMAP_TOPIC(CommsLinks, "auvmap/links", true, true, false, 1, false)
// Acoustic frames between a participant and its modem: the vehicle's own
// bus, not the fleet's links (the acoustic channel is the link).
AUVMAP_TOPIC(ModemFrame, "auvmap/modem_tx", true, false, false, 8, false)
AUVMAP_TOPIC(ModemReception, "auvmap/modem_rx", true, false, false, 32, false)
#undef AUVMAP_TOPIC

class Participant;
class LinkLossGate;

/// The bytes a sample takes on the wire (its CDR serialization).
template <typename T>
std::size_t WireBytes(const T& sample) {
  static typename TopicOf<T>::PubSub type;
  return type.getSerializedSizeProvider(const_cast<T*>(&sample))();
}

/// Seconds as the middleware's duration.
inline eprosima::fastrtps::Duration_t ToDuration(double seconds) {
  const auto sec = static_cast<std::int32_t>(seconds);
  return eprosima::fastrtps::Duration_t(sec, static_cast<std::uint32_t>((seconds - sec) * 1e9));
}

/// The topics still taken from a withdrawn identity's participant
/// (RemoteIdentities): where its vehicle is and is going.
template <typename T>
inline constexpr bool kKeptFromWithdrawn = false;
template <>
inline constexpr bool kKeptFromWithdrawn<::auvmap::PlannedPath> = true;
template <>
inline constexpr bool kKeptFromWithdrawn<::auvmap::AgentStatus> = true;

template <typename T>
class Writer {
 public:
  /// False when the middleware refused the sample (logged by the caller).
  bool Write(const T& sample) {
    T copy = sample;
    return writer_->write(&copy);
  }
  /// Readers currently matched.
  int matched() const;
  /// Blocks until every matched reliable reader has acknowledged what was
  /// written, or seconds pass; true if all did. Call before exiting so the
  /// last samples are not lost with the participant.
  bool WaitForAcks(double seconds) {
    return writer_->wait_for_acknowledgments(ToDuration(seconds)) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }

 private:
  friend class Participant;
  explicit Writer(eprosima::fastdds::dds::DataWriter* w) : writer_(w) {}
  eprosima::fastdds::dds::DataWriter* writer_;
};

template <typename T>
class Reader {
 public:
  /// Appends every sample waiting; returns how many.
  std::size_t TakeAll(std::vector<T>& out) {
    std::size_t n = 0;
    T sample;
    eprosima::fastdds::dds::SampleInfo info;
    while (reader_->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || Withdrawn(info)) continue;
      out.push_back(sample);
      ++n;
    }
    return n;
  }
  /// Appends every sample waiting with its writer's vehicle partition;
  /// returns how many.
  std::size_t TakeAllSourced(std::vector<Sourced<T>>& out) {
    std::size_t n = 0;
    T sample;
    eprosima::fastdds::dds::SampleInfo info;
    while (reader_->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || Withdrawn(info)) continue;
      out.push_back(Sourced<T>{sample, writers_->VehicleOf(eprosima::fastrtps::rtps::iHandle2GUID(info.publication_handle))});
      ++n;
    }
    return n;
  }
  /// Blocks until a sample is waiting or seconds pass; true if one is.
  bool Wait(double seconds);

 private:
  friend class Participant;
  using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
  Reader(eprosima::fastdds::dds::DataReader* r, const WriterPartitions* writers, RemoteIdentities* identities)
      : reader_(r), writers_(writers), identities_(identities) {}
  bool Withdrawn(const eprosima::fastdds::dds::SampleInfo& info) {
    if constexpr (kKeptFromWithdrawn<T>) return false;
    return identities_->Drop(eprosima::fastrtps::rtps::iHandle2GUID(info.publication_handle), TopicOf<T>::kName);
  }
  eprosima::fastdds::dds::DataReader* reader_;
  const WriterPartitions* writers_;
  RemoteIdentities* identities_;
};

/// What each vehicle writes in its own partition (plans, statuses), read
/// from a set of vehicles. Split (with security): one reader per vehicle's
/// partition, so each vehicle's samples have a history of their own and
/// what one writer floods into its own partition, under another vehicle's
/// id, cannot push that vehicle's out of a shared keep-last history before
/// it is taken. Whole (without security, where any participant may write
/// in any partition): one reader of every vehicle's partition. Either way
/// each sample comes with the vehicle whose partition alone its writer
/// announced (Sourced), and the split readers keep only the vehicle that
/// partition is (a writer announcing another is handed on as in none).
template <typename T>
class VehicleReaders {
 public:
  std::size_t TakeAllSourced(std::vector<Sourced<T>>& out) {
    std::size_t n = 0;
    for (auto& [vehicle, reader] : readers_) {
      const std::size_t first = out.size();
      n += reader.TakeAllSourced(out);
      if (!vehicle) continue;
      for (std::size_t i = first; i < out.size(); ++i)
        if (out[i].writer_vehicle != vehicle) out[i].writer_vehicle.reset();
    }
    return n;
  }
  /// How many readers (1 whole, one per vehicle split).
  std::size_t readers() const { return readers_.size(); }

 private:
  friend class Participant;
  /// nullopt: the reader of every vehicle's partition.
  std::vector<std::pair<std::optional<std::uint16_t>, Reader<T>>> readers_;
};

class Participant {
 public:
  /// \throws std::runtime_error when the middleware cannot create it (with
  /// security: also when the files are not accepted); InputError when
  /// link_loss is not in [0, 1), or > 0 without kLocalhost or with
  /// security (the gate reads the submessages the plugins encrypt), or when
  /// a security file is missing.
  ///
  /// `mission_processes`: with kLocalhost, how many participants the
  /// mission has on this host (its vehicles, simulator and field server);
  /// unicast discovery then announces to that many ports and
  /// kSpareParticipants more instead of 100 (0: 100); on any transport,
  /// beyond 16 the reliable writers' heartbeat period grows with it.
  Participant(int domain_id, const std::string& name, TransportProfile transport, double link_loss = 0.0,
              std::uint64_t loss_seed = 0, const Security& security = {}, int mission_processes = 0);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  /// A writer in the default partition, or in `partition` (a vehicle's
  /// own topics: VehiclePartition(id)).
  template <typename T>
  Writer<T> MakeWriter(const std::string& partition = "") {
    auto* topic = TopicFor<T>();
    auto* w = PublisherIn(partition)->create_datawriter(topic, WriterQos(TopicOf<T>::Qos()));
    if (!w) throw std::runtime_error(std::string("cannot create a writer on ") + TopicOf<T>::kName);
    if (TopicOf<T>::Qos().vehicle_link) MarkLossy(w->guid());
    return Writer<T>(w);
  }
  /// A reader in the default partition, or in `partition` (which may be a
  /// pattern: kEveryVehicle).
  template <typename T>
  Reader<T> MakeReader(const std::string& partition = "") {
    return MakeReader<T>(partition.empty() ? std::vector<std::string>{} : std::vector<std::string>{partition});
  }
  /// A reader in each of `partitions` (none: the default partition).
  template <typename T>
  Reader<T> MakeReader(const std::vector<std::string>& partitions) {
    auto* topic = TopicFor<T>();
    auto* r = SubscriberIn(partitions)->create_datareader(topic, ReaderQos(TopicOf<T>::Qos()));
    if (!r) throw std::runtime_error(std::string("cannot create a reader on ") + TopicOf<T>::kName);
    if (TopicOf<T>::Qos().vehicle_link) MarkLossy(r->guid());
    return Reader<T>(r, writers_.get(), identities_.get());
  }

  /// Readers of `vehicles`' partitions (VehicleReaders): split when
  /// `split`, else one of every vehicle's.
  template <typename T>
  VehicleReaders<T> MakeVehicleReaders(const std::vector<std::uint16_t>& vehicles, bool split) {
    VehicleReaders<T> r;
    if (!split) {
      r.readers_.emplace_back(std::nullopt, MakeReader<T>(kEveryVehicle));
    } else {
      for (std::uint16_t v : vehicles) r.readers_.emplace_back(v, MakeReader<T>(VehiclePartition(v)));
    }
    return r;
  }

  int domain_id() const { return domain_id_; }
  bool secure() const { return secure_; }
  /// Drops from now on what participants with these certificate subjects
  /// write (RemoteIdentities::Withdraw); returns how many discovered
  /// participants that cuts off.
  std::size_t Withdraw(const std::vector<std::string>& subjects) { return identities_->Withdraw(subjects); }
  /// Samples of withdrawn participants dropped, by topic.
  std::map<std::string, std::uint64_t> withdrawn_samples() const { return identities_->dropped(); }
  double link_loss() const { return link_loss_; }
  /// Datagrams the link-loss gate dropped and let through (0 without one).
  std::uint64_t link_datagrams_dropped() const;
  std::uint64_t link_datagrams_sent() const;

 private:
  void MarkLossy(const eprosima::fastrtps::rtps::GUID_t& guid);
  eprosima::fastdds::dds::Publisher* PublisherIn(const std::string& partition);
  eprosima::fastdds::dds::Subscriber* SubscriberIn(const std::vector<std::string>& partitions);
  template <typename T>
  eprosima::fastdds::dds::Topic* TopicFor() {
    const std::string name = TopicOf<T>::kName;
    auto it = topics_.find(name);
    if (it != topics_.end()) return it->second;
    eprosima::fastdds::dds::TypeSupport type(new typename TopicOf<T>::PubSub());
    type.register_type(participant_);
    auto* topic = participant_->create_topic(name, type.get_type_name(), eprosima::fastdds::dds::TOPIC_QOS_DEFAULT);
    if (!topic) throw std::runtime_error("cannot create topic " + name);
    topics_[name] = topic;
    return topic;
  }
  eprosima::fastdds::dds::DataWriterQos WriterQos(const TopicQos& q) const;
  static eprosima::fastdds::dds::DataReaderQos ReaderQos(const TopicQos& q);

  int domain_id_;
  bool secure_ = false;
  double link_loss_ = 0.0;
  /// Reliable writers' heartbeat (see WriterQos).
  eprosima::fastrtps::Duration_t heartbeat_period_{0, 250000000};
  std::shared_ptr<LinkLossGate> gate_;  // shared with the transport's filter
  std::unique_ptr<WriterPartitions> writers_ = std::make_unique<WriterPartitions>();
  std::unique_ptr<RemoteIdentities> identities_ = std::make_unique<RemoteIdentities>();
  std::unique_ptr<eprosima::fastdds::dds::DomainParticipantListener> discovery_;  // feeds writers_, identities_
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::map<std::string, eprosima::fastdds::dds::Publisher*> partition_publishers_;
  std::map<std::string, eprosima::fastdds::dds::Subscriber*> partition_subscribers_;
};

template <typename T>
int Writer<T>::matched() const {
  eprosima::fastdds::dds::PublicationMatchedStatus st;
  writer_->get_publication_matched_status(st);
  return st.current_count;
}

template <typename T>
bool Reader<T>::Wait(double seconds) {
  if (seconds <= 0.0) return reader_->get_unread_count() > 0;
  return reader_->wait_for_unread_message(ToDuration(seconds));
}

}  // namespace auvmap::dds
