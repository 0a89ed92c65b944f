# auvmap-tool: the launcher's native half (the ./auvmap script calls it).
add_library(auvmap_tools STATIC src/field_demo.cpp src/sim_vehicle.cpp src/mission_plan.cpp src/supervisor.cpp
            src/launch.cpp src/compare.cpp src/fleet.cpp src/certs.cpp)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
target_link_libraries(auvmap_tools PUBLIC auvmap::io yaml-cpp nlohmann_json::nlohmann_json spdlog::spdlog
                      PRIVATE PkgConfig::HTTPLIB auvmap::warnings)
target_compile_features(auvmap_tools PUBLIC cxx_std_17)
if(AUVMAP_FUZZ)
  return()  # the fuzz build needs only the library
endif()
# `replay` rebuilds maps as the field server does: its core and archive.
add_library(auvmap_tools_replay STATIC src/replay.cpp)
target_link_libraries(auvmap_tools_replay PUBLIC auvmap_tools auvmap::fieldserver_core auvmap::fieldserver_store auvmap::simulator_core
                      PRIVATE auvmap::warnings)
add_executable(auvmap-tool src/main.cpp)
target_link_libraries(auvmap-tool PRIVATE auvmap_tools auvmap_tools_replay CLI11::CLI11 auvmap::warnings)
install(TARGETS auvmap-tool RUNTIME DESTINATION bin COMPONENT shore)
# `auvmap` on an installed system: the tool under the name the docs use.
file(CREATE_LINK auvmap-tool ${CMAKE_CURRENT_BINARY_DIR}/auvmap SYMBOLIC)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/auvmap DESTINATION bin COMPONENT shore)

if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_tools_test SOURCES test/mission_plan_test.cpp test/fleet_file_test.cpp LIBS auvmap_tools)
  target_include_directories(auvmap_tools_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  string(STRIP "${AUVMAP_RUN_PREFIX} $<TARGET_FILE:auvmap-tool>" tool)
  add_test(NAME tool.flow_csv_has_the_grid
    COMMAND sh -c "${tool} flow ${PROJECT_SOURCE_DIR}/scenarios/vortex.yaml --out flow.csv && head -1 flow.csv | grep -qx 'x,y,z,u,v,w' && test $(wc -l < flow.csv) -eq 3201")
  add_test(NAME tool.bad_scenario_exits_2
    COMMAND sh -c "printf 'grid: {cells: [4, 4, 0]}\\n' > bad-scenario.yaml; ${tool} flow bad-scenario.yaml --out bad-scenario.csv 2> bad-scenario.err; rc=$?; grep -q 'grid.cells\\[2\\] (down) = 0: must be in \\[1, 4096\\]' bad-scenario.err && test $rc -eq 2")
  add_test(NAME tool.field_demo_runs
    COMMAND auvmap-tool demo --scenario ${PROJECT_SOURCE_DIR}/scenarios/vortex.yaml --duration 120)
  add_test(NAME tool.sim_vehicle_writes_the_trajectory
    COMMAND sh -c "printf 't,rudder_rad,stern_rad,rpm\\n0,0,0,1525\\n30,0.1,-0.05,1525\\n60,0,0,0\\n' > in.csv && ${tool} sim vehicle --vehicles-dir ${PROJECT_SOURCE_DIR}/vehicles --inputs in.csv --dt 0.02 --sample 0.1 --z0 10 --out out.csv && head -1 out.csv | grep -qx 't,x,y,z,phi,theta,psi,u,v,w,p,q,r' && test $(wc -l < out.csv) -eq 602 && sed -n 2p out.csv | grep -q '^0,0,0,10,'")
  add_test(NAME tool.sim_vehicle_bad_input_exits_2
    COMMAND sh -c "printf 't,rudder_rad,stern_rad,rpm\\n0,0,x,1525\\n' > bad.csv; ${tool} sim vehicle --vehicles-dir ${PROJECT_SOURCE_DIR}/vehicles --inputs bad.csv --out o.csv 2> bad-inputs.err; rc=$?; grep -q \"bad.csv:2: stern_rad = 'x': must be a finite number\" bad-inputs.err && test $rc -eq 2")
  set_tests_properties(tool.field_demo_runs PROPERTIES PASS_REGULAR_EXPRESSION "final RMSE")
endif()

# The plotting script, for `auvmap-tool run` from an install.
install(PROGRAMS plot/auvmap_plot.py DESTINATION share/auvmap COMPONENT shore)
target_compile_definitions(auvmap-tool PRIVATE AUVMAP_VERSION="${PROJECT_VERSION}")
