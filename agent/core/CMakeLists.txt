auvmap_library(auvmap_agent_core
  SOURCES src/agent_step.cpp src/acoustic_path.cpp src/planner.cpp src/lawnmower.cpp src/nmpc.cpp src/vehicle_link.cpp src/vehicle_driver.cpp src/huxley_link.cpp
  PUBLIC auvmap::common auvmap::geo auvmap::backseat auvmap::acoustic
  PRIVATE Ceres::ceres)
target_compile_options(auvmap_agent_core PRIVATE -ffp-contract=off)

if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_agent_core_test
    SOURCES test/agent_step_test.cpp test/huxley_link_test.cpp test/lawnmower_test.cpp test/nmpc_test.cpp
    LIBS auvmap::agent_core auvmap::io)
endif()

auvmap_add_benchmark(nmpc_benchmark SOURCES test/nmpc_benchmark.cpp LIBS auvmap::agent_core auvmap::io)
