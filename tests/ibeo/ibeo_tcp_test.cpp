// ibeo.tcp_client against a loopback server in the test: garbage, messages split at odd byte
// boundaries, a corrupt header, a message that does not decode, a dropped connection and a server
// that comes back on the same port; every complete, valid message arrives once, in order. A port
// nobody listens on, a connect that never completes and max_messages all end in bounded time, and
// Ctrl-C ends a real-time run of a client that would otherwise wait forever.
#include <gtest/gtest.h>

#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <thread>

#include <roadwork/messages.h>
#include <roadwork/testing.h>

#include "ibeo_tcp.h"
#include "ibeo_test_support.h"
#include "run_command.h"

namespace {

using namespace ibeotest;
using roadwork::LidarObjects;
using roadwork::testing::NodeRunner;
using Clock = std::chrono::steady_clock;

const std::string kRoadwork = std::string(ROADWORK_BINARY_DIR) + "/bin/roadwork";

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// A listening socket on 127.0.0.1; port 0 picks a free one.
class Listener {
 public:
  explicit Listener(int port = 0, int backlog = 4) {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const int one = 1;
    ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(std::uint16_t(port));
    ok_ = ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 && ::listen(fd_, backlog) == 0;
    socklen_t size = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &size);
    port_ = ntohs(a.sin_port);
  }
  ~Listener() { close(); }
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  bool ok() const { return ok_; }
  int port() const { return port_; }
  // The next connection, or -1 after `seconds` without one.
  int accept(double seconds = 5.0) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, int(seconds * 1000)) <= 0) return -1;
    return ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
  }

 private:
  int fd_ = -1, port_ = 0;
  bool ok_ = false;
};

// Sends `bytes` in pieces of the given sizes (cycling), pausing between them so that the client
// sees every boundary.
void send_split(int fd, const Bytes& bytes, std::vector<std::size_t> pieces, int pause_ms = 2) {
  std::size_t at = 0, k = 0;
  while (at < bytes.size()) {
    const std::size_t n = std::min(pieces[k++ % pieces.size()], bytes.size() - at);
    ASSERT_EQ(::send(fd, bytes.data() + at, n, MSG_NOSIGNAL), ssize_t(n));
    at += n;
    std::this_thread::sleep_for(std::chrono::milliseconds(pause_ms));
  }
}

void send_all(int fd, const Bytes& bytes) { send_split(fd, bytes, {bytes.size()}, 0); }

Bytes ecu_message(int k) { return objects_message(object_list(1000 + std::uint32_t(k), 1 + k % 3), kStartNs + k * kCycleNs); }

int free_port() {
  Listener l;
  return l.port();  // closed again at once: nobody listens there
}

NodeRunner client(int port, roadwork::testing::OptionStrings options) {
  options["port"] = std::to_string(port);
  options["host"] = "127.0.0.1";
  return NodeRunner::from_type("ibeo.tcp_client", options);
}

