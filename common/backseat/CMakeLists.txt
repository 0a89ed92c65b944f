# The backseat interfaces' wire formats, pure: NMEA 0183 framing, the
# sentences of Bluefin's payload interface (Huxley) with their units, and a
# CTD's ASCII lines. The drivers (agent/vehicle) and the frontseat emulator
# (simulator) speak them.
auvmap_library(auvmap_backseat SOURCES src/nmea.cpp src/huxley.cpp src/ctd_line.cpp PUBLIC auvmap::base)
if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_backseat_test SOURCES test/nmea_test.cpp test/huxley_test.cpp test/ctd_line_test.cpp
    LIBS auvmap::backseat)
endif()
