# auvmap_common: the pure core every process shares (no DDS inside).
add_library(auvmap_common
  src/grid3.cpp
  src/position_mass.cpp
  src/field_map.cpp
  src/transport_wide.cpp
  src/face_velocities.cpp
  src/flow_field.cpp
  src/lid_driven_cavity.cpp
  src/channel_flow.cpp
  src/netcdf_flow.cpp
  src/scenario.cpp
  src/vehicle_model.cpp
  src/navigation.cpp
  src/sensor.cpp
  src/measurement_log.cpp
  src/map_history.cpp
  src/knowledge.cpp
  src/anti_entropy.cpp
  src/mission_weights.cpp
  src/comms.cpp
  src/http_options.cpp
  src/atomic_file.cpp
  src/flow_stepper.cpp
)
add_library(auvmap::common ALIAS auvmap_common)
target_include_directories(auvmap_common PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(auvmap_common PUBLIC Eigen3::Eigen yaml-cpp PRIVATE netCDF::netcdf auvmap::warnings)
target_compile_features(auvmap_common PUBLIC cxx_std_17)
# Bit-identical results across machines: no fused multiply-add contraction.
# -fno-trapping-math changes no value; it lets the vectoriser evaluate both
# sides of a select (nothing here reads the floating-point exception flags).
target_compile_options(auvmap_common PRIVATE -ffp-contract=off -fno-trapping-math)

# The durable measurement journal (SQLite); kept out of the pure core.
add_library(auvmap_journal src/journal.cpp)
add_library(auvmap::journal ALIAS auvmap_journal)
target_link_libraries(auvmap_journal PUBLIC auvmap::common PRIVATE SQLite::SQLite3 auvmap::warnings)
target_compile_features(auvmap_journal PUBLIC cxx_std_17)

# Ed25519 signatures of measurements (OpenSSL); kept out of the pure core.
find_package(OpenSSL REQUIRED)
add_library(auvmap_signing src/signing.cpp)
add_library(auvmap::signing ALIAS auvmap_signing)
target_link_libraries(auvmap_signing PUBLIC auvmap::common PRIVATE OpenSSL::Crypto auvmap::warnings)
target_compile_features(auvmap_signing PUBLIC cxx_std_17)

if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_signing_test SOURCES test/signing_test.cpp LIBS auvmap::signing)
  auvmap_add_test(auvmap_journal_test SOURCES test/journal_test.cpp LIBS auvmap::journal)
  auvmap_add_test(auvmap_common_test
    SOURCES
      test/grid3_test.cpp
      test/position_mass_test.cpp
      test/field_map_test.cpp
      test/advection_test.cpp
      test/transport_kernels_test.cpp
      test/flow_test.cpp
      test/knowledge_transport_test.cpp
      test/scenario_test.cpp
      test/vehicle_model_test.cpp
      test/navigation_test.cpp
      test/map_history_test.cpp
      test/knowledge_test.cpp
      test/comms_test.cpp
      test/atomic_file_test.cpp
    LIBS auvmap::common)
endif()

auvmap_add_benchmark(field_map_benchmark SOURCES test/field_map_benchmark.cpp LIBS auvmap::common)
