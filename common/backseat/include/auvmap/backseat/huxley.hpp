#pragma once
/// \file
/// The sentences of Bluefin's Standard Payload Interface ("Huxley") that a
/// backseat needs, each with its units converted explicitly at the wire:
/// angles are degrees there and radians here, headings compass degrees
/// [0, 360) there and NED yaw here (the same angle: 0 north, clockwise),
/// latitude and longitude NMEA `ddmm.mmmm` / `dddmm.mmmm` with a hemisphere
/// there and signed decimal degrees here, times of day `hhmmss.ss` (UTC)
/// there and seconds since midnight here, conductivity micro-siemens per
/// centimetre there and S/m here, pressure kPa there and Pa here. Speeds are
/// m/s on both sides.
///
/// Frontseat (vehicle, the TCP server) to backseat (payload):
///   BFNVG navigation: time, lat, N/S, lon, E/W, position quality (1: a
///         GPS fix), altitude (m above the seabed, may be empty), depth (m),
///         heading, roll, pitch (deg), time the solution was computed;
///   BFNVR velocities and rates: time, east, north, down (m/s), pitch
///         rate, roll rate, yaw rate (deg/s);
///   BFCTD the vehicle's CTD: time, conductivity (uS/cm), temperature
///         (deg C), pressure (kPa), time of the sample;
///   BFCTL backseat control (interface 1.10 and later): time, 1 when the
///         backseat has control, 0 when the frontseat holds or took it back;
///   BFMIS mission status: time, mission name, state text ("Running" while
///         a mission runs);
///   BFACK acknowledgement: time, sentence acknowledged, its time, behaviour
///         id, status (0 invalid, 1 not processed, 2 processed, 3 pending),
///         reserved, description;
///   BFSHT the vehicle shuts the payload down.
/// Backseat to frontseat:
///   BPLOG request a sentence: sentence type, ON or OFF;
///   BPSTS heartbeat: time, 1 all well or 0 failed, status text;
///   BPRMB modify the current behaviour (the setpoints): time, heading (deg)
///         or rudder, depth (m) or altitude or pitch, which of the three
///         (0 depth, 1 altitude, 2 pitch), speed (m/s) or rpm, which of the
///         two (1 speed, 0 rpm), which of heading and rudder (0 heading,
///         1 rudder).
///
/// Pure: no I/O. Each parser returns the sentence or an error naming the
/// field, the value and the rule; a sentence of another type is an error.

#include <optional>
#include <string>

#include "auvmap/backseat/nmea.hpp"

namespace auvmap::backseat::huxley {

/// The vehicle's Huxley server listens here by default.
constexpr int kDefaultPort = 29500;

template <typename T>
struct Parsed {
  std::optional<T> value;
  std::string error;
};

struct Nvg {
  double time_s = 0.0;  ///< of day, UTC
  double lat_deg = 0.0, lon_deg = 0.0;
  int position_quality = 0;  ///< 1: the position is a GPS fix
  std::optional<double> altitude_m;
  double depth_m = 0.0;
  double heading_rad = 0.0;  ///< NED yaw, [0, 2 pi)
  double roll_rad = 0.0, pitch_rad = 0.0;
  double computed_s = 0.0;  ///< of day, when the solution was computed
};

struct Nvr {
  double time_s = 0.0;
  double v_north_m_s = 0.0, v_east_m_s = 0.0, v_down_m_s = 0.0;
  double pitch_rate_rad_s = 0.0, roll_rate_rad_s = 0.0, yaw_rate_rad_s = 0.0;
};

struct Ctd {
  double time_s = 0.0;
  double conductivity_s_m = 0.0;
  double temperature_c = 0.0;
  double pressure_pa = 0.0;
  double sample_s = 0.0;  ///< of day, when the sample was taken
};

struct Ctl {
  double time_s = 0.0;
  bool backseat_control = false;
};

struct Mis {
  double time_s = 0.0;
  std::string mission;
  std::string state;
  bool running() const { return state.find("Running") != std::string::npos; }
};

struct Ack {
  enum class Status { kInvalid = 0, kNotProcessed = 1, kProcessed = 2, kPending = 3 };
  double time_s = 0.0;
  std::string acknowledged;  ///< e.g. "BPRMB"
  double command_time_s = 0.0;
  Status status = Status::kProcessed;
  std::string description;
};

/// The setpoints of BPRMB in the one mode the agent sends: heading, depth,
/// speed. Other modes parse (for the emulator's refusal) with their flags.
struct Rmb {
  enum class Vertical { kDepth = 0, kAltitude = 1, kPitch = 2 };
  double time_s = 0.0;
  double heading_rad = 0.0;  ///< or the rudder, when rudder_mode
  double vertical = 0.0;     ///< depth (m), altitude (m) or pitch (rad)
  Vertical vertical_mode = Vertical::kDepth;
  double speed = 0.0;        ///< m/s, or rpm when !speed_mode
  bool speed_mode = true;
  bool rudder_mode = false;
  bool HeadingDepthSpeed() const { return vertical_mode == Vertical::kDepth && speed_mode && !rudder_mode; }
};

struct Sts {
  double time_s = 0.0;
  bool ok = true;
  std::string text;
};

struct Log {
  std::string sentence;  ///< e.g. "NVG"
  bool on = true;
};

Parsed<Nvg> ParseNvg(const Sentence& s);
Parsed<Nvr> ParseNvr(const Sentence& s);
Parsed<Ctd> ParseCtd(const Sentence& s);
Parsed<Ctl> ParseCtl(const Sentence& s);
Parsed<Mis> ParseMis(const Sentence& s);
Parsed<Ack> ParseAck(const Sentence& s);
Parsed<Rmb> ParseRmb(const Sentence& s);
Parsed<Sts> ParseSts(const Sentence& s);
Parsed<Log> ParseLog(const Sentence& s);

/// Whole lines (without CR LF), checksum included.
std::string Format(const Nvg& n);
std::string Format(const Nvr& n);
std::string Format(const Ctd& c);
std::string Format(const Ctl& c);
std::string Format(const Mis& m);
std::string Format(const Ack& a);
std::string Format(const Rmb& r);
std::string Format(const Sts& s);
std::string Format(const Log& l);
/// BFSHT at a time of day.
std::string FormatShutdown(double time_s);

/// NMEA latitude `ddmm.mmmmmm` and hemisphere from signed degrees, and back
/// (nullopt when the text is not that form or out of range).
std::pair<std::string, std::string> FormatLatitude(double deg);
std::pair<std::string, std::string> FormatLongitude(double deg);
std::optional<double> ParseLatitude(const std::string& text, const std::string& hemisphere);
std::optional<double> ParseLongitude(const std::string& text, const std::string& hemisphere);

/// A compass heading in degrees [0, 360) of a yaw in radians, and back
/// (any finite yaw is wrapped).
double HeadingDegrees(double yaw_rad);
double YawRadians(double heading_deg);

}  // namespace auvmap::backseat::huxley
