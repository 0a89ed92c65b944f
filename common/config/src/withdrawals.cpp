#include "auvmap/common/withdrawals.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "auvmap/common/demand.hpp"

namespace auvmap {
namespace {

constexpr const char* kHeader = "auvmap withdrawals v1";

bool IsHex(const std::string& s, std::size_t n) {
  return s.size() == n && s.find_first_not_of("0123456789abcdef") == std::string::npos;
}

// "key=value" → value. \throws InputError.
std::string Field(const std::string& token, const std::string& key, const std::string& at) {
  if (token.rfind(key + "=", 0) != 0) throw InputError(at + ": '" + token + "': must be " + key + "=...");
  return token.substr(key.size() + 1);
}

}  // namespace

WithdrawalList ParseWithdrawals(const std::string& text, const std::string& where) {
  WithdrawalList list;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  bool header = false, revision = false;
  std::set<std::string> seen;
  while (std::getline(in, line)) {
    ++n;
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const std::string at = where + ":" + std::to_string(n);
    if (!header) {
      if (line != kHeader) throw InputError(at + ": '" + line + "': must begin with '" + kHeader + "'");
      header = true;
      continue;
    }
    std::istringstream words(line);
    std::string verb;
    words >> verb;
    if (verb == "revision") {
      long long r = -1;
      if (!(words >> r) || r < 1 || r > 4294967295LL) throw InputError(at + ": revision: must be a whole number >= 1");
      list.revision = static_cast<std::uint32_t>(r);
      revision = true;
    } else if (verb == "withdraw") {
      Withdrawal w;
      std::string subject, key, from;
      if (!(words >> w.identity >> subject >> key >> from))
        throw InputError(at + ": withdraw: must be 'withdraw IDENTITY subject=... signing_key_sha256=... from_t_s=...'");
      if (w.identity.rfind("agent-", 0) != 0 || w.identity.size() < 7 ||
          w.identity.find_first_not_of("0123456789", 6) != std::string::npos)
        throw InputError(at + ": identity = " + w.identity + ": must be agent-<id> (a vehicle's)");
      w.subject = Field(subject, "subject", at);
      if (w.subject.empty()) throw InputError(at + ": subject: must not be empty");
      w.signing_key_sha256 = Field(key, "signing_key_sha256", at);
      if (!IsHex(w.signing_key_sha256, 64))
        throw InputError(at + ": signing_key_sha256 = " + w.signing_key_sha256 + ": must be 64 lower-case hex digits");
      const std::string t = Field(from, "from_t_s", at);
      char* end = nullptr;
      w.from_t_s = std::strtod(t.c_str(), &end);
      if (t.empty() || *end != '\0' || !std::isfinite(w.from_t_s) || w.from_t_s < 0.0)
        throw InputError(at + ": from_t_s = " + t + ": must be a mission time >= 0 s");
      if (!seen.insert(w.identity).second) throw InputError(at + ": " + w.identity + ": withdrawn twice");
      list.entries.push_back(std::move(w));
    } else {
      throw InputError(at + ": '" + verb + "': must be revision or withdraw");
    }
  }
  if (!header) throw InputError(where + ": empty: must begin with '" + kHeader + "'");
  if (!revision) throw InputError(where + ": revision: missing");
  return list;
}

std::string FormatWithdrawals(const WithdrawalList& list) {
  std::ostringstream o;
  o << kHeader << "\n# identities and signing keys the fleet's authority withdrew, from a mission time on\n";
  o << "revision " << list.revision << "\n";
  for (const Withdrawal& w : list.entries) {
    char t[64];
    std::snprintf(t, sizeof t, "%.17g", w.from_t_s);
    o << "withdraw " << w.identity << " subject=" << w.subject << " signing_key_sha256=" << w.signing_key_sha256
      << " from_t_s=" << t << "\n";
  }
  return o.str();
}

namespace {
/// "type=value" with the type upper-cased; empty when malformed.
std::string Attribute(const std::string& a) {
  const std::size_t eq = a.find('=');
  if (eq == std::string::npos || eq == 0) return "";
  std::string type = a.substr(0, eq);
  for (char& c : type) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return type + "=" + a.substr(eq + 1);
}
}  // namespace

std::string SubjectKey(const std::string& name) {
  std::vector<std::string> attributes;  // most significant first
  if (!name.empty() && name.front() == '/') {
    std::size_t at = 1;
    while (at <= name.size()) {
      const std::size_t slash = std::min(name.find('/', at), name.size());
      attributes.push_back(name.substr(at, slash - at));
      at = slash + 1;
    }
  } else {
    std::string current;
    for (std::size_t i = 0; i < name.size(); ++i) {
      if (name[i] == '\\' && i + 1 < name.size()) {
        current += name[++i];
      } else if (name[i] == ',') {
        attributes.insert(attributes.begin(), current);
        current.clear();
      } else {
        current += name[i];
      }
    }
    attributes.insert(attributes.begin(), current);
  }
  std::string key;
  for (const std::string& a : attributes) {
    const std::string attribute = Attribute(a);
    if (attribute.empty()) return "";
    key += "/" + attribute;
  }
  return key;
}

}  // namespace auvmap
