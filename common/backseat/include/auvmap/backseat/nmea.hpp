#pragma once
/// \file
/// NMEA 0183 framing as the vehicles' backseat interfaces use it: a line
/// `$TTSSS,f1,f2,...*hh` (talker TT, sentence SSS), the checksum the XOR of
/// every character between `$` and `*` in two upper-case hex digits, ended
/// by CR LF on the wire. Bluefin's payload interface sends sentences longer
/// than NMEA's 82 characters, so no length is enforced beyond kMaxLine.
///
/// A field reader turns a sentence's fields into numbers with the unit and
/// the rule named in its error (`BFNVG field 9 (heading, deg) = 400: must
/// be in [0, 360]`). Pure: no I/O.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace auvmap::backseat {

/// Longer lines are refused before they are parsed.
constexpr std::size_t kMaxLine = 512;

struct Sentence {
  std::string talker;               ///< "BF", "BP", "GP", ...
  std::string type;                 ///< "NVG", "RMB", ...
  std::vector<std::string> fields;  ///< fields[0] is the first after the address
  std::string address() const { return talker + type; }
};

/// A sentence, or why the line is not one (the line quoted, cut to 80
/// characters).
struct ParsedSentence {
  std::optional<Sentence> value;
  std::string error;
};

/// The XOR of the characters of `body` (what lies between `$` and `*`).
std::uint8_t Checksum(std::string_view body);

/// Parses one line (a trailing CR and LF are ignored). The checksum is
/// required and must match.
ParsedSentence ParseSentence(std::string_view line);

/// `$ADDRESS,f1,...*hh` without the line end. \pre address is 5 upper-case
/// letters or digits; no field holds `$`, `*`, `,`, CR or LF.
std::string FormatSentence(const std::string& address, const std::vector<std::string>& fields);

/// Seconds since midnight from `hhmmss` or `hhmmss.s...`; nullopt when not
/// that form or out of range.
std::optional<double> ParseTimeOfDay(std::string_view text);
/// `hhmmss.sss` of seconds since midnight (taken modulo one day).
std::string FormatTimeOfDay(double seconds);

/// Reads a sentence's fields; each getter throws InputError naming the
/// sentence, the field's position (from 1, as the interface documents
/// count them), its name and unit, the value and the rule.
class FieldReader {
 public:
  explicit FieldReader(const Sentence& s) : s_(s) {}

  /// Throws unless the sentence has at least n fields.
  void RequireCount(std::size_t n) const;
  const std::string& Text(std::size_t position) const;
  bool Empty(std::size_t position) const;
  /// A finite number within [lo, hi].
  double Number(std::size_t position, const char* name, double lo, double hi) const;
  /// Empty: nullopt; else as Number.
  std::optional<double> OptionalNumber(std::size_t position, const char* name, double lo, double hi) const;
  /// An integer within [lo, hi].
  int Integer(std::size_t position, const char* name, int lo, int hi) const;
  /// A time of day (hhmmss.ss).
  double TimeOfDay(std::size_t position, const char* name) const;

 private:
  [[noreturn]] void Fail(std::size_t position, const char* name, const std::string& rule) const;
  const Sentence& s_;
};

}  // namespace auvmap::backseat
