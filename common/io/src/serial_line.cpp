#include "auvmap/common/serial_line.hpp"

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

#include "auvmap/common/demand.hpp"

namespace auvmap {
namespace {

speed_t Speed(int baud) {
  switch (baud) {
    case 1200: return B1200;
    case 2400: return B2400;
    case 4800: return B4800;
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    default: return B0;
  }
}

}  // namespace

const std::vector<int>& SerialBauds() {
  static const std::vector<int> bauds = {1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200, 230400};
  return bauds;
}

void CheckSerialBaud(int baud, const std::string& field) {
  if (Speed(baud) != B0) return;
  std::string list;
  for (int b : SerialBauds()) list += (list.empty() ? "" : ", ") + std::to_string(b);
  throw InputError(field + " = " + std::to_string(baud) + ": must be one of " + list);
}

LineConnection OpenSerialLine(const std::string& path, int baud, const std::string& option) {
  CheckSerialBaud(baud, option + ".baud");
  const speed_t speed = Speed(baud);
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw InputError(option + ".port = " + path + ": cannot be opened (" + std::strerror(errno) + ")");
  termios t{};
  if (::tcgetattr(fd, &t) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    throw InputError(option + ".port = " + path + ": not a serial line (" + why + ")");
  }
  ::cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);
  t.c_cflag = (t.c_cflag & ~static_cast<tcflag_t>(CSIZE)) | CS8;
  t.c_cc[VMIN] = 1;
  t.c_cc[VTIME] = 0;
  ::cfsetispeed(&t, speed);
  ::cfsetospeed(&t, speed);
  if (::tcsetattr(fd, TCSANOW, &t) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    throw InputError(option + ".port = " + path + ": cannot be set to " + std::to_string(baud) + " 8N1 (" + why + ")");
  }
  ::tcflush(fd, TCIFLUSH);
  return LineConnection(fd, path);
}

}  // namespace auvmap
