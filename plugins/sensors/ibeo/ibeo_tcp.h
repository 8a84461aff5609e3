// A TCP connection to an Ibeo ECU (or LUX) that keeps itself up: non-blocking connect with a
// timeout, reconnection with exponential backoff, and the StreamReader's resynchronisation on the
// magic word. Every call waits at most the time it is given, so a caller polling it never hangs.
// POSIX sockets and the standard library only (no framework types), like the rest of the protocol.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <sys/socket.h>
#include <vector>

#include "ibeo_protocol.h"

namespace roadwork::ibeo {

struct TcpOptions {
  std::string host = "127.0.0.1";
  int port = 12002;
  double connect_timeout_s = 2.0;
  double reconnect_initial_s = 0.5;  // wait after a failed attempt or a dropped connection ...
  double reconnect_max_s = 10.0;     // ... doubling per further failure up to this; a message resets it
};

struct TcpStats {
  std::uint64_t attempts = 0, connections = 0, drops = 0;
  std::uint64_t resync_bytes = 0;  // garbage skipped while looking for the magic word
  std::uint64_t lost_bytes = 0;    // the start of a message a dropped connection cut off
  std::string last_failure;        // why the last attempt failed or the last connection ended
};

class TcpStream {
 public:
  // Resolves the host (once; a name may take a DNS lookup). False with `why` when it cannot.
  bool open(const TcpOptions& options, std::string* why);
  TcpStream() = default;
  TcpStream(const TcpStream&) = delete;
  TcpStream& operator=(const TcpStream&) = delete;
  ~TcpStream();

  // Makes progress for at most `wait`: connects, reads, or sits out the backoff. Appends each
  // complete message to `out`, but no more than `limit` in all (0: no limit).
  void poll(std::chrono::milliseconds wait, std::vector<Message>* out, std::size_t limit = 0);
  void close();

  const std::string& endpoint() const { return endpoint_; }
  TcpStats stats() const;

 private:
  using Clock = std::chrono::steady_clock;
  enum class State { kWaiting, kConnecting, kConnected };

  void start_connect();
  void fail(const std::string& reason);    // an attempt failed: back off
  void drop(const std::string& reason);    // a connection ended: back off
  void release();
  void schedule_retry();
  void receive(std::chrono::milliseconds wait, std::vector<Message>* out, std::size_t limit);

  TcpOptions options_;
  std::string endpoint_;
  sockaddr_storage address_{};
  socklen_t address_size_ = 0;
  int family_ = 0, fd_ = -1;
  State state_ = State::kWaiting;
  Clock::time_point next_attempt_{}, deadline_{};
  double backoff_ = 0.5;
  StreamReader reader_;
  std::vector<std::uint8_t> buffer_;
  TcpStats stats_;
};

}  // namespace roadwork::ibeo
