auvmap_library(auvmap_fieldserver_core SOURCES src/metrics.cpp src/field_server_core.cpp
  PUBLIC auvmap::common auvmap::acoustic nlohmann_json::nlohmann_json)

if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_fieldserver_core_test SOURCES test/metrics_test.cpp test/field_server_core_test.cpp LIBS auvmap::fieldserver_core auvmap::io)
endif()
