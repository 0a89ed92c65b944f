# auvmap_add_test(NAME SOURCES... LIBS...): one GoogleTest executable whose
# tests CTest discovers one by one.
function(auvmap_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gmock GTest::gtest_main auvmap::warnings)
  target_compile_features(${name} PRIVATE cxx_std_17)
  include(GoogleTest)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "AUVMAP_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

# auvmap_add_benchmark(NAME SOURCES... LIBS...): a Google Benchmark executable,
# built only with AUVMAP_BUILD_BENCHMARKS=ON.
function(auvmap_add_benchmark name)
  if(NOT AUVMAP_BUILD_BENCHMARKS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark auvmap::warnings)
  target_compile_features(${name} PRIVATE cxx_std_17)
endfunction()
