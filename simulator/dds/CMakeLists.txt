add_library(auvmap_simulator_dds src/convert.cpp)
add_library(auvmap::simulator_dds ALIAS auvmap_simulator_dds)
target_include_directories(auvmap_simulator_dds PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(auvmap_simulator_dds PUBLIC auvmap::simulator_core auvmap::dds PRIVATE auvmap::warnings)
target_compile_features(auvmap_simulator_dds PUBLIC cxx_std_17)

if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_simulator_dds_test SOURCES test/convert_test.cpp LIBS auvmap::simulator_dds)
endif()
