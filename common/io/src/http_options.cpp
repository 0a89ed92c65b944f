#include "auvmap/common/http_options.hpp"

#include <unistd.h>

#include <cstdlib>
#include <fstream>

#include "auvmap/common/demand.hpp"

namespace auvmap {

std::string ReadToken(const std::string& option, const std::string& file) {
  std::ifstream f(file);
  if (!f) throw InputError(option + " = " + file + ": cannot be read");
  std::string token;
  std::getline(f, token);
  while (!token.empty() && (token.back() == '\r' || token.back() == ' ')) token.pop_back();
  if (token.size() < 16) throw InputError(option + " = " + file + ": the token (its first line) must have at least 16 characters");
  return token;
}

bool IsLoopback(const std::string& host) {
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

namespace {

void RequireReadable(const std::string& option, const std::string& file) {
  if (::access(file.c_str(), R_OK) != 0) throw InputError(option + " = " + file + ": cannot be read");
}

}  // namespace

std::optional<HttpOptions> ParseHttp(const std::string& spec, const HttpFiles& files) {
  if (spec == "off") return std::nullopt;
  HttpOptions o;
  std::string port_text = spec;
  const auto colon = spec.rfind(':');
  if (colon != std::string::npos) {
    o.host = spec.substr(0, colon);
    port_text = spec.substr(colon + 1);
    if (o.host.size() > 2 && o.host.front() == '[' && o.host.back() == ']') o.host = o.host.substr(1, o.host.size() - 2);
  }
  char* end = nullptr;
  const long port = std::strtol(port_text.c_str(), &end, 10);
  if (o.host.empty() || port_text.empty() || *end != '\0' || port < 0 || port > 65535)
    throw InputError("--http = " + spec + ": must be off, PORT or HOST:PORT with PORT in [0, 65535] (0: a free port)");
  o.port = static_cast<int>(port);
  if (!files.token.empty()) o.token = ReadToken("--http-token-file", files.token);
  if (!files.viewer_token.empty()) {
    if (o.token.empty())
      throw InputError("--http-viewer-token-file = " + files.viewer_token +
                       ": needs the operator's token beside it (--http-token-file)");
    o.viewer_token = ReadToken("--http-viewer-token-file", files.viewer_token);
    if (o.viewer_token == o.token)
      throw InputError("--http-viewer-token-file = " + files.viewer_token + ": must differ from the operator's token");
  }
  if (files.cert.empty() != files.key.empty())
    throw InputError(files.cert.empty() ? "--http-key = " + files.key + ": needs its certificate (--http-cert)"
                                        : "--http-cert = " + files.cert + ": needs its key (--http-key)");
  if (!files.cert.empty()) {
    RequireReadable("--http-cert", files.cert);
    RequireReadable("--http-key", files.key);
    o.cert_file = files.cert;
    o.key_file = files.key;
  }
  if (!IsLoopback(o.host) && o.token.empty())
    throw InputError("--http = " + spec + ": beyond localhost the view needs an access token (--http-token-file)");
  if (!IsLoopback(o.host) && !o.tls())
    throw InputError("--http = " + spec +
                     ": beyond localhost the view needs HTTPS (--http-cert and --http-key; `auvmap certs` makes them), "
                     "or its token crosses the network in clear");
  return o;
}

}  // namespace auvmap
