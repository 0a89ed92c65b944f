#pragma once
/// \file
/// The field server's live web view address (--http), its access tokens
/// and its HTTPS certificate, as the field server and the launcher both
/// check them before anything starts.

#include <optional>
#include <string>

namespace auvmap {

struct HttpOptions {
  std::string host = "127.0.0.1";
  int port = 0;  ///< 0: any free port
  /// The operator's token: it may set the weights and areas. Empty: no
  /// login, everyone is the operator (loopback only).
  std::string token;
  /// The read-only token beside it (empty: none): it sees everything, sets
  /// nothing.
  std::string viewer_token;
  /// HTTPS: the server's certificate and key (PEM; `auvmap certs` makes
  /// liveview.pem and liveview.key). Empty: plain HTTP (loopback only).
  std::string cert_file, key_file;
  bool tls() const { return !cert_file.empty(); }
};

/// The files of the options beside --http (empty: not given).
struct HttpFiles {
  std::string token;         ///< --http-token-file
  std::string viewer_token;  ///< --http-viewer-token-file
  std::string cert;          ///< --http-cert
  std::string key;           ///< --http-key
};

/// The access token in a file's first line. \throws InputError naming the
/// option, the file and the rule (readable, 16 characters or more).
std::string ReadToken(const std::string& option, const std::string& file);

/// Whether a host name or address is this host's loopback.
bool IsLoopback(const std::string& host);

/// The --http setting: "off", "PORT" (on 127.0.0.1) or "HOST:PORT" ([::1]:PORT
/// for IPv6), and its files (each token: the file's first line). nullopt:
/// off. \throws InputError naming the option, the value and the rule: a
/// port outside [0, 65535]; an unreadable file; a token shorter than 16
/// characters; a viewer token without the operator's, or equal to it; a
/// certificate without its key or a key without its certificate; a host
/// beyond loopback without a token or without HTTPS.
std::optional<HttpOptions> ParseHttp(const std::string& spec, const HttpFiles& files);

}  // namespace auvmap
