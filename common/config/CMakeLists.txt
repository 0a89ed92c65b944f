auvmap_library(auvmap_config SOURCES src/scenario.cpp src/mission_weights.cpp src/withdrawals.cpp
  PUBLIC auvmap::field auvmap::vehicle auvmap::geo)
auvmap_pure_numerics(auvmap_config)
if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_config_test SOURCES test/scenario_test.cpp LIBS auvmap::config auvmap::io)
endif()
