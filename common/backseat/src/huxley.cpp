#include "auvmap/backseat/huxley.hpp"

#include <cmath>
#include <cstdio>

#include "auvmap/common/demand.hpp"

namespace auvmap::backseat::huxley {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

std::string Fixed(double v, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// Runs read(reader) for a sentence of the expected address; any InputError
// becomes the parse error.
template <typename T, typename Read>
Parsed<T> ParseAs(const Sentence& s, const char* address, Read read) {
  Parsed<T> r;
  if (s.address() != address) {
    r.error = s.address() + ": not a " + address + " sentence";
    return r;
  }
  try {
    r.value = read(FieldReader(s));
  } catch (const InputError& e) {
    r.error = e.what();
  }
  return r;
}

// Degrees and minutes: `deg_digits` digits of degrees, then minutes.
std::optional<double> ParseDegreesMinutes(const std::string& text, std::size_t deg_digits, double max_deg) {
  if (text.size() < deg_digits + 2) return std::nullopt;
  for (std::size_t i = 0; i < deg_digits + 2; ++i)
    if (text[i] < '0' || text[i] > '9') return std::nullopt;
  const double deg = std::atof(text.substr(0, deg_digits).c_str());
  const std::string minutes = text.substr(deg_digits);
  if (minutes.size() > 2 && minutes[2] != '.') return std::nullopt;
  for (std::size_t i = 3; i < minutes.size(); ++i)
    if (minutes[i] < '0' || minutes[i] > '9') return std::nullopt;
  const double min = std::atof(minutes.c_str());
  if (min >= 60.0) return std::nullopt;
  const double v = deg + min / 60.0;
  if (v > max_deg) return std::nullopt;
  return v;
}

std::pair<std::string, std::string> FormatDegreesMinutes(double deg, int deg_digits, const char* pos,
                                                         const char* neg) {
  const double a = std::abs(deg);
  int whole = static_cast<int>(std::floor(a));
  double min = (a - whole) * 60.0;
  // Minutes printed with 6 decimals (0.2 mm of latitude); a rounding to 60
  // carries into the degrees.
  if (std::round(min * 1e6) >= 60e6) {
    whole += 1;
    min = 0.0;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%0*d%09.6f", deg_digits, whole, min);
  return {buf, deg < 0 ? neg : pos};
}

// Free text for a field: the characters a field may not hold become ';'
// (commas) or are dropped.
std::string Clean(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == ',') out += ';';
    else if (c != '$' && c != '*' && static_cast<unsigned char>(c) >= 0x20 && static_cast<unsigned char>(c) <= 0x7e)
      out += c;
  }
  return out;
}

}  // namespace

double HeadingDegrees(double yaw_rad) {
  double d = std::fmod(yaw_rad / kDeg, 360.0);
  if (d < 0) d += 360.0;
  if (d >= 360.0) d -= 360.0;
  return d;
}

double YawRadians(double heading_deg) {
  double r = std::fmod(heading_deg, 360.0) * kDeg;
  if (r < 0) r += 2 * kPi;
  return r;
}

std::pair<std::string, std::string> FormatLatitude(double deg) { return FormatDegreesMinutes(deg, 2, "N", "S"); }
std::pair<std::string, std::string> FormatLongitude(double deg) { return FormatDegreesMinutes(deg, 3, "E", "W"); }

std::optional<double> ParseLatitude(const std::string& text, const std::string& hemisphere) {
  if (hemisphere != "N" && hemisphere != "S") return std::nullopt;
  const auto v = ParseDegreesMinutes(text, 2, 90.0);
  if (!v) return std::nullopt;
  return hemisphere == "S" ? -*v : *v;
}

std::optional<double> ParseLongitude(const std::string& text, const std::string& hemisphere) {
  if (hemisphere != "E" && hemisphere != "W") return std::nullopt;
  const auto v = ParseDegreesMinutes(text, 3, 180.0);
  if (!v) return std::nullopt;
  return hemisphere == "W" ? -*v : *v;
}

