add_executable(auvmap-sim main.cpp)
target_link_libraries(auvmap-sim PRIVATE auvmap::simulator_dds CLI11::CLI11 spdlog::spdlog auvmap::warnings)
target_compile_features(auvmap-sim PRIVATE cxx_std_17)
install(TARGETS auvmap-sim RUNTIME DESTINATION bin COMPONENT sim)
