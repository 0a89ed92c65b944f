# The simulator: core (world stepping, truth, sensors; no DDS), dds
# and frontseat (TCP) adapters, app (the auvmap-sim process).
add_subdirectory(core)
add_subdirectory(dds)
add_subdirectory(frontseat)
add_subdirectory(app)
