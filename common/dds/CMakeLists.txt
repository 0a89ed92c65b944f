# DDS helpers and IDL converters (the only part of common/ that sees Fast DDS).
auvmap_library(auvmap_dds SOURCES src/participant.cpp src/convert.cpp src/gossip.cpp src/withdrawal_port.cpp PUBLIC auvmap::auvmap_idl auvmap::common auvmap::io)

if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_idl_test
    SOURCES test/idl_roundtrip_test.cpp test/participant_test.cpp test/convert_test.cpp
    LIBS auvmap::dds)
endif()
