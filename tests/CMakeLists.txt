# Cross-process tests: several OS processes over DDS on a domain of their own.
add_executable(auvmap-test-commander sim_commander.cpp)
target_link_libraries(auvmap-test-commander PRIVATE auvmap::dds CLI11::CLI11 auvmap::warnings)
target_compile_features(auvmap-test-commander PRIVATE cxx_std_17)

add_executable(auvmap-test-security security_check.cpp)
target_link_libraries(auvmap-test-security PRIVATE auvmap::dds auvmap::warnings)
target_compile_features(auvmap-test-security PRIVATE cxx_std_17)
add_test(NAME security.certs_authenticate_encrypt_and_control_access
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/security_process_test.sh $<TARGET_FILE:auvmap-tool> ${PROJECT_SOURCE_DIR}
          $<TARGET_FILE:auvmap-test-security> $<TARGET_FILE:auvmap-test-cyclone-reader> $<TARGET_FILE:auvmap-sim>
          $<TARGET_FILE:auvmap-test-commander>)
set_tests_properties(security.certs_authenticate_encrypt_and_control_access PROPERTIES TIMEOUT 180)

add_test(NAME security.withdrawn_vehicle_mid_mission_reaches_no_map
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/withdraw_process_test.sh $<TARGET_FILE:auvmap-tool> ${PROJECT_SOURCE_DIR})
set_tests_properties(security.withdrawn_vehicle_mid_mission_reaches_no_map PROPERTIES TIMEOUT 180)

add_test(NAME security.flood_of_bad_measurements_bounded_and_rejected
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/flood_process_test.sh $<TARGET_FILE:auvmap-tool> ${PROJECT_SOURCE_DIR}
          $<TARGET_FILE:auvmap-test-security>)
# A load test: it has both cores to itself (the mission must keep its speed under the flood).
set_tests_properties(security.flood_of_bad_measurements_bounded_and_rejected PROPERTIES TIMEOUT 180 PROCESSORS 2)

add_executable(auvmap-test-weights publish_weights.cpp)
target_link_libraries(auvmap-test-weights PRIVATE auvmap::dds CLI11::CLI11 auvmap::warnings)
target_compile_features(auvmap-test-weights PRIVATE cxx_std_17)
add_executable(auvmap-test-weights-listener weights_listener.cpp)
target_link_libraries(auvmap-test-weights-listener PRIVATE auvmap::dds CLI11::CLI11 nlohmann_json::nlohmann_json auvmap::warnings)
target_compile_features(auvmap-test-weights-listener PRIVATE cxx_std_17)

add_subdirectory(interop)

add_test(NAME sim.lockstep_determinism_timeout_and_bad_commands
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/sim_process_test.sh $<TARGET_FILE:auvmap-sim> $<TARGET_FILE:auvmap-test-commander> ${PROJECT_SOURCE_DIR})
set_tests_properties(sim.lockstep_determinism_timeout_and_bad_commands PROPERTIES TIMEOUT 240)

foreach(planner lawnmower nmpc)
  add_test(NAME agents.three_agents_share_everything_through_a_restart_${planner}
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/agents_process_test.sh $<TARGET_FILE:auvmap-sim> $<TARGET_FILE:auvmap-agent>
            ${PROJECT_SOURCE_DIR} ${planner} $<TARGET_FILE:auvmap-test-weights>)
  set_tests_properties(agents.three_agents_share_everything_through_a_restart_${planner} PROPERTIES TIMEOUT 240)
endforeach()
# The two runs use their own DDS domains.
set_tests_properties(agents.three_agents_share_everything_through_a_restart_nmpc PROPERTIES ENVIRONMENT "AUVMAP_TEST_DOMAIN=94")

add_test(NAME mission.launcher_fieldserver_restart_ctrl_c_and_bad_input
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/mission_process_test.sh $<TARGET_FILE:auvmap-tool> $<TARGET_FILE:auvmap-sim>
          $<TARGET_FILE:auvmap-agent> $<TARGET_FILE:auvmap-fieldserver> ${PROJECT_SOURCE_DIR})
set_tests_properties(mission.launcher_fieldserver_restart_ctrl_c_and_bad_input PROPERTIES TIMEOUT 300)

add_test(NAME interop.cyclone_dds_reads_measurements_and_plans
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/interop_process_test.sh $<TARGET_FILE:auvmap-tool>
          $<TARGET_FILE:auvmap-test-cyclone-reader> ${PROJECT_SOURCE_DIR})
set_tests_properties(interop.cyclone_dds_reads_measurements_and_plans PROPERTIES TIMEOUT 180)

add_test(NAME fleet.netns_hosts_multicast_unicast_and_ssh_dry_run
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/fleet_netns_test.sh $<TARGET_FILE:auvmap-tool> ${PROJECT_SOURCE_DIR})
set_tests_properties(fleet.netns_hosts_multicast_unicast_and_ssh_dry_run PROPERTIES TIMEOUT 400 SKIP_RETURN_CODE 77 RESOURCE_LOCK netns)

add_test(NAME fleet.acoustic_and_ip_hosts
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/fleet_acoustic_test.sh $<TARGET_FILE:auvmap-tool> ${PROJECT_SOURCE_DIR})
set_tests_properties(fleet.acoustic_and_ip_hosts PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 RESOURCE_LOCK netns)

add_test(NAME fleet.loss_and_partition_heal_with_nothing_lost
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/fleet_faults_test.sh $<TARGET_FILE:auvmap-tool> ${PROJECT_SOURCE_DIR})
set_tests_properties(fleet.loss_and_partition_heal_with_nothing_lost PROPERTIES TIMEOUT 400 SKIP_RETURN_CODE 77 RESOURCE_LOCK netns)

