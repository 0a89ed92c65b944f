auvmap_library(auvmap_field SOURCES src/field_map.cpp src/transport_wide.cpp src/flow_stepper.cpp PUBLIC auvmap::flow)
auvmap_pure_numerics(auvmap_field)
if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_field_test
    SOURCES test/field_map_test.cpp test/advection_test.cpp test/transport_kernels_test.cpp
    LIBS auvmap::field auvmap::io)
endif()
auvmap_add_benchmark(field_map_benchmark SOURCES test/field_map_benchmark.cpp LIBS auvmap::field auvmap::io)
