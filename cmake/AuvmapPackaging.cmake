# Debian packages with CPack, one per role (cpack -G DEB in the build tree;
# `./auvmap package` does it and checks them):
# - auvmap-common (all architectures): scenarios, vehicle files, DDS
#   profiles, the example settings, the system user (sysusers.d);
# - auvmap-agent: the agent for a vehicle computer, auvmap-agent@.service;
# - auvmap-shore: the field server and the tools (auvmap), its service;
# - auvmap-sim: the simulator, its service.
# Dependencies on Debian's runtime libraries come from dpkg-shlibdeps.
set(pkg_dir ${CMAKE_CURRENT_LIST_DIR}/packaging)
set(unit_dir lib/systemd/system)

# Per package: its copyright, its changelog (gzip -9n, as Debian policy asks).
find_program(GZIP_EXECUTABLE gzip REQUIRED)
set(changelog_gz ${CMAKE_BINARY_DIR}/packaging/changelog.gz)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/packaging)
execute_process(COMMAND ${GZIP_EXECUTABLE} -9nc ${pkg_dir}/changelog OUTPUT_FILE ${changelog_gz} COMMAND_ERROR_IS_FATAL ANY)
foreach(component common agent shore sim)
  install(FILES ${pkg_dir}/copyright ${changelog_gz} DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/auvmap-${component}
          COMPONENT ${component})
endforeach()
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/auvmap-common COMPONENT common)
install(FILES ${PROJECT_SOURCE_DIR}/deploy/etc/auvmap.env DESTINATION ${CMAKE_INSTALL_DATADIR}/auvmap/examples COMPONENT common)
install(FILES ${PROJECT_SOURCE_DIR}/deploy/systemd/auvmap.sysusers DESTINATION lib/sysusers.d RENAME auvmap.conf
        COMPONENT common)
install(FILES ${PROJECT_SOURCE_DIR}/deploy/systemd/auvmap-agent@.service DESTINATION ${unit_dir} COMPONENT agent)
install(FILES ${PROJECT_SOURCE_DIR}/deploy/systemd/auvmap-fieldserver.service DESTINATION ${unit_dir} COMPONENT shore)
install(FILES ${PROJECT_SOURCE_DIR}/deploy/systemd/auvmap-sim.service DESTINATION ${unit_dir} COMPONENT sim)

# Manual pages from each binary's --help and --version (help2man), built
# with the binaries. help2man runs each binary; a cross build runs it
# through its emulator (qemu-user), by a wrapper script under the binary's
# name.
find_program(HELP2MAN_EXECUTABLE help2man)
if(CMAKE_CROSSCOMPILING AND NOT CMAKE_CROSSCOMPILING_EMULATOR)
  message(STATUS "cross-compiling without an emulator: no manual pages")
