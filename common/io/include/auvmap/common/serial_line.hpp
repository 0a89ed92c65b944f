#pragma once
/// \file
/// A serial line (an instrument's RS-232, a USB serial adapter, a
/// pseudo-terminal) opened raw at a baud rate, 8 data bits, no parity, one
/// stop bit, no flow control, non-blocking, as a LineConnection: whole
/// lines in (LF-ended, a CR before it dropped), overlong ones cut off.
#include <string>
#include <vector>

#include "auvmap/common/line_socket.hpp"

namespace auvmap {

/// The baud rates a serial line is opened at.
const std::vector<int>& SerialBauds();
/// \throws InputError naming `field` when baud is not one of them.
void CheckSerialBaud(int baud, const std::string& field);

/// Opens `path` at `baud`. \throws InputError naming `option` when the
/// baud rate is not one of SerialBauds() or the device cannot be opened
/// or set up (with the system's reason).
LineConnection OpenSerialLine(const std::string& path, int baud, const std::string& option);

}  // namespace auvmap
