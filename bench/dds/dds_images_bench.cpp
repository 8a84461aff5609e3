// 1820x940 bgr8 camera frames from one process to another over Fast DDS, two ways side by side:
//   bare     the generated sensor_msgs::msg::dds_::Image_ written and taken with the plain DDS
//            API, the bytes never touched
//   project  what dds.image_out and dds.image_in do: the SDK image written straight into the
//            payload (ImageDirectPubSubType), taken and converted with its checks (from_ros_taking)
// each over UDP on loopback and over shared memory. Per run: frames/s received when the publisher
// sends as fast as it can (reliable, keep all, 8 in flight), and latency p50 / p99 (publish to converted
// frame in the subscriber, CLOCK_MONOTONIC, system-wide) at the camera's 20 frames/s.
//
//   build/bin/bench_dds_images [--frames N] [--repeat R]
//
// Printed per variant: the median over the repeats, and the project's cost as a ratio to bare.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "image_direct.h"
#include "participant.h"
#include "ros2_convert.h"
#include "sensor_msgs/msg/ImagePubSubTypes.h"

extern char** environ;

namespace {

std::string g_self;  // this program, for the subscriber process
namespace fdds = eprosima::fastdds::dds;
using Img = sensor_msgs::msg::dds_::Image_;
constexpr int kWidth = 1820, kHeight = 940;

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

struct Endpoint {
  std::shared_ptr<roadwork::dds::Participant> participant;
  fdds::Topic* topic = nullptr;
  fdds::Publisher* pub = nullptr;
  fdds::Subscriber* sub = nullptr;
  fdds::DataWriter* writer = nullptr;
  fdds::DataReader* reader = nullptr;
};

Endpoint endpoint(int domain, roadwork::dds::TransportKind t, bool writer, bool project) {
  Endpoint e;
  std::string error;
  e.participant = roadwork::dds::Participant::create(domain, t, "bench", &error);
  if (!e.participant) {
    std::fprintf(stderr, "bench_dds_images: %s\n", error.c_str());
    std::exit(1);
  }
  fdds::TypeSupport type(project ? static_cast<fdds::TopicDataType*>(new roadwork::dds::ImageDirectPubSubType())
                                 : new sensor_msgs::msg::dds_::Image_PubSubType());
  type.register_type(e.participant->get());
  e.topic = e.participant->get()->create_topic("rt/bench/image", type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  // Reliable, keep all, at most 8 frames in flight: a writer ahead of its reader waits, so the
  // frames/s received is what the path carries, and nothing is dropped.
  roadwork::dds::QosChoice q;
  q.depth = 0;
  if (writer) {
    fdds::DataWriterQos w = roadwork::dds::writer_qos(q);
    w.resource_limits().max_samples = w.resource_limits().max_samples_per_instance = 8;
    w.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(10, 0);
    e.pub = e.participant->get()->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    e.writer = e.pub->create_datawriter(e.topic, w);
  } else {
    fdds::DataReaderQos r = roadwork::dds::reader_qos(q);
    r.resource_limits().max_samples = r.resource_limits().max_samples_per_instance = 8;
    e.sub = e.participant->get()->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    e.reader = e.sub->create_datareader(e.topic, r);
  }
  return e;
}

// Child: takes frames until `count` arrived or 30 s passed; writes "received fps p50 p99" to fd.
void subscriber(int domain, roadwork::dds::TransportKind t, bool project, int count, int fd) {
  Endpoint e = endpoint(domain, t, false, project);
  std::vector<double> latency_ms;
  Img msg;
  fdds::SampleInfo info;
  std::int64_t first = 0, last = 0;
  int got = 0;
  const std::int64_t give_up = now_ns() + 30000000000LL;
  // Until `count` frames, or 1 s without one once they flow, or 30 s.
  while (got < count && now_ns() < give_up && !(got > 0 && now_ns() - last > 1000000000LL)) {
    if (e.reader->take_next_sample(&msg, &info) != ReturnCode_t::RETCODE_OK) {
      e.reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 20000000));
      continue;
    }
    if (!info.valid_data) continue;
    std::int64_t sent = static_cast<std::int64_t>(msg.header().stamp().sec()) * 1000000000LL + msg.header().stamp().nanosec();
    if (project) {
      roadwork::Image im;
      roadwork::Timestamp stamp = 0;
      std::string why;
      if (!roadwork::dds::from_ros_taking(msg, &im, &stamp, &why)) continue;  // as dds.image_in does
      sent = stamp;
    }
    const std::int64_t t = now_ns();
    if (got == 0) first = t;
    last = t;
    latency_ms.push_back((t - sent) * 1e-6);
    ++got;
  }
  std::sort(latency_ms.begin(), latency_ms.end());
  auto pct = [&](double q) { return latency_ms.empty() ? 0.0 : latency_ms[std::min(latency_ms.size() - 1, size_t(q * latency_ms.size()))]; };
  const double fps = got > 1 ? (got - 1) / ((last - first) * 1e-9) : 0.0;
  char line[128];
  const int n = std::snprintf(line, sizeof line, "%d %.2f %.3f %.3f\n", got, fps, pct(0.5), pct(0.99));
  if (write(fd, line, static_cast<size_t>(n)) != n) std::exit(1);
}

