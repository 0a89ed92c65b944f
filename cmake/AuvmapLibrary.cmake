# auvmap_library(NAME SOURCES... [PUBLIC libs...] [PRIVATE libs...]): a
# library target with the alias auvmap::<NAME without its auvmap_ prefix>,
# its include/ folder as the public headers, C++17 and the warnings target.
function(auvmap_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(${name} ${ARG_SOURCES})
  string(REGEX REPLACE "^auvmap_" "" short ${name})
  add_library(auvmap::${short} ALIAS ${name})
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE} auvmap::warnings)
  target_compile_features(${name} PUBLIC cxx_std_17)
endfunction()
