add_library(auvmap_agent_dds src/convert.cpp)
add_library(auvmap::agent_dds ALIAS auvmap_agent_dds)
target_include_directories(auvmap_agent_dds PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(auvmap_agent_dds PUBLIC auvmap::agent_core auvmap::dds PRIVATE auvmap::warnings)
target_compile_features(auvmap_agent_dds PUBLIC cxx_std_17)

if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_agent_dds_test SOURCES test/convert_test.cpp LIBS auvmap::agent_dds)
endif()
