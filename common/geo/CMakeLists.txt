# The mission's local frame on the WGS84 ellipsoid (GeographicLib).
find_library(GEOGRAPHICLIB_LIBRARY GeographicLib REQUIRED)
auvmap_library(auvmap_geo SOURCES src/local_frame.cpp PUBLIC auvmap::base PRIVATE ${GEOGRAPHICLIB_LIBRARY})
if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_geo_test SOURCES test/local_frame_test.cpp LIBS auvmap::geo)
endif()
