# DDS helpers and IDL converters (the only part of common/ that sees Fast DDS).
if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_idl_test
    SOURCES test/idl_roundtrip_test.cpp
    LIBS auvmap::auvmap_idl)
endif()
