auvmap_library(auvmap_simulator_core
  SOURCES src/true_ocean.cpp src/world.cpp src/command_board.cpp src/frontseat.cpp src/acoustic_channel.cpp
  PUBLIC auvmap::common auvmap::geo auvmap::backseat auvmap::acoustic)
# Bit-identical replays across machines (see common/).
target_compile_options(auvmap_simulator_core PRIVATE -ffp-contract=off)

if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_simulator_core_test
    SOURCES test/true_ocean_test.cpp test/world_test.cpp test/frontseat_test.cpp test/acoustic_channel_test.cpp
    LIBS auvmap::simulator_core auvmap::io)
endif()

auvmap_add_benchmark(world_benchmark SOURCES test/world_benchmark.cpp LIBS auvmap::simulator_core auvmap::io)
