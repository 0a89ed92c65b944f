// The serial CTD reader on a pseudo-terminal pair made by socat (Debian's):
// the test writes an SBE 49's converted-units lines to one end, good and
// malformed, and the reader on the other end turns only the good ones into
// samples, stamped on arrival, and counts and names each bad one; the
// configuration's rules.
#include "auvmap/agent/vehicle/serial_ctd.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "auvmap/common/demand.hpp"
#include "child_process.hpp"

namespace auvmap::agent::vehicle {
namespace {

bool Exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

std::string Unlinked(const std::string& path) {
  ::unlink(path.c_str());
  return path;
}

/// socat joining two pseudo-terminals, linked as <dir>/..._ctd and _feed.
struct PtyPair {
  PtyPair()
      : ctd(Unlinked(testing::TempDir() + "serial_ctd_test_ctd")),
        feed(Unlinked(testing::TempDir() + "serial_ctd_test_feed")),
        socat({"socat", "PTY,raw,echo=0,link=" + ctd, "PTY,raw,echo=0,link=" + feed}),
        pid(socat.pid) {
    for (int i = 0; i < 200 && pid > 0 && !(Exists(ctd) && Exists(feed)); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::string ctd, feed;
  testing_child::ChildProcess socat;
  pid_t pid;
};

TEST(SerialCtd, OnlyTheGoodLinesOfAPseudoTerminalBecomeSamples) {
  PtyPair pty;
  ASSERT_GT(pty.pid, 0) << "socat did not start";
  ASSERT_TRUE(Exists(pty.ctd) && Exists(pty.feed));
  SerialCtdConfig c;
  c.port = pty.ctd;
  c.baud = 9600;
  SerialCtd ctd(c);
  const int out = ::open(pty.feed.c_str(), O_WRONLY | O_NOCTTY);
  ASSERT_GE(out, 0);
  const std::string lines =
      "S>\r\n"
      " 20.1234,  4.12345,   10.123\r\n"  // temperature, conductivity, pressure
      " 20.1240,  abc,   10.125\r\n"      // not a number
      " 20.1250,  4.12350\r\n"            // a field missing
      " 99.0000,  4.12350,   10.130\r\n"  // beyond the instrument's range
      " 20.1260,  4.12360,   10.131\r\n";
  ASSERT_EQ(::write(out, lines.data(), lines.size()), static_cast<ssize_t>(lines.size()));
  std::vector<CtdSample> got;
  std::vector<std::string> rejects, events;
  for (int i = 0; i < 200 && got.size() + rejects.size() < 5; ++i) {
    for (const auto& s : ctd.Poll(0.01 * i, rejects, events)) got.push_back(s);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::close(out);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_DOUBLE_EQ(got[0].value, 20.1234);
  EXPECT_DOUBLE_EQ(got[1].value, 20.1260);
  EXPECT_GE(got[1].arrival_s, got[0].arrival_s);
  ASSERT_EQ(rejects.size(), 3u);
  EXPECT_NE(rejects[0].find("conductivity"), std::string::npos) << rejects[0];
  EXPECT_NE(rejects[1].find("CTD line 4"), std::string::npos) << rejects[1];
  EXPECT_NE(rejects[2].find("temperature"), std::string::npos) << rejects[2];
  EXPECT_EQ(ctd.counters().bad, 3u);
  EXPECT_EQ(ctd.counters().blank, 1u);
  EXPECT_EQ(ctd.counters().samples, 2u);
  EXPECT_EQ(ctd.counters().partial, 0u);
}

TEST(SerialCtd, TheConfigurationsRules) {
  auto error = [](SerialCtdConfig c) {
    try {
      c.ValidateOrThrow();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  SerialCtdConfig c;
  EXPECT_EQ(error(c), "ctd.port = \"\": must name the serial device (for example /dev/ttyUSB0)");
  c.port = "/dev/ttyUSB0";
  c.baud = 9601;
  EXPECT_EQ(error(c), "ctd.baud = 9601: must be one of 1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200, 230400");
  c.baud = 9600;
  c.field = backseat::CtdField::kSalinity;
  EXPECT_EQ(error(c), "ctd.field = salinity: must be one of the line's fields");
  c.field = backseat::CtdField::kTemperature;
  c.port = "/nonexistent/tty";
  try {
    SerialCtd{c};
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "ctd.port = /nonexistent/tty: cannot be opened (No such file or directory)");
  }
}

}  // namespace
}  // namespace auvmap::agent::vehicle
