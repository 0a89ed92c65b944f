#include "auvmap/agent/vehicle/serial_ctd.hpp"

#include <algorithm>

#include "auvmap/common/demand.hpp"
#include "auvmap/common/serial_line.hpp"

namespace auvmap::agent::vehicle {

void SerialCtdConfig::ValidateOrThrow(const std::string& prefix) const {
  if (port.empty()) throw InputError(prefix + ".port = \"\": must name the serial device (for example /dev/ttyUSB0)");
  CheckSerialBaud(baud, prefix + ".baud");
  format.ValidateOrThrow(prefix + ".fields");
  if (std::find(format.fields.begin(), format.fields.end(), field) == format.fields.end())
    throw InputError(prefix + ".field = " + backseat::ToString(field) + ": must be one of the line's fields");
}

SerialCtd::SerialCtd(SerialCtdConfig config) : c_(std::move(config)) {
  c_.ValidateOrThrow();
  line_ = OpenSerialLine(c_.port, c_.baud, "ctd");
  ++counters_.opens;
}

std::string SerialCtd::Describe() const {
  return "CTD on " + c_.port + " at " + std::to_string(c_.baud) + " baud";
}

void SerialCtd::Reopen(double now_s, std::vector<std::string>& events) {
  if (now_s < next_open_s_) return;
  next_open_s_ = now_s + c_.reopen_period_s;
  try {
    line_ = OpenSerialLine(c_.port, c_.baud, "ctd");
    ++counters_.opens;
    first_line_ = true;
    events.push_back(Describe() + ": open again");
  } catch (const InputError&) {
    // Said when it closed; tried again at the period.
  }
}

std::vector<CtdSample> SerialCtd::Poll(double now_s, std::vector<std::string>& rejects,
                                       std::vector<std::string>& events) {
  std::vector<CtdSample> out;
  if (!line_ || !line_->open()) Reopen(now_s, events);
  if (!line_ || !line_->open()) return out;
  std::string why;
  for (const std::string& text : line_->ReadLines(&why)) {
    ++counters_.lines;
    const backseat::ParsedCtdLine p = backseat::ParseCtdLine(text, c_.format);
    const bool first = first_line_;
    first_line_ = false;
    if (p.blank) {
      ++counters_.blank;
      continue;
    }
    if (!p.value) {
      if (first) {
        ++counters_.partial;
        events.push_back(Describe() + ": the first line was partial (" + p.error + ")");
      } else {
        ++counters_.bad;
        rejects.push_back("CTD line " + std::to_string(counters_.lines) + ": " + p.error);
      }
      continue;
    }
    ++counters_.samples;
    out.push_back(CtdSample{now_s, *p.value->Get(c_.field)});
  }
  for (const std::string& cut : line_->TakeOverlong()) {
    ++counters_.bad;
    rejects.push_back("CTD line of more than " + std::to_string(LineConnection::kMaxLine) + " characters cut off (" +
                      cut.substr(0, 20) + "...)");
  }
  if (!line_->open()) {
    events.push_back(Describe() + ": closed (" + why + "); opening it again every " +
                     std::to_string(c_.reopen_period_s) + " s");
    next_open_s_ = now_s + c_.reopen_period_s;
  }
  return out;
}

}  // namespace auvmap::agent::vehicle
