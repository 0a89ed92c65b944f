#include "auvmap/common/line_socket.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>

#include "auvmap/common/demand.hpp"

namespace auvmap {
namespace {

void NonBlocking(int fd) { fcntl(fd, F_SETFL, fcntl(fd, F_GETFL, 0) | O_NONBLOCK); }

std::string Describe(const sockaddr* a) {
  char host[NI_MAXHOST] = "?", serv[NI_MAXSERV] = "?";
  getnameinfo(a, a->sa_family == AF_INET6 ? sizeof(sockaddr_in6) : sizeof(sockaddr_in), host, sizeof host, serv,
              sizeof serv, NI_NUMERICHOST | NI_NUMERICSERV);
  return std::string(host) + ":" + serv;
}

}  // namespace

LineConnection::LineConnection(int fd, std::string peer) : fd_(fd), peer_(std::move(peer)) {
  NonBlocking(fd_);
  const int one = 1;
  setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
}

LineConnection::LineConnection(LineConnection&& o) noexcept
    : fd_(o.fd_), peer_(std::move(o.peer_)), in_(std::move(o.in_)), skipping_(o.skipping_),
      overlong_(std::move(o.overlong_)) {
  o.fd_ = -1;
}

LineConnection& LineConnection::operator=(LineConnection&& o) noexcept {
  if (this != &o) {
    Close();
    fd_ = o.fd_;
    peer_ = std::move(o.peer_);
    in_ = std::move(o.in_);
    skipping_ = o.skipping_;
    overlong_ = std::move(o.overlong_);
    o.fd_ = -1;
  }
  return *this;
}

LineConnection::~LineConnection() { Close(); }

void LineConnection::Close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

std::optional<LineConnection> LineConnection::Connect(const std::string& host, int port, double timeout_s,
                                                      std::string* why) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  const std::string service = std::to_string(port);
  if (const int rc = getaddrinfo(host.c_str(), service.c_str(), &hints, &res); rc != 0) {
    if (why) *why = host + ":" + service + ": " + gai_strerror(rc);
    return std::nullopt;
  }
  std::string last = "no address";
  for (addrinfo* a = res; a != nullptr; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) continue;
    NonBlocking(fd);
    int rc = ::connect(fd, a->ai_addr, a->ai_addrlen);
    if (rc != 0 && errno == EINPROGRESS) {
      pollfd p{fd, POLLOUT, 0};
      rc = ::poll(&p, 1, static_cast<int>(timeout_s * 1000)) == 1 ? 0 : -1;
      int err = rc == 0 ? 0 : ETIMEDOUT;
      socklen_t len = sizeof err;
      if (rc == 0) getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
      if (err != 0) {
        errno = err;
        rc = -1;
      }
    }
    if (rc == 0) {
      const std::string peer = Describe(a->ai_addr);
      freeaddrinfo(res);
      return LineConnection(fd, peer);
    }
    last = std::strerror(errno);
    ::close(fd);
  }
  freeaddrinfo(res);
  if (why) *why = host + ":" + service + ": " + last;
  return std::nullopt;
}

std::vector<std::string> LineConnection::ReadLines(std::string* why) {
  std::vector<std::string> lines;
  if (fd_ < 0) return lines;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fd_, buf, sizeof buf);  // a socket or a serial line
    if (n > 0) {
      for (ssize_t i = 0; i < n; ++i) {
        const char c = buf[i];
        if (c == '\n') {
          if (!skipping_) {
            if (!in_.empty() && in_.back() == '\r') in_.pop_back();
            lines.push_back(std::move(in_));
          }
          in_.clear();
          skipping_ = false;
        } else if (!skipping_) {
          in_ += c;
          if (in_.size() > kMaxLine) {
            overlong_.push_back(in_.substr(0, 80));
            in_.clear();
            skipping_ = true;
          }
        }
      }
      continue;
    }
    if (n == 0) {
      if (why) *why = "closed by " + peer_;
      Close();
    } else if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
      if (why) *why = peer_ + ": " + std::strerror(errno);
      Close();
    }
    break;
  }
  return lines;
}

std::vector<std::string> LineConnection::TakeOverlong() {
  std::vector<std::string> out;
  out.swap(overlong_);
  return out;
}

bool LineConnection::Write(const std::string& line) {
  if (fd_ < 0) return false;
  const std::string data = line + "\r\n";
  std::size_t sent = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  while (sent < data.size()) {
    const ssize_t n = ::send(fd_, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) &&
        std::chrono::steady_clock::now() < deadline) {
      pollfd p{fd_, POLLOUT, 0};
      ::poll(&p, 1, 50);
      continue;
    }
    Close();  // the peer is gone, or it has read nothing for a second
    return false;
  }
  return true;
}

LineListener::LineListener(const std::string& host, int port, const std::string& option) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE | AI_NUMERICHOST;
  addrinfo* res = nullptr;
  const std::string service = std::to_string(port);
  if (const int rc = getaddrinfo(host.c_str(), service.c_str(), &hints, &res); rc != 0)
    throw InputError(option + " = " + host + ":" + service + ": " + gai_strerror(rc) + " (a numeric address)");
  fd_ = ::socket(res->ai_family, res->ai_socktype | SOCK_CLOEXEC, res->ai_protocol);
  const int one = 1;
  if (fd_ >= 0) setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (fd_ < 0 || ::bind(fd_, res->ai_addr, res->ai_addrlen) != 0 || ::listen(fd_, 4) != 0) {
    const std::string err = std::strerror(errno);
    freeaddrinfo(res);
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    throw InputError(option + " = " + host + ":" + service + ": cannot listen there: " + err);
  }
  freeaddrinfo(res);
  NonBlocking(fd_);
  sockaddr_storage a{};
  socklen_t len = sizeof a;
  getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
  port_ = a.ss_family == AF_INET6 ? ntohs(reinterpret_cast<sockaddr_in6*>(&a)->sin6_port)
                                  : ntohs(reinterpret_cast<sockaddr_in*>(&a)->sin_port);
}

LineListener::~LineListener() {
  if (fd_ >= 0) ::close(fd_);
}

std::optional<LineConnection> LineListener::Accept() {
  sockaddr_storage a{};
  socklen_t len = sizeof a;
  const int fd = ::accept4(fd_, reinterpret_cast<sockaddr*>(&a), &len, SOCK_CLOEXEC);
  if (fd < 0) return std::nullopt;
  return LineConnection(fd, Describe(reinterpret_cast<sockaddr*>(&a)));
}

void WaitReadable(const std::vector<int>& fds, double timeout_s) {
  std::vector<pollfd> p;
  for (int fd : fds)
    if (fd >= 0) p.push_back(pollfd{fd, POLLIN, 0});
  const int ms = static_cast<int>(std::max(0.0, timeout_s) * 1000);
  if (p.empty()) {
    ::poll(nullptr, 0, ms);
    return;
  }
  ::poll(p.data(), p.size(), ms);
}

}  // namespace auvmap
