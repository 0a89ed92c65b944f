#include "auvmap/backseat/nmea.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/format.hpp"

namespace auvmap::backseat {
namespace {

std::string Quote(std::string_view line) {
  std::string q(line.substr(0, 80));
  for (char& c : q)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) c = '?';
  return "'" + q + (line.size() > 80 ? "...'" : "'");
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool AddressChar(char c) { return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9'); }

std::vector<std::string> Split(std::string_view body) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= body.size(); ++i)
    if (i == body.size() || body[i] == ',') {
      out.emplace_back(body.substr(start, i - start));
      start = i + 1;
    }
  return out;
}

// A strict decimal number: optional sign, digits, optional fraction, optional
// exponent; nothing else (strtod alone would take "inf", "0x1p3" or "1e").
bool ParseDecimal(const std::string& text, double& out) {
  if (text.empty() || text.size() > 40) return false;
  std::size_t i = 0;
  if (text[i] == '+' || text[i] == '-') ++i;
  std::size_t digits = 0;
  while (i < text.size() && text[i] >= '0' && text[i] <= '9') ++i, ++digits;
  if (i < text.size() && text[i] == '.') {
    ++i;
    while (i < text.size() && text[i] >= '0' && text[i] <= '9') ++i, ++digits;
  }
  if (digits == 0) return false;
  if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    if (i < text.size() && (text[i] == '+' || text[i] == '-')) ++i;
    std::size_t exp_digits = 0;
    while (i < text.size() && text[i] >= '0' && text[i] <= '9') ++i, ++exp_digits;
    if (exp_digits == 0) return false;
  }
  if (i != text.size()) return false;
  out = std::strtod(text.c_str(), nullptr);
  return std::isfinite(out);
}

}  // namespace

std::uint8_t Checksum(std::string_view body) {
  std::uint8_t x = 0;
  for (char c : body) x ^= static_cast<std::uint8_t>(c);
  return x;
}

ParsedSentence ParseSentence(std::string_view line) {
  ParsedSentence r;
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.remove_suffix(1);
  if (line.size() > kMaxLine) {
    r.error = "sentence " + Quote(line) + ": " + std::to_string(line.size()) + " characters: must be at most " +
              std::to_string(kMaxLine);
    return r;
  }
  if (line.empty() || line[0] != '$') {
    r.error = "sentence " + Quote(line) + ": must start with '$'";
    return r;
  }
  const std::size_t star = line.rfind('*');
  if (star == std::string_view::npos || star + 3 != line.size()) {
    r.error = "sentence " + Quote(line) + ": must end with '*' and two hex digits of checksum";
    return r;
  }
  const int hi = HexDigit(line[star + 1]), lo = HexDigit(line[star + 2]);
  if (hi < 0 || lo < 0) {
    r.error = "sentence " + Quote(line) + ": checksum '" + std::string(line.substr(star + 1)) + "' is not two hex digits";
    return r;
  }
  const std::string_view body = line.substr(1, star - 1);
  const std::uint8_t want = Checksum(body), got = static_cast<std::uint8_t>(hi * 16 + lo);
  if (want != got) {
    char buf[64];
    std::snprintf(buf, sizeof buf, ": checksum *%02X, the sentence's characters give *%02X", got, want);
    r.error = "sentence " + Quote(line) + buf;
    return r;
  }
  for (char c : body)
    if (c == '$' || c == '*' || static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) {
      r.error = "sentence " + Quote(line) + ": holds a character that no field may hold";
      return r;
    }
  std::vector<std::string> parts = Split(body);
  const std::string& address = parts.front();
  bool ok = address.size() == 5;
  for (char c : address) ok = ok && AddressChar(c);
  if (!ok) {
    r.error = "sentence " + Quote(line) + ": address '" + address + "' must be 5 upper-case letters or digits";
    return r;
  }
  Sentence s;
  s.talker = address.substr(0, 2);
  s.type = address.substr(2);
  s.fields.assign(parts.begin() + 1, parts.end());
  r.value = std::move(s);
  return r;
}