Parsed<Nvg> ParseNvg(const Sentence& s) {
  return ParseAs<Nvg>(s, "BFNVG", [&](const FieldReader& f) {
    f.RequireCount(12);
    Nvg n;
    n.time_s = f.TimeOfDay(1, "time");
    const auto lat = ParseLatitude(f.Text(2), f.Text(3));
    if (!lat)
      throw InputError("BFNVG fields 2, 3 (latitude) = '" + f.Text(2) + "', '" + f.Text(3) +
                       "': must be ddmm.mmmm within 90 degrees and N or S");
    const auto lon = ParseLongitude(f.Text(4), f.Text(5));
    if (!lon)
      throw InputError("BFNVG fields 4, 5 (longitude) = '" + f.Text(4) + "', '" + f.Text(5) +
                       "': must be dddmm.mmmm within 180 degrees and E or W");
    n.lat_deg = *lat;
    n.lon_deg = *lon;
    n.position_quality = f.Integer(6, "position quality", 0, 9);
    n.altitude_m = f.OptionalNumber(7, "altitude, m", 0.0, 12000.0);
    n.depth_m = f.Number(8, "depth, m", -10.0, 12000.0);
    n.heading_rad = YawRadians(f.Number(9, "heading, deg", 0.0, 360.0));
    n.roll_rad = f.Number(10, "roll, deg", -180.0, 180.0) * kDeg;
    n.pitch_rad = f.Number(11, "pitch, deg", -90.0, 90.0) * kDeg;
    n.computed_s = f.TimeOfDay(12, "time computed");
    return n;
  });
}

Parsed<Nvr> ParseNvr(const Sentence& s) {
  return ParseAs<Nvr>(s, "BFNVR", [&](const FieldReader& f) {
    f.RequireCount(7);
    Nvr n;
    n.time_s = f.TimeOfDay(1, "time");
    n.v_east_m_s = f.Number(2, "east velocity, m/s", -20.0, 20.0);
    n.v_north_m_s = f.Number(3, "north velocity, m/s", -20.0, 20.0);
    n.v_down_m_s = f.Number(4, "down velocity, m/s", -20.0, 20.0);
    n.pitch_rate_rad_s = f.Number(5, "pitch rate, deg/s", -360.0, 360.0) * kDeg;
    n.roll_rate_rad_s = f.Number(6, "roll rate, deg/s", -360.0, 360.0) * kDeg;
    n.yaw_rate_rad_s = f.Number(7, "yaw rate, deg/s", -360.0, 360.0) * kDeg;
    return n;
  });
}

Parsed<Ctd> ParseCtd(const Sentence& s) {
  return ParseAs<Ctd>(s, "BFCTD", [&](const FieldReader& f) {
    f.RequireCount(5);
    Ctd c;
    c.time_s = f.TimeOfDay(1, "time");
    c.conductivity_s_m = f.Number(2, "conductivity, uS/cm", 0.0, 100000.0) * 1e-4;
    c.temperature_c = f.Number(3, "temperature, deg C", -5.0, 45.0);
    c.pressure_pa = f.Number(4, "pressure, kPa", -100.0, 120000.0) * 1e3;
    c.sample_s = f.TimeOfDay(5, "time of the sample");
    return c;
  });
}

Parsed<Ctl> ParseCtl(const Sentence& s) {
  return ParseAs<Ctl>(s, "BFCTL", [&](const FieldReader& f) {
    f.RequireCount(2);
    Ctl c;
    c.time_s = f.TimeOfDay(1, "time");
    c.backseat_control = f.Integer(2, "backseat control", 0, 1) == 1;
    return c;
  });
}

Parsed<Mis> ParseMis(const Sentence& s) {
  return ParseAs<Mis>(s, "BFMIS", [&](const FieldReader& f) {
    f.RequireCount(3);
    Mis m;
    m.time_s = f.TimeOfDay(1, "time");
    m.mission = f.Text(2);
    m.state = f.Text(3);
    return m;
  });
}

Parsed<Ack> ParseAck(const Sentence& s) {
  return ParseAs<Ack>(s, "BFACK", [&](const FieldReader& f) {
    f.RequireCount(5);
    Ack a;
    a.time_s = f.TimeOfDay(1, "time");
    a.acknowledged = f.Text(2);
    a.command_time_s = f.Empty(3) ? 0.0 : f.TimeOfDay(3, "time of the command");
    a.status = static_cast<Ack::Status>(f.Integer(5, "status", 0, 3));
    if (s.fields.size() >= 7) a.description = f.Text(7);
    return a;
  });
}

Parsed<Rmb> ParseRmb(const Sentence& s) {
  return ParseAs<Rmb>(s, "BPRMB", [&](const FieldReader& f) {
    f.RequireCount(7);
    Rmb r;
    r.time_s = f.TimeOfDay(1, "time");
    r.rudder_mode = f.Integer(7, "heading or rudder", 0, 1) == 1;
    r.heading_rad = r.rudder_mode ? f.Number(2, "rudder, deg", -90.0, 90.0) * kDeg
                                  : YawRadians(f.Number(2, "heading, deg", 0.0, 360.0));
    r.vertical_mode = static_cast<Rmb::Vertical>(f.Integer(4, "depth, altitude or pitch", 0, 2));
    r.vertical = r.vertical_mode == Rmb::Vertical::kPitch ? f.Number(3, "pitch, deg", -90.0, 90.0) * kDeg
                                                          : f.Number(3, "depth or altitude, m", 0.0, 12000.0);
    r.speed_mode = f.Integer(6, "speed or rpm", 0, 1) == 1;
    r.speed = r.speed_mode ? f.Number(5, "speed, m/s", 0.0, 20.0) : f.Number(5, "rpm", 0.0, 10000.0);
    return r;
  });
}

