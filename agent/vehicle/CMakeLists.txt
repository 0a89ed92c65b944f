auvmap_library(auvmap_agent_vehicle SOURCES src/huxley_vehicle.cpp PUBLIC auvmap::agent_core auvmap::io)

if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_agent_vehicle_test SOURCES test/huxley_vehicle_test.cpp
    LIBS auvmap::agent_vehicle auvmap::io)
endif()
