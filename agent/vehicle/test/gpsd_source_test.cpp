// The gpsd source against Debian's gpsd, fed by gpsfake from an NMEA log
// written here (RMC, GGA and GST at a known position near the test's
// origin): the fixes arrive with their UTC time, position, mode and the
// receiver's deviation; a gpsd that is not there is said once, not thrown.
#include "auvmap/agent/vehicle/gpsd_source.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/line_socket.hpp"
#include "gpsfake.hpp"

namespace auvmap::agent::vehicle {
namespace {

using namespace testing_gpsfake;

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
