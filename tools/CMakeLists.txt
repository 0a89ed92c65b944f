# auvmap-tool: the launcher's native half (the ./auvmap script calls it).
add_executable(auvmap-tool src/main.cpp src/field_demo.cpp)
target_link_libraries(auvmap-tool PRIVATE auvmap::common CLI11::CLI11 spdlog::spdlog auvmap::warnings)
target_compile_features(auvmap-tool PRIVATE cxx_std_17)
install(TARGETS auvmap-tool RUNTIME DESTINATION bin)

if(AUVMAP_BUILD_TESTS)
  add_test(NAME tool.flow_csv_has_the_grid
    COMMAND sh -c "$<TARGET_FILE:auvmap-tool> flow ${PROJECT_SOURCE_DIR}/scenarios/vortex.yaml --out flow.csv && head -1 flow.csv | grep -qx 'x,y,z,u,v,w' && test $(wc -l < flow.csv) -eq 3201")
  add_test(NAME tool.bad_scenario_exits_2
    COMMAND sh -c "printf 'grid: {cells: [4, 4, 0]}\\n' > bad.yaml; $<TARGET_FILE:auvmap-tool> flow bad.yaml --out x.csv 2> err.txt; rc=$?; grep -q 'grid.cells\\[2\\] (down) = 0: must be in \\[1, 4096\\]' err.txt && test $rc -eq 2")
  add_test(NAME tool.field_demo_runs
    COMMAND $<TARGET_FILE:auvmap-tool> demo --scenario ${PROJECT_SOURCE_DIR}/scenarios/vortex.yaml --duration 120)
  set_tests_properties(tool.field_demo_runs PROPERTIES PASS_REGULAR_EXPRESSION "final RMSE")
endif()
