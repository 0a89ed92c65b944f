# DDS helpers and IDL converters (the only part of common/ that sees Fast DDS).
add_library(auvmap_dds
  src/participant.cpp
  src/convert.cpp
)
add_library(auvmap::dds ALIAS auvmap_dds)
target_include_directories(auvmap_dds PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(auvmap_dds PUBLIC auvmap::auvmap_idl auvmap::common PRIVATE auvmap::warnings)
target_compile_features(auvmap_dds PUBLIC cxx_std_17)

if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_idl_test
    SOURCES test/idl_roundtrip_test.cpp test/participant_test.cpp
    LIBS auvmap::dds)
endif()