struct Result {
  int received = 0;
  double fps = 0, p50 = 0, p99 = 0;
};

// One run: a subscriber process, this process publishing `count` frames at `rate_hz` (0: flat out).
Result run(int domain, roadwork::dds::TransportKind t, bool project, int count, double rate_hz) {
  // The subscriber is this program again, started fresh: a fork of a process that has had a
  // DDS participant inherits Fast DDS's singletons without their threads.
  int pipefd[2];
  if (pipe(pipefd) != 0) std::exit(1);
  const std::string fd = std::to_string(pipefd[1]);
  const std::string args[] = {g_self, "--subscriber", std::to_string(domain), std::to_string(static_cast<int>(t)),
                              project ? "1" : "0", std::to_string(count), fd};
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, g_self.c_str(), nullptr, nullptr, argv.data(), environ) != 0) std::exit(1);
  close(pipefd[1]);
  Endpoint e = endpoint(domain, t, true, project);
  fdds::PublicationMatchedStatus st;
  const std::int64_t give_up = now_ns() + 20000000000LL;
  while (now_ns() < give_up && (e.writer->get_publication_matched_status(st) != ReturnCode_t::RETCODE_OK || st.current_count < 1))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let the reader see us too
  roadwork::Image frame;
  frame.width = kWidth;
  frame.height = kHeight;
  frame.step = kWidth * 3;
  frame.data.resize(static_cast<size_t>(frame.step) * kHeight);
  for (size_t i = 0; i < frame.data.size(); ++i) frame.data[i] = static_cast<std::uint8_t>(i * 31);
  Img bare = roadwork::dds::to_ros(frame, 0);
  const std::int64_t period = rate_hz > 0 ? static_cast<std::int64_t>(1e9 / rate_hz) : 0;
  std::int64_t next = now_ns();
  for (int i = 0; i < count; ++i) {
    if (period) {
      while (now_ns() < next) std::this_thread::sleep_for(std::chrono::microseconds(200));
      next += period;
    }
    const std::int64_t t = now_ns();
    if (project) {
      roadwork::dds::DirectImage m{&frame, t};  // as dds.image_out writes
      e.writer->write(&m);
    } else {
      bare.header().stamp().sec(static_cast<std::int32_t>(t / 1000000000LL));
      bare.header().stamp().nanosec(static_cast<std::uint32_t>(t % 1000000000LL));
      e.writer->write(&bare);
    }
  }
  char buf[128] = {0};
  const ssize_t n = read(pipefd[0], buf, sizeof buf - 1);
  close(pipefd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  Result r;
  if (n > 0) std::sscanf(buf, "%d %lf %lf %lf", &r.received, &r.fps, &r.p50, &r.p99);
  return r;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  g_self = argv[0];
  if (argc == 7 && std::strcmp(argv[1], "--subscriber") == 0) {
    subscriber(std::atoi(argv[2]), static_cast<roadwork::dds::TransportKind>(std::atoi(argv[3])), argv[4][0] == '1',
               std::atoi(argv[5]), std::atoi(argv[6]));
    return 0;
  }
  int frames = 200, repeat = 3;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--frames") == 0) frames = std::max(10, std::atoi(argv[i + 1]));
    else if (std::strcmp(argv[i], "--repeat") == 0) repeat = std::max(1, std::atoi(argv[i + 1]));
  }
  std::printf("%-10s %-8s %12s %10s %10s %10s\n", "transport", "path", "max_fps", "p50_ms", "p99_ms", "lost_at_20");
  int domain = 60 + static_cast<int>(getpid() % 100);
  for (auto [t, name] : {std::pair{roadwork::dds::TransportKind::kLoopback, "loopback"},
                         {roadwork::dds::TransportKind::kSharedMemory, "shm"}}) {
    double bare_fps = 0, bare_p50 = 0;
    for (bool project : {false, true}) {
      std::vector<double> fps, p50, p99, lost;
      for (int r = 0; r < repeat; ++r) {
        fps.push_back(run(domain++, t, project, frames, 0).fps);
        const Result paced = run(domain++, t, project, frames / 4, 20.0);
        p50.push_back(paced.p50);
        p99.push_back(paced.p99);
        lost.push_back(frames / 4 - paced.received);
      }
      std::printf("%-10s %-8s %12.1f %10.2f %10.2f %10.0f", name, project ? "project" : "bare", median(fps), median(p50),
                  median(p99), median(lost));
      if (!project) {
        bare_fps = median(fps);
        bare_p50 = median(p50);
        std::printf("\n");
      } else {
        std::printf("   (bare/project fps %.2fx, p50 %.2fx)\n", bare_fps / std::max(1e-9, median(fps)),
                    median(p50) / std::max(1e-9, bare_p50));
      }
      std::fflush(stdout);
    }
  }
  return 0;
}
