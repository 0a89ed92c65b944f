add_executable(auvmap-agent main.cpp)
target_link_libraries(auvmap-agent PRIVATE auvmap::agent_core auvmap::dds auvmap::journal CLI11::CLI11 spdlog::spdlog auvmap::warnings)
target_compile_features(auvmap-agent PRIVATE cxx_std_17)
install(TARGETS auvmap-agent RUNTIME DESTINATION bin COMPONENT agent)
