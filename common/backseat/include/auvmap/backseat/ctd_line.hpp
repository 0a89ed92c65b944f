#pragma once
/// \file
/// One line of a CTD's ASCII output in converted engineering units, as a
/// Sea-Bird SBE 49 FastCAT sends it with `OutputFormat=3` (the default set
/// of fields: temperature in deg C (ITS-90), conductivity in S/m, pressure
/// in decibars, comma separated), optionally followed by salinity (PSU) and
/// sound velocity (m/s) when the instrument is set to send them. Which
/// fields a line carries, in which order, is the configuration's
/// (CtdFormat); a line that does not match it (a field missing or extra,
/// not a number, outside the instrument's range) is an error naming the
/// field, the value and the rule, and never a measurement. Pure: no I/O.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace auvmap::backseat {

enum class CtdField { kTemperature, kConductivity, kPressure, kSalinity, kSoundVelocity };

/// "temperature", "conductivity", "pressure", "salinity", "sound_velocity".
const char* ToString(CtdField f);
/// \throws InputError naming `where`, the value and the names accepted.
CtdField ParseCtdField(const std::string& name, const std::string& where);

struct CtdFormat {
  std::vector<CtdField> fields{CtdField::kTemperature, CtdField::kConductivity, CtdField::kPressure};
  /// \throws InputError: no field, or one given twice.
  void ValidateOrThrow(const std::string& prefix = "ctd.fields") const;
};

struct CtdReading {
  std::optional<double> temperature_c, conductivity_s_m, pressure_dbar, salinity_psu, sound_velocity_m_s;
  /// The value of a field the format holds.
  std::optional<double> Get(CtdField f) const;
};

struct ParsedCtdLine {
  std::optional<CtdReading> value;
  std::string error;
  bool blank = false;  ///< an empty line or the instrument's prompt: neither a reading nor an error
};

/// Parses one line (CR, LF and surrounding blanks ignored). An empty line
/// and the SBE prompt `S>` are `blank`.
ParsedCtdLine ParseCtdLine(std::string_view line, const CtdFormat& format);

}  // namespace auvmap::backseat
