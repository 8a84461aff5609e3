// Fast DDS participant setup, in one place: everything else in the transport sees a participant
// that is already configured (domain, transport, partition) and never the QoS ceremony.
#pragma once

#include <memory>
#include <string>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

namespace roadwork::dds {

// Which transports a participant uses. kLoopback keeps all traffic, discovery included, on
// 127.0.0.1 (tests, one machine); kSharedMemory uses the host's shared memory only; kDefault is
// Fast DDS's own choice (UDP on every interface plus shared memory), what a ROS 2 car uses.
enum class TransportKind { kDefault, kLoopback, kSharedMemory };

bool parse_transport(const std::string& text, TransportKind* out);

struct QosChoice {
  bool reliable = true;
  int depth = 10;              // keep-last history depth; 0: keep all
  bool transient_local = false;  // late joiners get the last `depth` samples
};

class Participant {
 public:
  // Null (and `error` set) when Fast DDS refuses the configuration.
  static std::shared_ptr<Participant> create(int domain, TransportKind transport, const std::string& name,
                                             std::string* error);
  // One participant per domain and transport in a process, shared by all its DDS nodes: each
  // participant runs its own discovery and threads, and a graph may have a dozen DDS nodes.
  static std::shared_ptr<Participant> shared(int domain, TransportKind transport, std::string* error);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  eprosima::fastdds::dds::DomainParticipant* get() const { return participant_; }

 private:
  explicit Participant(eprosima::fastdds::dds::DomainParticipant* p) : participant_(p) {}
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
};

eprosima::fastdds::dds::DataWriterQos writer_qos(const QosChoice& q);
eprosima::fastdds::dds::DataReaderQos reader_qos(const QosChoice& q);

}  // namespace roadwork::dds
