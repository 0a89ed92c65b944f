auvmap_library(auvmap_fieldserver_store
  SOURCES src/record.cpp src/map_archive.cpp
  PUBLIC auvmap::fieldserver_core auvmap::geo
  PRIVATE SQLite::SQLite3 netCDF::netcdf)

if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_fieldserver_store_test SOURCES test/record_test.cpp test/map_archive_test.cpp
    LIBS auvmap::fieldserver_store auvmap::io netCDF::netcdf)
endif()
