auvmap_library(auvmap_agent_dds SOURCES src/agent_port.cpp src/sim_vehicle.cpp src/sim_modem.cpp PUBLIC auvmap::agent_core auvmap::dds)

if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_agent_dds_test SOURCES test/agent_port_test.cpp LIBS auvmap::agent_dds)
endif()
