# Header-only foundations of every library.
add_library(auvmap_base INTERFACE)
add_library(auvmap::base ALIAS auvmap_base)
target_include_directories(auvmap_base INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(auvmap_base INTERFACE Eigen3::Eigen yaml-cpp)
target_compile_features(auvmap_base INTERFACE cxx_std_17)
