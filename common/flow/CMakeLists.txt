auvmap_library(auvmap_flow
  SOURCES src/face_velocities.cpp src/flow_field.cpp src/lid_driven_cavity.cpp src/channel_flow.cpp src/flow_error.cpp
  PUBLIC auvmap::grid)
auvmap_pure_numerics(auvmap_flow)
if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_flow_test SOURCES test/flow_test.cpp LIBS auvmap::flow)
endif()
