#include "auvmap/backseat/ctd_line.hpp"

#include <cmath>
#include <cstdlib>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/format.hpp"

namespace auvmap::backseat {
namespace {

struct Range {
  double lo, hi;
  const char* unit;
};

// The SBE 49's measurement ranges (and what physics allows for the derived
// ones).
Range RangeOf(CtdField f) {
  switch (f) {
    case CtdField::kTemperature: return {-5.0, 35.0, "deg C"};
    case CtdField::kConductivity: return {0.0, 9.0, "S/m"};
    case CtdField::kPressure: return {-10.0, 7000.0, "dbar"};
    case CtdField::kSalinity: return {0.0, 45.0, "PSU"};
    case CtdField::kSoundVelocity: return {1375.0, 1900.0, "m/s"};
  }
  return {0.0, 0.0, ""};
}

std::string Trim(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t' || s[a] == '\r' || s[a] == '\n')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r' || s[b - 1] == '\n')) --b;
  return std::string(s.substr(a, b - a));
}

bool Decimal(const std::string& text, double& out) {
  if (text.empty() || text.size() > 24) return false;
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(out)) return false;
  for (char c : text)
    if (!((c >= '0' && c <= '9') || c == '.' || c == '-' || c == '+')) return false;  // no "inf", hex or exponents
  return true;
}

std::string Quote(std::string_view line) {
  std::string q(line.substr(0, 80));
  for (char& c : q)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) c = '?';
  return "'" + q + (line.size() > 80 ? "...'" : "'");
}

}  // namespace

const char* ToString(CtdField f) {
  switch (f) {
    case CtdField::kTemperature: return "temperature";
    case CtdField::kConductivity: return "conductivity";
    case CtdField::kPressure: return "pressure";
    case CtdField::kSalinity: return "salinity";
    case CtdField::kSoundVelocity: return "sound_velocity";
  }
  return "?";
}

CtdField ParseCtdField(const std::string& name, const std::string& where) {
  for (CtdField f : {CtdField::kTemperature, CtdField::kConductivity, CtdField::kPressure, CtdField::kSalinity,
                     CtdField::kSoundVelocity})
    if (name == ToString(f)) return f;
  throw InputError(where + " = " + name +
                   ": must be temperature, conductivity, pressure, salinity or sound_velocity");
}

void CtdFormat::ValidateOrThrow(const std::string& prefix) const {
  if (fields.empty()) throw InputError(prefix + ": must name at least one field");
  for (std::size_t i = 0; i < fields.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (fields[i] == fields[j])
        throw InputError(prefix + "[" + std::to_string(i) + "] = " + ToString(fields[i]) + ": given twice");
}

std::optional<double> CtdReading::Get(CtdField f) const {
  switch (f) {
    case CtdField::kTemperature: return temperature_c;
    case CtdField::kConductivity: return conductivity_s_m;
    case CtdField::kPressure: return pressure_dbar;
    case CtdField::kSalinity: return salinity_psu;
    case CtdField::kSoundVelocity: return sound_velocity_m_s;
  }
  return std::nullopt;
}

ParsedCtdLine ParseCtdLine(std::string_view line, const CtdFormat& format) {
  ParsedCtdLine r;
  const std::string text = Trim(line);
  if (text.empty() || text == "S>") {
    r.blank = true;
    return r;
  }
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= text.size(); ++i)
    if (i == text.size() || text[i] == ',') {
      parts.push_back(Trim(std::string_view(text).substr(start, i - start)));
      start = i + 1;
    }
  if (parts.size() != format.fields.size()) {
    r.error = "ctd line " + Quote(text) + ": " + std::to_string(parts.size()) + " fields: the format has " +
              std::to_string(format.fields.size());
    return r;
  }
  CtdReading reading;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const CtdField f = format.fields[i];
    const Range range = RangeOf(f);
    double v = 0.0;
    const std::string where = "ctd line " + Quote(text) + ": field " + std::to_string(i + 1) + " (" + ToString(f) +
                              ", " + range.unit + ") = '" + parts[i] + "'";
    if (!Decimal(parts[i], v)) {
      r.error = where + ": must be a decimal number";
      return r;
    }
    if (v < range.lo || v > range.hi) {
      r.error = where + ": must be in [" + internal::FormatNumber(range.lo) + ", " + internal::FormatNumber(range.hi) +
                "]";
      return r;
    }
    switch (f) {
      case CtdField::kTemperature: reading.temperature_c = v; break;
      case CtdField::kConductivity: reading.conductivity_s_m = v; break;
      case CtdField::kPressure: reading.pressure_dbar = v; break;
      case CtdField::kSalinity: reading.salinity_psu = v; break;
      case CtdField::kSoundVelocity: reading.sound_velocity_m_s = v; break;
    }
  }
  r.value = reading;
  return r;
}

}  // namespace auvmap::backseat
