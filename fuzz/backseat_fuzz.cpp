// The backseat interfaces' parsers on arbitrary lines: NMEA framing and
// checksums, every Huxley sentence the drivers and the emulator read, and
// a CTD's converted-units lines. Each line is parsed or refused with a
// reason; never a crash. A sentence that parses formats back into one that
// parses again.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "auvmap/backseat/ctd_line.hpp"
#include "auvmap/backseat/huxley.hpp"
#include "auvmap/backseat/nmea.hpp"

namespace {

namespace bs = auvmap::backseat;
namespace hx = auvmap::backseat::huxley;

// The value parsed again from its own formatting (the invariant), or abort.
template <typename T, typename Parse>
void RoundTrip(const T& value, Parse parse) {
  const bs::ParsedSentence again = bs::ParseSentence(hx::Format(value));
  if (!again.value || !parse(*again.value).value) std::abort();
}

template <typename Parse>
void Try(const bs::Sentence& s, Parse parse) {
  const auto p = parse(s);
  if (p.value) RoundTrip(*p.value, parse);
}

void Line(std::string_view line) {
  (void)bs::ParseCtdLine(line, bs::CtdFormat{});
  const bs::ParsedSentence p = bs::ParseSentence(line);
  if (!p.value) return;
  const bs::Sentence& s = *p.value;
  const std::string a = s.address();
  if (a == "BFNVG") Try(s, hx::ParseNvg);
  else if (a == "BFNVR") Try(s, hx::ParseNvr);
  else if (a == "BFCTD") Try(s, hx::ParseCtd);
  else if (a == "BFCTL") Try(s, hx::ParseCtl);
  else if (a == "BFMIS") Try(s, hx::ParseMis);
  else if (a == "BFACK") Try(s, hx::ParseAck);
  else if (a == "BPRMB") Try(s, hx::ParseRmb);
  else if (a == "BPSTS") Try(s, hx::ParseSts);
  else if (a == "BPLOG") Try(s, hx::ParseLog);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  std::size_t start = 0;
  while (start <= all.size()) {
    const std::size_t end = all.find('\n', start);
    Line(all.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return 0;
}