add_test(NAME faults.partition_of_an_hour_heals_to_equal_maps
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/fleet_partition_test.sh $<TARGET_FILE:auvmap-tool> ${PROJECT_SOURCE_DIR})
set_tests_properties(faults.partition_of_an_hour_heals_to_equal_maps PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 RESOURCE_LOCK netns)

add_test(NAME fleet.process_faults_kill_restart_pause_and_stop
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/fleet_process_faults_test.sh $<TARGET_FILE:auvmap-tool> ${PROJECT_SOURCE_DIR})
set_tests_properties(fleet.process_faults_kill_restart_pause_and_stop PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 RESOURCE_LOCK netns)

add_test(NAME frontseat.huxley_driver_against_the_emulator_faults_and_setpoint_mode
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/frontseat_process_test.sh $<TARGET_FILE:auvmap-tool> ${PROJECT_SOURCE_DIR})
set_tests_properties(frontseat.huxley_driver_against_the_emulator_faults_and_setpoint_mode PROPERTIES TIMEOUT 900 PROCESSORS 2)

add_test(NAME faults.test_transport_loss_loses_nothing
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/loss_process_test.sh $<TARGET_FILE:auvmap-tool> ${PROJECT_SOURCE_DIR})
set_tests_properties(faults.test_transport_loss_loses_nothing PROPERTIES TIMEOUT 300)

add_test(NAME faults.stopped_vehicle_area_taken_over_by_both_planners
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/takeover_process_test.sh $<TARGET_FILE:auvmap-tool> ${PROJECT_SOURCE_DIR})
set_tests_properties(faults.stopped_vehicle_area_taken_over_by_both_planners PROPERTIES TIMEOUT 300)

add_test(NAME faults.comms_model_range_budget_and_relay
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/comms_process_test.sh $<TARGET_FILE:auvmap-tool> ${PROJECT_SOURCE_DIR})
# Its relay check counts the repair rounds that cross each window of
# contact, and DDS's delivery takes wall time: it has both cores to itself.
set_tests_properties(faults.comms_model_range_budget_and_relay PROPERTIES TIMEOUT 300 PROCESSORS 2)

add_test(NAME faults.comms_layer_keeps_the_fleet_in_touch_with_the_shore
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/keep_in_touch_test.sh $<TARGET_FILE:auvmap-tool> ${PROJECT_SOURCE_DIR})
# Out of lockstep (the comms model's gates), so both cores to itself.
set_tests_properties(faults.comms_layer_keeps_the_fleet_in_touch_with_the_shore PROPERTIES TIMEOUT 300 PROCESSORS 2)

add_test(NAME mission.lockstep_outcome_depends_on_the_seed_alone
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/reproducible_test.sh $<TARGET_FILE:auvmap-tool> ${PROJECT_SOURCE_DIR})
# Its busy loops take both cores.
set_tests_properties(mission.lockstep_outcome_depends_on_the_seed_alone PROPERTIES TIMEOUT 300 PROCESSORS 2)

add_test(NAME mission.replay_reproduces_the_recorded_map
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/replay_test.sh $<TARGET_FILE:auvmap-tool> ${PROJECT_SOURCE_DIR})
set_tests_properties(mission.replay_reproduces_the_recorded_map PROPERTIES TIMEOUT 300)

# Truth and forecast from files shaped as CMEMS, HYCOM and ROMS write them.
add_test(NAME mission.ocean_model_files_truth_and_forecast
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/ocean_model_test.sh $<TARGET_FILE:auvmap-tool> ${PROJECT_SOURCE_DIR})
set_tests_properties(mission.ocean_model_files_truth_and_forecast PROPERTIES TIMEOUT 300)

add_test(NAME faults.acoustic_path_at_600_bit_s_and_a_surfacing
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/acoustic_process_test.sh $<TARGET_FILE:auvmap-tool> ${PROJECT_SOURCE_DIR})
set_tests_properties(faults.acoustic_path_at_600_bit_s_and_a_surfacing PROPERTIES TIMEOUT 450 PROCESSORS 2)

# The vortex mission in one process, to compare planners (./auvmap bench mission).
if(AUVMAP_BUILD_BENCHMARKS)
  add_executable(mission_benchmark mission_benchmark.cpp)
  target_link_libraries(mission_benchmark PRIVATE auvmap::agent_core auvmap::simulator_core auvmap::fieldserver_core auvmap::io
                        auvmap::warnings)
  target_compile_features(mission_benchmark PRIVATE cxx_std_17)
endif()

add_test(NAME web.live_view_in_chromium_draws_and_steers_the_agents
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/web_view_test.sh $<TARGET_FILE:auvmap-tool> ${PROJECT_SOURCE_DIR}
          $<TARGET_FILE:auvmap-test-weights-listener> ${CMAKE_BINARY_DIR}/web-tests)
set_tests_properties(web.live_view_in_chromium_draws_and_steers_the_agents PROPERTIES TIMEOUT 400)

add_test(NAME package.debs_pass_lintian_install_and_run_a_mission
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(package.debs_pass_lintian_install_and_run_a_mission PROPERTIES TIMEOUT 400)

add_test(NAME fleet.discovery_server_profile_meets_only_through_the_server
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/discovery_server_test.sh $<TARGET_FILE:auvmap-tool> ${PROJECT_SOURCE_DIR})
set_tests_properties(fleet.discovery_server_profile_meets_only_through_the_server PROPERTIES TIMEOUT 300)

# Every ./auvmap command the README and docs show exists and answers --help.
add_test(NAME docs.every_documented_command_answers_help
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/docs_commands_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(docs.every_documented_command_answers_help PROPERTIES TIMEOUT 120)
