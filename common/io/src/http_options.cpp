#include "auvmap/common/http_options.hpp"

#include <cstdlib>
#include <fstream>

#include "auvmap/common/demand.hpp"

namespace auvmap {

bool IsLoopback(const std::string& host) {
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

std::optional<HttpOptions> ParseHttp(const std::string& spec, const std::string& token_file) {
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
  if (!token_file.empty()) {
    std::ifstream f(token_file);
    if (!f) throw InputError("--http-token-file = " + token_file + ": cannot be read");
    std::getline(f, o.token);
    while (!o.token.empty() && (o.token.back() == '\r' || o.token.back() == ' ')) o.token.pop_back();
    if (o.token.size() < 16)
      throw InputError("--http-token-file = " + token_file +
                       ": the token (its first line) must have at least 16 characters");
  }
  if (!IsLoopback(o.host) && o.token.empty())
    throw InputError("--http = " + spec + ": beyond localhost the view needs an access token (--http-token-file)");
  return o;
}

}  // namespace auvmap
