#pragma once
/// \file
/// TCP connections that carry text lines ended by CR LF (the backseat
/// interfaces' framing), non-blocking, for one process's loop: a listener
/// that accepts, and connections that read whole lines and write them. A
/// line longer than max_line without an end is cut off and reported, never
/// passed on as a line.
///
/// Thread safety: none; one loop owns them.

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace auvmap {

class LineConnection {
 public:
  /// Connects to host:port (numeric IPv4 or IPv6, or a name), waiting at
  /// most timeout_s; nullopt and why when it cannot.
  static std::optional<LineConnection> Connect(const std::string& host, int port, double timeout_s, std::string* why);

  LineConnection(LineConnection&& other) noexcept;
  LineConnection& operator=(LineConnection&& other) noexcept;
  LineConnection(const LineConnection&) = delete;
  LineConnection& operator=(const LineConnection&) = delete;
  ~LineConnection();

  /// Every whole line that arrived (without CR LF). When the peer closed
  /// or the connection failed, open() is false afterwards and `why` says why.
  std::vector<std::string> ReadLines(std::string* why = nullptr);
  /// Lines cut off for being longer than max_line, since the last call.
  std::vector<std::string> TakeOverlong();
  /// Sends the line and CR LF; false when the connection is closed (or
  /// closes on the write).
  bool Write(const std::string& line);
  bool open() const { return fd_ >= 0; }
  void Close();
  int fd() const { return fd_; }
  std::string peer() const { return peer_; }

  static constexpr std::size_t kMaxLine = 512;

  explicit LineConnection(int fd, std::string peer);

 private:
  int fd_ = -1;
  std::string peer_;
  std::string in_;
  bool skipping_ = false;  // inside an overlong line: drop up to its end
  std::vector<std::string> overlong_;
};

class LineListener {
 public:
  /// Listens on host:port (port 0: any free one). \throws InputError naming
  /// `option` when the address cannot be bound.
  LineListener(const std::string& host, int port, const std::string& option);
  ~LineListener();
  LineListener(const LineListener&) = delete;
  LineListener& operator=(const LineListener&) = delete;

  /// A connection waiting to be accepted, if any.
  std::optional<LineConnection> Accept();
  int port() const { return port_; }
  int fd() const { return fd_; }

 private:
  int fd_ = -1;
  int port_ = 0;
};

/// Waits at most timeout_s until one of the descriptors is readable.
void WaitReadable(const std::vector<int>& fds, double timeout_s);

}  // namespace auvmap
