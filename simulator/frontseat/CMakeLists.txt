auvmap_library(auvmap_simulator_frontseat SOURCES src/frontseat_host.cpp
  PUBLIC auvmap::simulator_core auvmap::io PRIVATE spdlog::spdlog)

if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_simulator_frontseat_test SOURCES test/frontseat_host_test.cpp
    LIBS auvmap::simulator_frontseat auvmap::io)
endif()
