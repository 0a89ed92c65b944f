#pragma once
/// \file
/// The field server's live web view address (--http) and access token, as
/// the field server and the launcher both check them before anything starts.

#include <optional>
#include <string>

namespace auvmap {

struct HttpOptions {
  std::string host = "127.0.0.1";
  int port = 0;  ///< 0: any free port
  std::string token;
};

/// Whether a host name or address is this host's loopback.
bool IsLoopback(const std::string& host);

/// The --http setting: "off", "PORT" (on 127.0.0.1) or "HOST:PORT" ([::1]:PORT
/// for IPv6), and the token file (its first line). nullopt: off.
/// \throws InputError naming the option, the value and the rule (a port
/// outside [0, 65535], a host beyond loopback without a token, an
/// unreadable file or a token shorter than 16 characters).
std::optional<HttpOptions> ParseHttp(const std::string& spec, const std::string& token_file);

}  // namespace auvmap