TEST(TcpClient, ResyncsReconnectsAndDeliversEveryValidMessageInOrder) {
  Listener first;
  ASSERT_TRUE(first.ok());
  const int port = first.port();
  std::thread server([&] {
    const int a = first.accept();
    ASSERT_GE(a, 0);
    send_all(a, {0x13, 0x37, 0x00, 0xAF, 0xFE, 0xC0});  // garbage ending in most of a magic word
    send_split(a, ecu_message(0), {1, 2, 3, 5, 7, 11, 13});
    Bytes corrupt = framed(0x2280, Bytes(4, 0), kStartNs);
    corrupt[8] = 0x7F;  // payload size of 2 GiB: not a real header, the reader looks further
    send_all(a, corrupt);
    send_all(a, Bytes(33, 0xAF));
    send_all(a, ecu_message(1));
    Bytes undecodable = ecu_message(99);
    undecodable[24 + 10 + 130] = 250;  // contour count beyond the payload: skipped and counted
    send_all(a, undecodable);
    send_all(a, framed(0x2805, Bytes(17, 1), kStartNs + 150000000));  // unknown type: skipped
    send_split(a, ecu_message(2), {101, 9999}, 30);
    const Bytes cut = ecu_message(3);
    send_all(a, Bytes(cut.begin(), cut.begin() + 40));  // then the connection drops
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ::close(a);
    first.close();
    // Away for a while (the client's attempts are refused), then back on the same port.
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    Listener again(port);
    ASSERT_TRUE(again.ok());
    const int b = again.accept();
    ASSERT_GE(b, 0);
    send_all(b, ecu_message(4));
    send_split(b, ecu_message(5), {3, 17, 29});
    Bytes two = ecu_message(6);
    append(two, ecu_message(7));
    send_all(b, two);  // two messages in one segment
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ::close(b);
  });
  auto c = client(port, {{"reconnect_initial_s", "0.05"}, {"reconnect_max_s", "0.2"}, {"idle_timeout_s", "1.5"}});
  const auto t0 = Clock::now();
  const roadwork::Status st = c.run();
  server.join();
  ASSERT_TRUE(st.is_ok()) << st.to_string();
  EXPECT_LT(since(t0), 10.0);
  const auto lists = c.outputs_as<LidarObjects>("OBJECTS");
  const std::vector<int> want = {0, 1, 2, 4, 5, 6, 7};
  ASSERT_EQ(lists.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    SCOPED_TRACE(want[i]);
    EXPECT_EQ(c.outputs("OBJECTS")[i].timestamp(), want[i] * kCycleNs);  // relative to message 0
    ASSERT_EQ(lists[i]->objects.size(), size_t(1 + want[i] % 3));
    EXPECT_EQ(lists[i]->objects[0].id, 1000u + std::uint32_t(want[i]));
    EXPECT_NEAR(lists[i]->objects.back().contour[1].x(), 10.5 + want[i] % 3, 1e-6);
  }
}

TEST(TcpStream, CountsResyncBytesDropsAndTheCutOffMessageAndHonoursTheLimit) {
  Listener l;
  ASSERT_TRUE(l.ok());
  std::thread server([&] {
    const int a = l.accept();
    ASSERT_GE(a, 0);
    Bytes bytes(5, 0x11);  // garbage
    for (int k = 0; k < 3; ++k) append(bytes, ecu_message(k));
    const Bytes cut = ecu_message(3);
    append(bytes, Bytes(cut.begin(), cut.begin() + 40));
    send_all(a, bytes);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    ::close(a);
  });
  ibeo::TcpStream stream;
  ibeo::TcpOptions options;
  options.port = l.port();
  options.reconnect_initial_s = 5;  // no second connection within the test
  std::string why;
  ASSERT_TRUE(stream.open(options, &why)) << why;
  std::vector<ibeo::Message> got;
  const auto t0 = Clock::now();
  while (got.size() < 2 && since(t0) < 5) stream.poll(std::chrono::milliseconds(20), &got, 2 - got.size());
  ASSERT_EQ(got.size(), 2u);  // the limit holds the third back ...
  while (stream.stats().drops == 0 && since(t0) < 5) stream.poll(std::chrono::milliseconds(20), &got);
  server.join();
  ASSERT_EQ(got.size(), 3u);  // ... until a later call
  for (int k = 0; k < 3; ++k) EXPECT_EQ(ibeo::unix_ns_of(got[k].header.time), kStartNs + k * kCycleNs);
  const ibeo::TcpStats s = stream.stats();
  EXPECT_EQ(s.attempts, 1u);
  EXPECT_EQ(s.connections, 1u);
  EXPECT_EQ(s.drops, 1u);
  EXPECT_EQ(s.resync_bytes, 5u);
  EXPECT_EQ(s.lost_bytes, 40u);
  EXPECT_EQ(s.last_failure, "connection closed by 127.0.0.1:" + std::to_string(l.port()));
  // Backing off: a poll sleeps at most what it is given.
  const auto t1 = Clock::now();
  stream.poll(std::chrono::milliseconds(30), &got);
  EXPECT_LT(since(t1), 1.0);
  ibeo::TcpStream nowhere;
  options.host = "no-such-host.invalid";
  EXPECT_FALSE(nowhere.open(options, &why));
  EXPECT_NE(why.find("cannot resolve 'no-such-host.invalid'"), std::string::npos) << why;
}

