#pragma once
/// \file
/// Decimal port numbers and HOST:PORT addresses as options and files give
/// them (a numeric IPv6 host in brackets, [::1]:2947). Callers word the
/// error: these only say whether the text is one.
#include <optional>
#include <string>

namespace auvmap {

/// A number of at most 9 decimal digits (no sign, no blanks) in [lo, hi],
/// else nullopt.
inline std::optional<int> ParseDecimal(const std::string& text, int lo, int hi) {
  if (text.empty() || text.size() > 9 || text.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  const int v = std::stoi(text);
  if (v < lo || v > hi) return std::nullopt;
  return v;
}

/// A port in [min_port, 65535], else nullopt.
inline std::optional<int> ParsePortNumber(const std::string& text, int min_port = 1) {
  return ParseDecimal(text, min_port, 65535);
}

struct HostPort {
  std::string host;
  int port = 0;
};

/// "HOST:PORT" with a host that is not empty and a port in [min_port,
/// 65535], the brackets of an IPv6 host dropped; else nullopt.
inline std::optional<HostPort> ParseHostPort(const std::string& text, int min_port = 1) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0) return std::nullopt;
  const std::optional<int> port = ParsePortNumber(text.substr(colon + 1), min_port);
  if (!port) return std::nullopt;
  std::string host = text.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  return HostPort{host, *port};
}

}  // namespace auvmap
