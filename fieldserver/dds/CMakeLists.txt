auvmap_library(auvmap_fieldserver_dds SOURCES src/field_port.cpp PUBLIC auvmap::fieldserver_core auvmap::dds)

if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_fieldserver_dds_test SOURCES test/field_port_test.cpp LIBS auvmap::fieldserver_dds auvmap::io)
endif()