TEST(TcpClient, NobodyListeningEndsWithAnErrorNamingTheEndpoint) {
  const int port = free_port();
  auto c = client(port, {{"reconnect_initial_s", "0.05"}, {"idle_timeout_s", "0.6"}});
  const auto t0 = Clock::now();
  const roadwork::Status st = c.run();
  EXPECT_LT(since(t0), 5.0);
  ASSERT_FALSE(st.is_ok());
  EXPECT_EQ(st.code(), roadwork::StatusCode::kUnavailable);
  EXPECT_NE(st.message().find("no message from 127.0.0.1:" + std::to_string(port) + " in 0.6 s"), std::string::npos)
      << st.message();
  EXPECT_NE(st.message().find("Connection refused"), std::string::npos) << st.message();
}

TEST(TcpClient, AConnectThatNeverCompletesTimesOut) {
  // A listener whose accept queue is full: the kernel drops further SYNs, so connect() hangs.
  Listener full(0, 0);
  ASSERT_TRUE(full.ok());
  int filler = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(std::uint16_t(full.port()));
  ASSERT_EQ(::connect(filler, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  auto c = client(full.port(), {{"connect_timeout_s", "0.2"}, {"reconnect_initial_s", "0.05"}, {"idle_timeout_s", "0.8"}});
  const auto t0 = Clock::now();
  const roadwork::Status st = c.run();
  EXPECT_LT(since(t0), 5.0);
  ::close(filler);
  ASSERT_FALSE(st.is_ok());
  EXPECT_NE(st.message().find("no message from 127.0.0.1:" + std::to_string(full.port())), std::string::npos)
      << st.message();
  EXPECT_NE(st.message().find("connect timed out after 0.2 s"), std::string::npos) << st.message();
}

TEST(TcpClient, MaxMessagesFinishesWhileTheEcuKeepsSending) {
  Listener l;
  ASSERT_TRUE(l.ok());
  std::atomic<bool> done{false};
  std::thread server([&] {
    const int a = l.accept();
    ASSERT_GE(a, 0);
    for (int k = 0; !done && k < 200; ++k) {
      const Bytes m = ecu_message(k);
      if (::send(a, m.data(), m.size(), MSG_NOSIGNAL) < 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ::close(a);
  });
  auto c = client(l.port(), {{"max_messages", "4"}, {"time", "absolute"}});
  const roadwork::Status st = c.run();
  done = true;
  server.join();
  ASSERT_TRUE(st.is_ok()) << st.to_string();
  ASSERT_EQ(c.outputs("OBJECTS").size(), 4u);
  EXPECT_EQ(c.outputs("OBJECTS")[3].timestamp(), kStartNs + 3 * kCycleNs);
}

TEST(TcpClient, CtrlCEndsARealTimeRunThatWouldWaitForever) {
  TempDir d("sigint");
  const std::string graph = d.file("live.yaml");
  std::ofstream(graph) << "nodes:\n  - name: ecu\n    type: ibeo.tcp_client\n    options: {port: " << free_port()
                       << ", reconnect_initial_s: 0.05}\n    outputs: {OBJECTS: lidar/objects}\n";
  const auto t0 = Clock::now();
  // -k: should the run not end on SIGINT, it is killed and the exit status says so (137).
  const auto r = rwtest::run_command("timeout --preserve-status -k 10 -s INT 1 " + kRoadwork + " run " + graph +
                                         " --realtime --quiet --out " + d.file("out"),
                                     d.file("run.log"));
  EXPECT_EQ(r.code, 130) << r.output;
  EXPECT_LT(since(t0), 6.0) << r.output;
}

}  // namespace
