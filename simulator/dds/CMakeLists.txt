auvmap_library(auvmap_simulator_dds SOURCES src/convert.cpp src/sim_port.cpp PUBLIC auvmap::simulator_core auvmap::dds)

if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_simulator_dds_test SOURCES test/convert_test.cpp test/sim_port_test.cpp
    LIBS auvmap::simulator_dds auvmap::io)
endif()
