# auvmap_idl_library(TARGET IDLS...)
#
# Runs fastddsgen on every IDL file at build time, writing the generated C++
# into the build tree only, and compiles all of it once into one library
# TARGET (alias auvmap::TARGET). Consumers include "<Name>PubSubTypes.h".
find_program(AUVMAP_FASTDDSGEN fastddsgen REQUIRED)

function(auvmap_idl_library target)
  set(out_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
  file(MAKE_DIRECTORY ${out_dir})
  set(sources "")
  foreach(idl IN LISTS ARGN)
    get_filename_component(abs ${idl} ABSOLUTE)
    get_filename_component(stem ${idl} NAME_WE)
    set(gen
      ${out_dir}/${stem}.cxx ${out_dir}/${stem}.h
      ${out_dir}/${stem}PubSubTypes.cxx ${out_dir}/${stem}PubSubTypes.h)
    add_custom_command(
      OUTPUT ${gen}
      COMMAND ${AUVMAP_FASTDDSGEN} -replace -cs -d ${out_dir} -I ${CMAKE_CURRENT_SOURCE_DIR} ${abs}
      DEPENDS ${abs}
      COMMENT "fastddsgen ${stem}.idl"
      VERBATIM)
    list(APPEND sources ${out_dir}/${stem}.cxx ${out_dir}/${stem}PubSubTypes.cxx)
  endforeach()
  add_library(${target} STATIC ${sources})
  add_library(auvmap::${target} ALIAS ${target})
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  # Generated headers are SYSTEM so project warnings do not apply to them.
  target_include_directories(${target} SYSTEM PUBLIC $<BUILD_INTERFACE:${out_dir}>)
  target_link_libraries(${target} PUBLIC fastcdr fastrtps)
  target_compile_features(${target} PUBLIC cxx_std_17)
endfunction()
