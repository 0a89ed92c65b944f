// The gpsd source against Debian's gpsd, fed by gpsfake from an NMEA log
// written here (RMC, GGA and GST at a known position near the test's
// origin): the fixes arrive with their UTC time, position, mode and the
// receiver's deviation; a gpsd that is not there is said once, not thrown.
#include "auvmap/agent/vehicle/gpsd_source.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/line_socket.hpp"

extern char** environ;

namespace auvmap::agent::vehicle {
namespace {

std::string Sentence(const std::string& body) {
  unsigned c = 0;
  for (char ch : body) c ^= static_cast<unsigned char>(ch);
  char tail[8];
  std::snprintf(tail, sizeof tail, "*%02X\r\n", c);
  return "$" + body + tail;
}

// 41 deg 31.2 min N, 70 deg 40.2 min W: 41.52, -70.67.
std::string Log() {
  std::string log;
  for (int s = 0; s < 20; ++s) {
    char t[16];
    std::snprintf(t, sizeof t, "1200%02d.00", s);
    log += Sentence(std::string("GPRMC,") + t + ",A,4131.2000,N,07040.2000,W,0.5,90.0,231226,,,A");
    log += Sentence(std::string("GPGGA,") + t + ",4131.2000,N,07040.2000,W,1,08,0.9,0.0,M,-34.0,M,,");
    log += Sentence(std::string("GPGST,") + t + ",1.2,2.0,1.5,45.0,1.8,1.6,3.0");
  }
  return log;
}

int FreePort() {
  LineListener probe("127.0.0.1", 0, "test");
  return probe.port();
}

struct Gpsfake {
  explicit Gpsfake(int port) {
    const std::string path = testing::TempDir() + "gpsd_source_test.nmea";
    std::ofstream(path) << Log();
    const std::string p = std::to_string(port);
    std::vector<std::string> args = {"gpsfake", "-q", "-1", "-c", "0.1", "-P", p, path};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawnp(&pid, "gpsfake", nullptr, nullptr, argv.data(), environ) != 0) pid = -1;
  }
  ~Gpsfake() {
    if (pid <= 0) return;
    kill(pid, SIGTERM);
    waitpid(pid, nullptr, 0);
  }
  pid_t pid = -1;
};

TEST(GpsdSource, FixesFromGpsdFedByGpsfake) {
  const int port = FreePort();
  Gpsfake fake(port);
  ASSERT_GT(fake.pid, 0) << "gpsfake (Debian's gpsd-clients) did not start";
  GpsdSource gpsd("--gpsd", "127.0.0.1:" + std::to_string(port), 0.2);
  std::vector<GnssReading> got;
  std::vector<std::string> events;
  const auto t0 = std::chrono::steady_clock::now();
  double now = 0.0;
  while (got.size() < 5 && now < 20.0) {
    for (const auto& r : gpsd.Poll(now, events)) got.push_back(r);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    now = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  ASSERT_GE(got.size(), 5u) << (events.empty() ? "" : events.back());
  EXPECT_EQ(events.back(), "gpsd 127.0.0.1:" + std::to_string(port) + ": connected");
  bool with_sigma = false;
  for (const GnssReading& r : got) {
    EXPECT_NEAR(r.lat_deg, 41.52, 1e-9);
    EXPECT_NEAR(r.lon_deg, -70.67, 1e-9);
    EXPECT_GE(r.mode, 2);
    EXPECT_GE(r.time_of_day_s, 12 * 3600.0);
    EXPECT_LT(r.time_of_day_s, 12 * 3600.0 + 20.0);
    EXPECT_NEAR(r.time_of_day_s, std::round(r.time_of_day_s), 1e-6);  // the log's whole seconds
    if (std::isfinite(r.sigma_m)) {
      EXPECT_DOUBLE_EQ(r.sigma_m, 1.8);  // the GST's larger deviation
      with_sigma = true;
    }
  }
  EXPECT_TRUE(with_sigma);
}

TEST(GpsdSource, AGpsdThatIsNotThereIsSaidOnce) {
  GpsdSource gpsd("--gpsd", "127.0.0.1:" + std::to_string(FreePort()), 0.0);
  std::vector<std::string> events;
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(gpsd.Poll(i, events).empty());
  ASSERT_EQ(events.size(), 1u);
  EXPECT_NE(events[0].find("cannot connect"), std::string::npos) << events[0];
  EXPECT_EQ(gpsd.fd(), -1);
}

TEST(GpsdSource, TheAddressesRule) {
  for (const char* bad : {"localhost", ":2947", "host:0", "host:2947x"}) {
    try {
      GpsdSource("--gpsd", bad);
      ADD_FAILURE() << bad;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()), std::string("--gpsd = ") + bad + ": must be HOST:PORT of gpsd (usually 127.0.0.1:2947)");
    }
  }
}

}  // namespace
}  // namespace auvmap::agent::vehicle
