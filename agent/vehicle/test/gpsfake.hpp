#pragma once
// gpsd fed by Debian's gpsfake from an NMEA log the test writes (RMC, GGA
// and GST once a second from 12:00:00 UTC on 2026-12-23 at 41.52 N, 70.67
// W), for the tests of the gpsd source and the huxley driver.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "auvmap/common/line_socket.hpp"
#include "child_process.hpp"

namespace auvmap::agent::vehicle::testing_gpsfake {

inline std::string Sentence(const std::string& body) {
  unsigned c = 0;
  for (char ch : body) c ^= static_cast<unsigned char>(ch);
  char tail[8];
  std::snprintf(tail, sizeof tail, "*%02X\r\n", c);
  return "$" + body + tail;
}

// 41 deg 31.2 min N, 70 deg 40.2 min W: 41.52, -70.67.
inline std::string Log() {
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

inline int FreePort() {
  LineListener probe("127.0.0.1", 0, "test");
  return probe.port();
}

/// gpsfake playing Log() once on port, 0.1 s between sentences.
inline std::string LogFile() {
  const std::string path = ::testing::TempDir() + "gpsd_source_test.nmea";
  std::ofstream(path) << Log();
  return path;
}

struct Gpsfake : testing_child::ChildProcess {
  explicit Gpsfake(int port)
      : ChildProcess({"gpsfake", "-q", "-1", "-c", "0.1", "-P", std::to_string(port), LogFile()}) {}
};

}  // namespace auvmap::agent::vehicle::testing_gpsfake
