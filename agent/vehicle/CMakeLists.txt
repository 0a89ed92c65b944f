# The drivers of real vehicles: huxley (TCP) and the payload's gpsd GNSS
# (libgps).
find_library(GPS_LIBRARY gps REQUIRED)
auvmap_library(auvmap_agent_vehicle SOURCES src/huxley_vehicle.cpp src/gpsd_source.cpp src/serial_ctd.cpp
  PUBLIC auvmap::agent_core auvmap::io PRIVATE ${GPS_LIBRARY})

if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_agent_vehicle_test SOURCES test/huxley_vehicle_test.cpp test/gpsd_source_test.cpp test/serial_ctd_test.cpp
    LIBS auvmap::agent_vehicle auvmap::io)
endif()
