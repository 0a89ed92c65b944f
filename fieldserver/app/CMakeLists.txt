add_executable(auvmap-fieldserver main.cpp)
target_link_libraries(auvmap-fieldserver PRIVATE auvmap::fieldserver_web auvmap::fieldserver_store auvmap::fieldserver_dds auvmap::io
  nlohmann_json::nlohmann_json CLI11::CLI11 spdlog::spdlog auvmap::warnings)
target_compile_features(auvmap-fieldserver PRIVATE cxx_std_17)
install(TARGETS auvmap-fieldserver RUNTIME DESTINATION bin COMPONENT shore)
target_compile_definitions(auvmap-fieldserver PRIVATE AUVMAP_VERSION="${PROJECT_VERSION}")
