#include "auvmap/agent/vehicle/gpsd_source.hpp"

#include <gps.h>

#include <cerrno>
#include <cmath>
#include <cstring>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/host_port.hpp"

namespace auvmap::agent::vehicle {

struct GpsdSource::Link {
  gps_data_t data{};
  bool open = false;
  double gst_time_s = -1e9;  // the latest GST report's time and deviations
  double gst_lat_m = std::nan(""), gst_lon_m = std::nan("");
  ~Link() {
    if (!open) return;
    gps_stream(&data, WATCH_DISABLE, nullptr);
    gps_close(&data);
  }
};

namespace {
double Seconds(const timespec_t& t) { return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec); }
}  // namespace

GpsdSource::GpsdSource(const std::string& option, const std::string& address, double reconnect_period_s)
    : reconnect_period_s_(reconnect_period_s) {
  const std::optional<HostPort> hp = ParseHostPort(address);
  if (!hp) throw InputError(option + " = " + address + ": must be HOST:PORT of gpsd (usually 127.0.0.1:2947)");
  host_ = hp->host;
  port_ = std::to_string(hp->port);
}

GpsdSource::~GpsdSource() = default;

int GpsdSource::fd() const { return link_ ? static_cast<int>(link_->data.gps_fd) : -1; }

void GpsdSource::Connect(double now_s, std::vector<std::string>& events) {
  if (link_ || now_s < next_attempt_s_) return;
  next_attempt_s_ = now_s + reconnect_period_s_;
  auto l = std::make_unique<Link>();
  if (gps_open(host_.c_str(), port_.c_str(), &l->data) != 0) {
    if (!said_failure_)
      events.push_back(Describe() + ": cannot connect (" + gps_errstr(errno) + "); trying every " +
                       std::to_string(reconnect_period_s_) + " s");
    said_failure_ = true;
    return;
  }
  l->open = true;
  gps_stream(&l->data, WATCH_ENABLE | WATCH_JSON, nullptr);
  link_ = std::move(l);
  said_failure_ = false;
  events.push_back(Describe() + ": connected");
}

std::vector<GnssReading> GpsdSource::Poll(double now_s, std::vector<std::string>& events) {
  std::vector<GnssReading> out;
  Connect(now_s, events);
  while (link_ && gps_waiting(&link_->data, 0)) {
    if (gps_read(&link_->data, nullptr, 0) == -1) {
      events.push_back(Describe() + ": link lost");
      link_.reset();
      break;
    }
    const gps_data_t& d = link_->data;
    if (d.set & GST_SET) {
      link_->gst_time_s = Seconds(d.gst.utctime);
      link_->gst_lat_m = d.gst.lat_err_deviation;
      link_->gst_lon_m = d.gst.lon_err_deviation;
    }
    if (!(d.set & LATLON_SET) || !(d.set & TIME_SET)) continue;
    ++reports_;
    GnssReading r;
    const double t = Seconds(d.fix.time);
    r.time_of_day_s = std::fmod(t, 86400.0);
    r.lat_deg = d.fix.latitude;
    r.lon_deg = d.fix.longitude;
    r.mode = d.fix.mode;
    if (std::abs(link_->gst_time_s - t) <= 1.5 && std::isfinite(link_->gst_lat_m) && std::isfinite(link_->gst_lon_m))
      r.sigma_m = std::max(link_->gst_lat_m, link_->gst_lon_m);
    out.push_back(r);
  }
  return out;
}

}  // namespace auvmap::agent::vehicle
