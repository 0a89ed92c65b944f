add_executable(auvmap-agent main.cpp vehicle_options.cpp)
target_link_libraries(auvmap-agent PRIVATE auvmap::agent_dds auvmap::agent_vehicle auvmap::io CLI11::CLI11 spdlog::spdlog
  auvmap::warnings)
target_compile_features(auvmap-agent PRIVATE cxx_std_17)
install(TARGETS auvmap-agent RUNTIME DESTINATION bin COMPONENT agent)
target_compile_definitions(auvmap-agent PRIVATE AUVMAP_VERSION="${PROJECT_VERSION}")
