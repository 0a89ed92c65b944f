// CTD lines in the SBE 49's converted format: good ones read field by
// field as configured, every bad one named and never a reading.
#include "auvmap/backseat/ctd_line.hpp"

#include <gtest/gtest.h>

#include "auvmap/common/demand.hpp"

namespace auvmap::backseat {
namespace {

TEST(CtdLine, TheDefaultFormatIsTemperatureConductivityPressure) {
  const auto r = ParseCtdLine("  23.7658,  0.00019,    0.062\r\n", CtdFormat{});
  ASSERT_TRUE(r.value) << r.error;
  EXPECT_EQ(r.value->temperature_c, 23.7658);
  EXPECT_EQ(r.value->conductivity_s_m, 0.00019);
  EXPECT_EQ(r.value->pressure_dbar, 0.062);
  EXPECT_FALSE(r.value->salinity_psu);
  EXPECT_EQ(r.value->Get(CtdField::kTemperature), 23.7658);
}

TEST(CtdLine, AConfiguredFormatWithSalinityAndSoundVelocity) {
  CtdFormat f;
  f.fields = {CtdField::kTemperature, CtdField::kConductivity, CtdField::kPressure, CtdField::kSalinity,
              CtdField::kSoundVelocity};
  const auto r = ParseCtdLine("12.3456, 4.12345, 102.345, 35.1234, 1497.123", f);
  ASSERT_TRUE(r.value) << r.error;
  EXPECT_EQ(r.value->salinity_psu, 35.1234);
  EXPECT_EQ(r.value->sound_velocity_m_s, 1497.123);
}

TEST(CtdLine, BlankLinesAndThePromptAreNeither) {
  EXPECT_TRUE(ParseCtdLine("\r\n", CtdFormat{}).blank);
  EXPECT_TRUE(ParseCtdLine("S>", CtdFormat{}).blank);
  EXPECT_FALSE(ParseCtdLine("S>", CtdFormat{}).value);
}

TEST(CtdLine, EveryBadLineIsNamed) {
  const CtdFormat f;
  EXPECT_EQ(ParseCtdLine("23.7658, 0.00019", f).error, "ctd line '23.7658, 0.00019': 2 fields: the format has 3");
  EXPECT_EQ(ParseCtdLine("23.76x8, 0.00019, 0.062", f).error,
            "ctd line '23.76x8, 0.00019, 0.062': field 1 (temperature, deg C) = '23.76x8': must be a decimal number");
  EXPECT_EQ(ParseCtdLine("99.0, 0.00019, 0.062", f).error,
            "ctd line '99.0, 0.00019, 0.062': field 1 (temperature, deg C) = '99.0': must be in [-5, 35]");
  EXPECT_EQ(ParseCtdLine("12.0, 4.1, nan", f).error,
            "ctd line '12.0, 4.1, nan': field 3 (pressure, dbar) = 'nan': must be a decimal number");
  EXPECT_NE(ParseCtdLine("12.0, , 3.0", f).error.find("field 2 (conductivity, S/m) = ''"), std::string::npos);
  EXPECT_NE(ParseCtdLine("12.0, 1e1, 3.0", f).error.find("must be a decimal number"), std::string::npos);
}

TEST(CtdLine, TheFormatsRules) {
  CtdFormat f;
  f.fields.clear();
  try {
    f.ValidateOrThrow();
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "ctd.fields: must name at least one field");
  }
  f.fields = {CtdField::kTemperature, CtdField::kTemperature};
  try {
    f.ValidateOrThrow();
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "ctd.fields[1] = temperature: given twice");
  }
  EXPECT_EQ(ParseCtdField("pressure", "x"), CtdField::kPressure);
  try {
    ParseCtdField("oxygen", "ctd.fields[0]");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "ctd.fields[0] = oxygen: must be temperature, conductivity, pressure, salinity or sound_velocity");
  }
}

}  // namespace
}  // namespace auvmap::backseat
