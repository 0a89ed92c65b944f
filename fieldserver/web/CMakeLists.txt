# The live web view: the view model (pure), the HTTP server (cpp-httplib,
# Debian's libcpp-httplib) and the page, embedded into the library at build
# time so the binary serves it without files beside it.
set(web_static ${CMAKE_CURRENT_SOURCE_DIR}/static/index.html ${CMAKE_CURRENT_SOURCE_DIR}/static/view.js)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp "-DNAMES=kIndexHtml\;kViewJs"
          "-DFILES=${CMAKE_CURRENT_SOURCE_DIR}/static/index.html\;${CMAKE_CURRENT_SOURCE_DIR}/static/view.js"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${web_static} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "Embedding the live view's page")

find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
auvmap_library(auvmap_fieldserver_web
  SOURCES src/view_model.cpp src/live_view.cpp src/live_feed.cpp ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
  PUBLIC auvmap::fieldserver_store auvmap::io nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::HTTPLIB Threads::Threads)

if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_fieldserver_web_test SOURCES test/view_model_test.cpp test/live_view_test.cpp
    LIBS auvmap::fieldserver_web PkgConfig::HTTPLIB)
  # `./auvmap bench security`: what HTTPS costs the live view.
  add_executable(live_view_bench test/live_view_bench.cpp)
  target_link_libraries(live_view_bench PRIVATE auvmap::fieldserver_web PkgConfig::HTTPLIB auvmap::warnings)
endif()
