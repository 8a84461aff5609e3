// TcpStream: connect, back off, read, resynchronise; every wait is a bounded poll().
#include "ibeo_tcp.h"

#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <thread>

namespace roadwork::ibeo {

namespace {

constexpr std::size_t kReadChunk = 64 * 1024;
constexpr int kReadsPerPoll = 16;  // at most 1 MiB per poll(), so a flood cannot hold the caller

std::string seconds_text(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g s", s);
  return text;
}

int poll_ms(std::chrono::steady_clock::duration d) {
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(d).count();
  return int(std::clamp<long long>(ms, 0, 1000000));
}

}  // namespace

bool TcpStream::open(const TcpOptions& options, std::string* why) {
  options_ = options;
  options_.reconnect_max_s = std::max(options_.reconnect_max_s, options_.reconnect_initial_s);
  backoff_ = options_.reconnect_initial_s;
  endpoint_ = options.host + ":" + std::to_string(options.port);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  const std::string service = std::to_string(options.port);
  const int rc = ::getaddrinfo(options.host.c_str(), service.c_str(), &hints, &found);
  if (rc != 0 || !found) {
    *why = "cannot resolve '" + options.host + "': " + (rc != 0 ? ::gai_strerror(rc) : "no address");
    return false;
  }
  std::memcpy(&address_, found->ai_addr, found->ai_addrlen);
  address_size_ = found->ai_addrlen;
  family_ = found->ai_family;
  ::freeaddrinfo(found);
  state_ = State::kWaiting;
  next_attempt_ = Clock::now();
  return true;
}

TcpStream::~TcpStream() { release(); }

void TcpStream::close() {
  release();
  state_ = State::kWaiting;
}

TcpStats TcpStream::stats() const {
  TcpStats s = stats_;
  s.resync_bytes += reader_.skipped_bytes();
  return s;
}

void TcpStream::poll(std::chrono::milliseconds wait, std::vector<Message>* out, std::size_t limit) {
  const auto now = Clock::now();
  switch (state_) {
    case State::kWaiting:
      if (now < next_attempt_) {
        std::this_thread::sleep_for(std::min<Clock::duration>(next_attempt_ - now, wait));
        return;
      }
      start_connect();
      return;
    case State::kConnecting: {
      pollfd p{fd_, POLLOUT, 0};
      const int ready = ::poll(&p, 1, std::min(poll_ms(deadline_ - now), int(wait.count())));
      if (ready > 0) {
        int error = 0;
        socklen_t size = sizeof error;
        ::getsockopt(fd_, SOL_SOCKET, SO_ERROR, &error, &size);
        if (error == 0) {
          state_ = State::kConnected;
          ++stats_.connections;
        } else {
          fail(std::strerror(error));
        }
      } else if (ready < 0 && errno != EINTR) {
        fail(std::string("poll: ") + std::strerror(errno));
      } else if (Clock::now() >= deadline_) {
        fail("connect timed out after " + seconds_text(options_.connect_timeout_s));
      }
      return;
    }
    case State::kConnected: receive(wait, out, limit); return;
  }
}

void TcpStream::start_connect() {
  ++stats_.attempts;
  fd_ = ::socket(family_, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) {
    fail(std::string("socket: ") + std::strerror(errno));
    return;
  }
  // A pulled cable or a powered-off ECU sends no FIN: keepalive probes (after 5 s of silence,
  // every second, 3 of them) turn such a half-open connection into an error, and a reconnect.
  const int on = 1, idle = 5, interval = 1, count = 3;
  ::setsockopt(fd_, SOL_SOCKET, SO_KEEPALIVE, &on, sizeof on);
  ::setsockopt(fd_, IPPROTO_TCP, TCP_KEEPIDLE, &idle, sizeof idle);
  ::setsockopt(fd_, IPPROTO_TCP, TCP_KEEPINTVL, &interval, sizeof interval);
  ::setsockopt(fd_, IPPROTO_TCP, TCP_KEEPCNT, &count, sizeof count);
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&address_), address_size_) == 0) {
    state_ = State::kConnected;
    ++stats_.connections;
  } else if (errno == EINPROGRESS) {
    state_ = State::kConnecting;
    deadline_ = Clock::now() + std::chrono::microseconds(std::int64_t(options_.connect_timeout_s * 1e6));
  } else {
    fail(std::strerror(errno));
  }
}

void TcpStream::fail(const std::string& reason) {
  stats_.last_failure = reason;
  release();
  schedule_retry();
}

void TcpStream::drop(const std::string& reason) {
  ++stats_.drops;
  fail(reason);
}

// Closes the socket. Bytes of a message cut off by the drop go with the reader: the next connection
// starts a new stream, which must not be read as that message's rest.
void TcpStream::release() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  stats_.lost_bytes += reader_.buffered();
  stats_.resync_bytes += reader_.skipped_bytes();
  reader_ = StreamReader();
}

void TcpStream::schedule_retry() {
  state_ = State::kWaiting;
  next_attempt_ = Clock::now() + std::chrono::microseconds(std::int64_t(backoff_ * 1e6));
  backoff_ = std::min(backoff_ * 2, options_.reconnect_max_s);
}

void TcpStream::receive(std::chrono::milliseconds wait, std::vector<Message>* out, std::size_t limit) {
  std::size_t taken = 0;
  auto take = [&] {
    while (limit == 0 || taken < limit) {
      std::optional<Message> m = reader_.next();
      if (!m) return;
      out->push_back(std::move(*m));
      ++taken;
      backoff_ = options_.reconnect_initial_s;  // the ECU is there: a later drop retries soon
    }
  };
  take();  // what an earlier call left buffered beyond its limit
  if (limit != 0 && taken >= limit) return;
  pollfd p{fd_, POLLIN, 0};
  const int ready = ::poll(&p, 1, int(wait.count()));
  if (ready < 0 && errno != EINTR) {
    drop(std::string("poll: ") + std::strerror(errno));
    return;
  }
  if (ready <= 0) return;
  buffer_.resize(kReadChunk);
  for (int k = 0; k < kReadsPerPoll && (limit == 0 || taken < limit); ++k) {
    const ssize_t got = ::recv(fd_, buffer_.data(), buffer_.size(), 0);
    if (got > 0) {
      reader_.feed(buffer_.data(), std::size_t(got));
      take();
      continue;
    }
    if (got < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) return;
    drop(got == 0 ? "connection closed by " + endpoint_ : std::string("recv: ") + std::strerror(errno));
    return;
  }
}

}  // namespace roadwork::ibeo
