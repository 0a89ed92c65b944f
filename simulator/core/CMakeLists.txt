add_library(auvmap_simulator_core
  src/true_ocean.cpp
  src/world.cpp
  src/command_board.cpp
)
add_library(auvmap::simulator_core ALIAS auvmap_simulator_core)
target_include_directories(auvmap_simulator_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(auvmap_simulator_core PUBLIC auvmap::common PRIVATE auvmap::warnings)
target_compile_features(auvmap_simulator_core PUBLIC cxx_std_17)
# Bit-identical replays across machines (see common/).
target_compile_options(auvmap_simulator_core PRIVATE -ffp-contract=off)

if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_simulator_core_test
    SOURCES test/true_ocean_test.cpp test/world_test.cpp
    LIBS auvmap::simulator_core)
endif()

auvmap_add_benchmark(world_benchmark SOURCES test/world_benchmark.cpp LIBS auvmap::simulator_core)
