// NMEA framing against the published example sentences (their checksums
// as printed in the NMEA 0183 references), and every way a line can be
// wrong, each named.
#include "auvmap/backseat/nmea.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "auvmap/common/demand.hpp"

namespace auvmap::backseat {
namespace {

TEST(Nmea, TheChecksumsOfThePublishedExamples) {
  // The GGA and RMC examples of the NMEA references, with checksums 47, 6A.
  const auto gga = ParseSentence("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n");
  ASSERT_TRUE(gga.value) << gga.error;
  EXPECT_EQ(gga.value->talker, "GP");
  EXPECT_EQ(gga.value->type, "GGA");
  ASSERT_EQ(gga.value->fields.size(), 14u);
  EXPECT_EQ(gga.value->fields[1], "4807.038");
  EXPECT_EQ(gga.value->fields[13], "");
  const auto rmc = ParseSentence("$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A");
  ASSERT_TRUE(rmc.value) << rmc.error;
  EXPECT_EQ(Checksum("GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W"), 0x6A);
}

TEST(Nmea, FormatThenParseGivesTheFields) {
  const std::string line = FormatSentence("BPSTS", {"120000.000", "1", "all well"});
  EXPECT_EQ(line.substr(0, 27), "$BPSTS,120000.000,1,all wel");
  const auto back = ParseSentence(line);
  ASSERT_TRUE(back.value) << back.error;
  EXPECT_EQ(back.value->address(), "BPSTS");
  EXPECT_EQ(back.value->fields, (std::vector<std::string>{"120000.000", "1", "all well"}));
  EXPECT_TRUE(ParseSentence(line.substr(0, line.size() - 2) + "00").error.find("checksum *00") != std::string::npos);
}

TEST(Nmea, EveryMalformedLineIsNamed) {
  EXPECT_EQ(ParseSentence("GPGGA,1*00").error, "sentence 'GPGGA,1*00': must start with '$'");
  EXPECT_EQ(ParseSentence("$GPGGA,1").error, "sentence '$GPGGA,1': must end with '*' and two hex digits of checksum");
  EXPECT_EQ(ParseSentence("$GPGGA,1*G1").error, "sentence '$GPGGA,1*G1': checksum 'G1' is not two hex digits");
  char want[3];
  std::snprintf(want, sizeof want, "%02X", 'G' ^ 'P' ^ 'G' ^ 'G' ^ 'A' ^ ',' ^ '1');
  EXPECT_EQ(ParseSentence("$GPGGA,1*00").error,
            std::string("sentence '$GPGGA,1*00': checksum *00, the sentence's characters give *") + want);
  std::string bad = "$gpgga,1*";
  char hex[3];
  std::snprintf(hex, sizeof hex, "%02X", Checksum("gpgga,1"));
  EXPECT_EQ(ParseSentence(bad + hex).error, "sentence '" + bad + hex + "': address 'gpgga' must be 5 upper-case letters or digits");
  EXPECT_NE(ParseSentence(std::string(600, 'x')).error.find("600 characters: must be at most 512"), std::string::npos);
  std::snprintf(hex, sizeof hex, "%02X", Checksum("GPGGA,\x01"));
  EXPECT_NE(ParseSentence(std::string("$GPGGA,\x01*") + hex).error.find("holds a character"), std::string::npos);
}

TEST(Nmea, TimesOfDay) {
  EXPECT_EQ(ParseTimeOfDay("123519"), 12 * 3600 + 35 * 60 + 19);
  EXPECT_DOUBLE_EQ(*ParseTimeOfDay("000001.25"), 1.25);
  EXPECT_FALSE(ParseTimeOfDay("240000"));
  EXPECT_FALSE(ParseTimeOfDay("1235"));
  EXPECT_FALSE(ParseTimeOfDay("123519."));
  EXPECT_FALSE(ParseTimeOfDay("12a519"));
  EXPECT_EQ(FormatTimeOfDay(45296.789), "123456.789");
  EXPECT_EQ(FormatTimeOfDay(86400.5), "000000.500");
  EXPECT_EQ(FormatTimeOfDay(-1.0), "235959.000");
}

TEST(Nmea, TheFieldReaderNamesPositionNameValueAndRule) {
  const Sentence s{"BF", "NVG", {"120000.00", "abc", "", "400"}};
  const FieldReader f(s);
  EXPECT_EQ(f.TimeOfDay(1, "time"), 43200.0);
  auto message = [](auto fn) {
    try {
      fn();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message([&] { f.Number(2, "latitude", -90, 90); }),
            "BFNVG field 2 (latitude) = 'abc': must be a decimal number");
  EXPECT_FALSE(f.OptionalNumber(3, "altitude, m", 0, 100));
  EXPECT_EQ(message([&] { f.Number(4, "heading, deg", 0, 360); }),
            "BFNVG field 4 (heading, deg) = '400': must be in [0, 360]");
  EXPECT_EQ(message([&] { f.Text(5); }), "BFNVG: 4 fields: must have at least 5");
  EXPECT_EQ(message([&] { f.Integer(2, "quality", 0, 9); }), "BFNVG field 2 (quality) = 'abc': must be an integer");
  const Sentence odd{"BF", "NVG", {"inf", "1e", "0x10", "-", "1e3"}};
  const FieldReader g(odd);
  EXPECT_NE(message([&] { g.Number(1, "x", -1e9, 1e9); }), "accepted");
  EXPECT_NE(message([&] { g.Number(2, "x", -1e9, 1e9); }), "accepted");
  EXPECT_NE(message([&] { g.Number(3, "x", -1e9, 1e9); }), "accepted");
  EXPECT_NE(message([&] { g.Integer(4, "x", -9, 9); }), "accepted");
  EXPECT_EQ(g.Number(5, "x", -1e9, 1e9), 1000.0);
}

}  // namespace
}  // namespace auvmap::backseat