Parsed<Sts> ParseSts(const Sentence& s) {
  return ParseAs<Sts>(s, "BPSTS", [&](const FieldReader& f) {
    f.RequireCount(3);
    Sts st;
    st.time_s = f.TimeOfDay(1, "time");
    st.ok = f.Integer(2, "status", 0, 1) == 1;
    st.text = f.Text(3);
    return st;
  });
}

Parsed<Log> ParseLog(const Sentence& s) {
  return ParseAs<Log>(s, "BPLOG", [&](const FieldReader& f) {
    f.RequireCount(2);
    Log l;
    l.sentence = f.Text(1);
    if (f.Text(2) != "ON" && f.Text(2) != "OFF")
      throw InputError("BPLOG field 2 (on or off) = '" + f.Text(2) + "': must be ON or OFF");
    l.on = f.Text(2) == "ON";
    return l;
  });
}

std::string Format(const Nvg& n) {
  const auto [lat, ns] = FormatLatitude(n.lat_deg);
  const auto [lon, ew] = FormatLongitude(n.lon_deg);
  return FormatSentence("BFNVG", {FormatTimeOfDay(n.time_s), lat, ns, lon, ew, std::to_string(n.position_quality),
                                  n.altitude_m ? Fixed(*n.altitude_m, 2) : "", Fixed(n.depth_m, 3),
                                  Fixed(HeadingDegrees(n.heading_rad), 3), Fixed(n.roll_rad / kDeg, 3),
                                  Fixed(n.pitch_rad / kDeg, 3), FormatTimeOfDay(n.computed_s)});
}

std::string Format(const Nvr& n) {
  return FormatSentence("BFNVR", {FormatTimeOfDay(n.time_s), Fixed(n.v_east_m_s, 4), Fixed(n.v_north_m_s, 4),
                                  Fixed(n.v_down_m_s, 4), Fixed(n.pitch_rate_rad_s / kDeg, 4),
                                  Fixed(n.roll_rate_rad_s / kDeg, 4), Fixed(n.yaw_rate_rad_s / kDeg, 4)});
}

std::string Format(const Ctd& c) {
  return FormatSentence("BFCTD", {FormatTimeOfDay(c.time_s), Fixed(c.conductivity_s_m * 1e4, 3),
                                  Fixed(c.temperature_c, 6), Fixed(c.pressure_pa * 1e-3, 3),
                                  FormatTimeOfDay(c.sample_s)});
}

std::string Format(const Ctl& c) {
  return FormatSentence("BFCTL", {FormatTimeOfDay(c.time_s), c.backseat_control ? "1" : "0"});
}

std::string Format(const Mis& m) { return FormatSentence("BFMIS", {FormatTimeOfDay(m.time_s), Clean(m.mission), Clean(m.state)}); }

std::string Format(const Ack& a) {
  return FormatSentence("BFACK", {FormatTimeOfDay(a.time_s), Clean(a.acknowledged), FormatTimeOfDay(a.command_time_s),
                                  "", std::to_string(static_cast<int>(a.status)), "", Clean(a.description)});
}

std::string Format(const Rmb& r) {
  const std::string first =
      r.rudder_mode ? Fixed(r.heading_rad / kDeg, 3) : Fixed(HeadingDegrees(r.heading_rad), 3);
  const std::string vertical =
      r.vertical_mode == Rmb::Vertical::kPitch ? Fixed(r.vertical / kDeg, 3) : Fixed(r.vertical, 3);
  return FormatSentence("BPRMB", {FormatTimeOfDay(r.time_s), first, vertical,
                                  std::to_string(static_cast<int>(r.vertical_mode)),
                                  Fixed(r.speed, r.speed_mode ? 3 : 1), r.speed_mode ? "1" : "0",
                                  r.rudder_mode ? "1" : "0"});
}

std::string Format(const Sts& s) {
  return FormatSentence("BPSTS", {FormatTimeOfDay(s.time_s), s.ok ? "1" : "0", Clean(s.text)});
}

std::string Format(const Log& l) { return FormatSentence("BPLOG", {Clean(l.sentence), l.on ? "ON" : "OFF"}); }

std::string FormatShutdown(double time_s) { return FormatSentence("BFSHT", {FormatTimeOfDay(time_s)}); }

}  // namespace auvmap::backseat::huxley
