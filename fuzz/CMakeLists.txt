# libFuzzer targets (clang) for every parser of outside input, built by the
# `fuzz` preset with AddressSanitizer and UndefinedBehaviorSanitizer; the
# seed corpus is fuzz/corpus/<target>/. `./auvmap fuzz [SECONDS]` runs each
# one (`./auvmap test` does, for a bounded time each).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "AUVMAP_FUZZ needs clang (the fuzz preset sets it)")
endif()
function(auvmap_fuzzer name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tools/src)
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_compile_features(${name} PRIVATE cxx_std_17)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()
auvmap_fuzzer(scenario_fuzz LIBS auvmap::io)
auvmap_fuzzer(fleet_fuzz LIBS auvmap_tools)
auvmap_fuzzer(netcdf_fuzz LIBS auvmap::io)
auvmap_fuzzer(journal_fuzz LIBS auvmap::io)
auvmap_fuzzer(samples_fuzz LIBS auvmap::dds)
auvmap_fuzzer(backseat_fuzz LIBS auvmap::backseat)
auvmap_fuzzer(acoustic_fuzz LIBS auvmap::acoustic)