elseif(HELP2MAN_EXECUTABLE)
  set(man_dir ${CMAKE_BINARY_DIR}/man)
  file(MAKE_DIRECTORY ${man_dir})
  set(man_pages)
  foreach(entry
      "auvmap-agent|agent|one vehicle's mapping agent: map, NMPC planner, gossip over DDS"
      "auvmap-fieldserver|shore|the fleet's store, global map, metrics and live web view"
      "auvmap-sim|sim|the simulated ocean and vehicles over DDS"
      "auvmap-tool|shore|missions, fleets, certificates and the tools around them")
    string(REPLACE "|" ";" parts "${entry}")
    list(GET parts 0 bin)
    list(GET parts 1 component)
    list(GET parts 2 what)
    set(run $<TARGET_FILE:${bin}>)
    if(CMAKE_CROSSCOMPILING)
      set(run ${CMAKE_BINARY_DIR}/emulated/${bin})
      file(GENERATE OUTPUT ${run} CONTENT "#!/bin/sh\nexec ${AUVMAP_RUN_PREFIX} $<TARGET_FILE:${bin}> \"$@\"\n"
           FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
    endif()
    add_custom_command(
      OUTPUT ${man_dir}/${bin}.1.gz
      COMMAND ${HELP2MAN_EXECUTABLE} --no-info --no-discard-stderr --name=${what} --output=${man_dir}/${bin}.1 ${run}
      COMMAND ${GZIP_EXECUTABLE} -9nf ${man_dir}/${bin}.1
      DEPENDS ${bin}
      COMMENT "Manual page of ${bin}"
      VERBATIM)
    list(APPEND man_pages ${man_dir}/${bin}.1.gz)
    install(FILES ${man_dir}/${bin}.1.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT ${component})
  endforeach()
  # `auvmap` is auvmap-tool under the name the docs use: the same page.
  file(CREATE_LINK auvmap-tool.1.gz ${man_dir}/auvmap.1.gz SYMBOLIC)
  install(FILES ${man_dir}/auvmap.1.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT shore)
  add_custom_target(auvmap_man_pages ALL DEPENDS ${man_pages})
else()
  message(WARNING "help2man not found: the packages will have no manual pages")
endif()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME auvmap)
set(CPACK_PACKAGE_VENDOR "the auvmap authors")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "fleets of AUVs mapping a flow-dependent ocean variable together")
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL common agent shore sim)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "auvmap maintainers <maintainers@auvmap.invalid>")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_ENABLE_COMPONENT_DEPENDS ON)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_COMPRESSION_TYPE xz)

set(CPACK_DEBIAN_COMMON_PACKAGE_NAME auvmap-common)
set(CPACK_DEBIAN_COMMON_PACKAGE_ARCHITECTURE all)
set(CPACK_DEBIAN_COMMON_PACKAGE_SHLIBDEPS OFF)
set(CPACK_DEBIAN_COMMON_PACKAGE_DEPENDS "systemd | systemd-standalone-sysusers")
set(CPACK_DEBIAN_COMMON_PACKAGE_CONTROL_EXTRA ${pkg_dir}/common/postinst)
set(CPACK_DEBIAN_COMMON_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_COMPONENT_COMMON_DESCRIPTION "auvmap: scenarios, vehicle files, DDS profiles and the service user
 The data every auvmap package shares: the shipped scenarios, the vehicle
 model files, the Fast DDS profiles (multicast, unicast initial peers,
 discovery server), example settings for the services, and the auvmap
 system user they run as.")

set(CPACK_DEBIAN_AGENT_PACKAGE_NAME auvmap-agent)
set(CPACK_COMPONENT_AGENT_DEPENDS common)
set(CPACK_COMPONENT_AGENT_DESCRIPTION "auvmap: the mapping agent for a vehicle computer
 One vehicle's agent: its own copy of the map (a grid Kalman filter carried
 with the flow), its NMPC planner (Ceres) or lawnmower, gossip of
 measurements and plans over DDS, its journal, and the systemd unit
 auvmap-agent@.service (the instance is the vehicle id).")

set(CPACK_DEBIAN_SHORE_PACKAGE_NAME auvmap-shore)
set(CPACK_COMPONENT_SHORE_DEPENDS common)
set(CPACK_DEBIAN_SHORE_PACKAGE_DEPENDS "openssl, python3")
set(CPACK_DEBIAN_SHORE_PACKAGE_RECOMMENDS "python3-matplotlib, python3-netcdf4")
set(CPACK_COMPONENT_SHORE_DESCRIPTION "auvmap: the field server and the tools for shore
 The field server keeps the fleet's durable record (SQLite), the global
 map, the metrics and the live web view with the operator's controls; the
 auvmap tool launches missions and fleets and makes the certificates of a
 secure fleet.")

set(CPACK_DEBIAN_SIM_PACKAGE_NAME auvmap-sim)
set(CPACK_COMPONENT_SIM_DEPENDS common)
set(CPACK_COMPONENT_SIM_DESCRIPTION "auvmap: the simulator of the ocean and the vehicles
 The ocean (a flow-dependent variable carried by the flow) and every
 vehicle's 6-DOF physics, navigation and sensors over DDS, lockstep or in
 real time, for trials on the bench.")

include(CPack)
