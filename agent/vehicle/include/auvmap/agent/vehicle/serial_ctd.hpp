#pragma once
/// \file
/// SerialCtd: a CTD on a serial line of the payload computer, sending one
/// line per sample in converted engineering units (a Sea-Bird SBE 49's
/// OutputFormat=3, backseat/ctd_line.hpp), read at the configured port and
/// baud rate. Each good line is a sample of the mapped field (temperature
/// by default) stamped with its arrival (the wall time it was read); each
/// bad line is counted and reported with why, never a sample. The first
/// line after the port opens may be the tail of one the instrument was
/// sending: if it does not parse it is counted as partial, not as bad. A
/// port that goes away (a USB adapter unplugged) is opened again every
/// reopen_period_s.
///
/// Thread safety: none; the agent's loop owns it.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "auvmap/backseat/ctd_line.hpp"
#include "auvmap/common/line_socket.hpp"

namespace auvmap::agent::vehicle {

struct SerialCtdConfig {
  std::string port;  ///< e.g. /dev/ttyUSB0
  int baud = 9600;
  backseat::CtdFormat format;
  backseat::CtdField field = backseat::CtdField::kTemperature;  ///< the mapped variable
  double reopen_period_s = 1.0;
  /// \throws InputError naming the option, the value and the rule.
  void ValidateOrThrow(const std::string& prefix = "ctd") const;
};

struct CtdSample {
  double arrival_s = 0.0;  ///< wall time the line was read
  double value = 0.0;
};

struct SerialCtdCounters {
  std::uint64_t lines = 0, samples = 0, bad = 0, partial = 0, blank = 0, opens = 0;
};

class SerialCtd {
 public:
  /// Opens the port. \throws InputError when the configuration breaks a
  /// rule or the port cannot be opened at start.
  explicit SerialCtd(SerialCtdConfig config);

  /// The samples read since the last call, at wall time now_s; each bad
  /// line's reason goes to `rejects`, link changes to `events`.
  std::vector<CtdSample> Poll(double now_s, std::vector<std::string>& rejects, std::vector<std::string>& events);
  int fd() const { return line_ && line_->open() ? line_->fd() : -1; }
  const SerialCtdCounters& counters() const { return counters_; }
  std::string Describe() const;

 private:
  void Reopen(double now_s, std::vector<std::string>& events);
  SerialCtdConfig c_;
  std::optional<LineConnection> line_;
  bool first_line_ = true;
  double next_open_s_ = 0.0;
  SerialCtdCounters counters_;
};

}  // namespace auvmap::agent::vehicle
