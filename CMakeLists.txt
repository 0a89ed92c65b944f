cmake_minimum_required(VERSION 3.22)
project(auvmap VERSION 0.1.0 LANGUAGES C CXX)

option(AUVMAP_BUILD_TESTS "Build the unit and cross-process tests" ON)
option(AUVMAP_BUILD_BENCHMARKS "Build the Google Benchmark targets" OFF)
option(AUVMAP_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(AUVMAP_FUZZ "Build only the libFuzzer targets and what they need (clang; the fuzz preset)" OFF)
set(AUVMAP_SANITIZERS "" CACHE STRING "Sanitizers to build with: empty, 'address;undefined' or 'thread'")

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(AuvmapWarnings)
include(AuvmapSanitizers)
include(AuvmapFastddsgen)
include(AuvmapTesting)
include(AuvmapLibrary)
include(AuvmapPure)

# How build steps and tests run a target program on this host, as a shell
# command prefix: through a cross build's emulator (qemu-user), or directly.
string(REPLACE ";" " " AUVMAP_RUN_PREFIX "${CMAKE_CROSSCOMPILING_EMULATOR}")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(netCDF REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Ceres REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)

if(AUVMAP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()
if(AUVMAP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

if(AUVMAP_FUZZ)
  # Coverage for libFuzzer in every library the targets link.
  add_compile_options(-fsanitize=fuzzer-no-link)
  add_subdirectory(idl)
  add_subdirectory(common)
  add_subdirectory(common/dds)
  add_subdirectory(tools)
  add_subdirectory(fuzz)
  return()
endif()

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(common/dds)
add_subdirectory(simulator)
add_subdirectory(agent)
add_subdirectory(fieldserver)
add_subdirectory(tools)
# The cross-process, browser and network tests need the built programs to
# run on this host; a cross build (cmake/toolchains) runs the unit tests
# only, under its emulator.
if(AUVMAP_BUILD_TESTS AND NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(tests)
endif()
# The cores link neither the I/O library nor DDS.
auvmap_check_pure(auvmap_common auvmap_geo auvmap_backseat auvmap_acoustic auvmap_agent_core auvmap_simulator_core auvmap_fieldserver_core)

# Scenarios and vehicle files beside each other, as the processes expect
# (a scenario's vehicles are looked up in <scenario dir>/../vehicles).
include(GNUInstallDirs)
install(DIRECTORY scenarios vehicles deploy DESTINATION ${CMAKE_INSTALL_DATADIR}/auvmap COMPONENT common
        REGEX "deploy/(systemd|etc)" EXCLUDE)
include(AuvmapPackaging)
