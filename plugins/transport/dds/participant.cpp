#include "participant.h"

#include <map>
#include <mutex>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

namespace roadwork::dds {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastdds::rtps;

bool parse_transport(const std::string& text, TransportKind* out) {
  if (text == "default") *out = TransportKind::kDefault;
  else if (text == "loopback") *out = TransportKind::kLoopback;
  else if (text == "shm") *out = TransportKind::kSharedMemory;
  else return false;
  return true;
}

std::shared_ptr<Participant> Participant::create(int domain, TransportKind transport, const std::string& name,
                                                 std::string* error) {
  fdds::DomainParticipantQos qos = fdds::PARTICIPANT_QOS_DEFAULT;
  qos.name(name);
  if (transport == TransportKind::kLoopback) {
    // UDP bound to 127.0.0.1 only; discovery by unicast to the well-known ports of the first
    // participants on 127.0.0.1, since multicast does not travel on the loopback interface.
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.emplace_back("127.0.0.1");
    // A camera frame is 5 MB in 64 KB fragments: socket buffers of the default size overflow
    // at once and every lost fragment waits for a repair. The kernel caps the request at
    // net.core.rmem_max / wmem_max.
    udp->sendBufferSize = udp->receiveBufferSize = 16u << 20;
    // Discovery without multicast tries the well-known ports of the first N participant ids on
    // 127.0.0.1; a process with many participants over its life (tests) gets ids beyond the
    // default 4.
    udp->maxInitialPeersRange = 64;
    qos.transport().use_builtin_transports = false;
    qos.transport().user_transports.push_back(udp);
    eprosima::fastrtps::rtps::Locator_t peer;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, 127, 0, 0, 1);
    qos.wire_protocol().builtin.initialPeersList.push_back(peer);
    eprosima::fastrtps::rtps::Locator_t local;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(local, 127, 0, 0, 1);
    qos.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(local);
    qos.wire_protocol().default_unicast_locator_list.push_back(local);
  } else if (transport == TransportKind::kSharedMemory) {
    qos.transport().use_builtin_transports = false;
    // Segments large enough for camera frames (the default 512 KB segment takes no 5 MB message).
    auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
    shm->segment_size(64u << 20);
    shm->max_message_size(32u << 20);
    qos.transport().user_transports.push_back(shm);
  }
  fdds::DomainParticipant* p = fdds::DomainParticipantFactory::get_instance()->create_participant(domain, qos);
  if (!p) {
    *error = "Fast DDS could not create a participant on domain " + std::to_string(domain);
    return nullptr;
  }
  return std::shared_ptr<Participant>(new Participant(p));
}

std::shared_ptr<Participant> Participant::shared(int domain, TransportKind transport, std::string* error) {
  static std::mutex mutex;
  static std::map<std::pair<int, int>, std::weak_ptr<Participant>> live;
  std::lock_guard<std::mutex> lock(mutex);
  auto& slot = live[{domain, static_cast<int>(transport)}];
  if (auto p = slot.lock()) return p;
  auto p = create(domain, transport, "roadwork", error);
  slot = p;
  return p;
}

Participant::~Participant() {
  if (!participant_) return;
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

namespace {

// The choices readers and writers share, on either's QoS.
template <class Qos>
Qos with_choice(Qos qos, const QosChoice& q) {
  qos.reliability().kind = q.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.history().kind = q.depth > 0 ? fdds::KEEP_LAST_HISTORY_QOS : fdds::KEEP_ALL_HISTORY_QOS;
  if (q.depth > 0) qos.history().depth = q.depth;
  qos.durability().kind = q.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  return qos;
}

}  // namespace

fdds::DataWriterQos writer_qos(const QosChoice& q) {
  fdds::DataWriterQos w = with_choice(fdds::DATAWRITER_QOS_DEFAULT, q);
  // Repairs after 100 ms rather than Fast DDS's 3 s heartbeat: a lost fragment of a frame
  // otherwise stalls the stream for seconds.
  w.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100000000);
  return w;
}

fdds::DataReaderQos reader_qos(const QosChoice& q) { return with_choice(fdds::DATAREADER_QOS_DEFAULT, q); }

}  // namespace roadwork::dds
