auvmap_library(auvmap_fieldserver_core SOURCES src/metrics.cpp PUBLIC auvmap::common)

if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_fieldserver_core_test SOURCES test/metrics_test.cpp LIBS auvmap::fieldserver_core)
endif()
