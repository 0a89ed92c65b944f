auvmap_library(auvmap_vehicle SOURCES src/vehicle_model.cpp src/autopilot.cpp src/navigation.cpp src/sensor.cpp PUBLIC auvmap::base)
auvmap_pure_numerics(auvmap_vehicle)
if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_vehicle_test SOURCES test/vehicle_model_test.cpp test/autopilot_test.cpp test/navigation_test.cpp
    LIBS auvmap::vehicle auvmap::io)
endif()