std::string FormatSentence(const std::string& address, const std::vector<std::string>& fields) {
  AUVMAP_DEMAND(address.size() == 5);
  std::string body = address;
  for (const std::string& f : fields) {
    for (char c : f) AUVMAP_DEMAND(c != '$' && c != '*' && c != ',' && c != '\r' && c != '\n');
    body += ',';
    body += f;
  }
  char tail[8];
  std::snprintf(tail, sizeof tail, "*%02X", Checksum(body));
  return "$" + body + tail;
}

std::optional<double> ParseTimeOfDay(std::string_view text) {
  if (text.size() < 6) return std::nullopt;
  for (std::size_t i = 0; i < 6; ++i)
    if (text[i] < '0' || text[i] > '9') return std::nullopt;
  const int h = (text[0] - '0') * 10 + (text[1] - '0');
  const int m = (text[2] - '0') * 10 + (text[3] - '0');
  const int s = (text[4] - '0') * 10 + (text[5] - '0');
  double frac = 0.0;
  if (text.size() > 6) {
    if (text[6] != '.' || text.size() == 7 || text.size() > 16) return std::nullopt;
    double scale = 0.1;
    for (std::size_t i = 7; i < text.size(); ++i, scale /= 10) {
      if (text[i] < '0' || text[i] > '9') return std::nullopt;
      frac += (text[i] - '0') * scale;
    }
  }
  if (h > 23 || m > 59 || s > 60) return std::nullopt;  // 60: a leap second
  return h * 3600.0 + m * 60.0 + s + frac;
}

std::string FormatTimeOfDay(double seconds) {
  double t = std::fmod(seconds, 86400.0);
  if (t < 0) t += 86400.0;
  long long ms = std::llround(t * 1000.0) % 86400000LL;
  const int h = static_cast<int>(ms / 3600000), m = static_cast<int>(ms / 60000 % 60),
            s = static_cast<int>(ms / 1000 % 60), f = static_cast<int>(ms % 1000);
  char buf[16];
  std::snprintf(buf, sizeof buf, "%02d%02d%02d.%03d", h, m, s, f);
  return buf;
}

void FieldReader::RequireCount(std::size_t n) const {
  if (s_.fields.size() < n)
    throw InputError(s_.address() + ": " + std::to_string(s_.fields.size()) + " fields: must have at least " +
                     std::to_string(n));
}

const std::string& FieldReader::Text(std::size_t position) const {
  RequireCount(position);
  return s_.fields[position - 1];
}

bool FieldReader::Empty(std::size_t position) const { return Text(position).empty(); }

void FieldReader::Fail(std::size_t position, const char* name, const std::string& rule) const {
  throw InputError(s_.address() + " field " + std::to_string(position) + " (" + name + ") = '" + Text(position) +
                   "': " + rule);
}

double FieldReader::Number(std::size_t position, const char* name, double lo, double hi) const {
  double v = 0.0;
  if (!ParseDecimal(Text(position), v)) Fail(position, name, "must be a decimal number");
  if (v < lo || v > hi)
    Fail(position, name, "must be in [" + internal::FormatNumber(lo) + ", " + internal::FormatNumber(hi) + "]");
  return v;
}

std::optional<double> FieldReader::OptionalNumber(std::size_t position, const char* name, double lo,
                                                  double hi) const {
  if (Empty(position)) return std::nullopt;
  return Number(position, name, lo, hi);
}

int FieldReader::Integer(std::size_t position, const char* name, int lo, int hi) const {
  const std::string& t = Text(position);
  bool digits = !t.empty() && t.size() <= 9;
  for (std::size_t i = (t.size() > 1 && t[0] == '-') ? 1 : 0; i < t.size(); ++i)
    digits = digits && t[i] >= '0' && t[i] <= '9';
  if (!digits || t == "-") Fail(position, name, "must be an integer");
  const int v = std::atoi(t.c_str());
  if (v < lo || v > hi) Fail(position, name, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

double FieldReader::TimeOfDay(std::size_t position, const char* name) const {
  const std::optional<double> t = ParseTimeOfDay(Text(position));
  if (!t) Fail(position, name, "must be a time of day hhmmss or hhmmss.ss");
  return *t;
}

}  // namespace auvmap::backseat
