# The simulator: core (world stepping, truth, sensors; no DDS), dds
# adapters, app (the auvmap-sim process).
add_subdirectory(core)
add_subdirectory(dds)
add_subdirectory(app)
