# What more than one process shares, one library per concept (the README's
# layout says which is where). The pure ones read no file, clock or
# environment and link neither the I/O library nor DDS; the build checks it
# (auvmap_check_pure, at the end of the top-level CMakeLists.txt).
add_subdirectory(base)     # errors, formatting, frames, hashing, aligned storage, the strict YAML reader
add_subdirectory(grid)     # the grid and the position mass of a measurement
add_subdirectory(geo)      # the local frame on the WGS84 ellipsoid (latitude and longitude to NED)
add_subdirectory(flow)     # the flow fields: uniform, lid-driven cavity, channel; face velocities
add_subdirectory(field)    # the field map (the grid Kalman filter) and its transport by the flow
add_subdirectory(vehicle)  # the 6-DOF vehicle model, navigation error, the sensor
add_subdirectory(config)   # scenarios, mission weights and zones, security file names
add_subdirectory(replica)  # measurement log, knowledge, map history, anti-entropy, the comms model
add_subdirectory(backseat) # the backseat interfaces' wire formats: NMEA framing, Huxley sentences, CTD lines
add_subdirectory(acoustic) # the acoustic link layer's frames and messages
add_subdirectory(io)       # everything that touches files, the environment, the clock or the OS

# The pure core as one target, for those that use all of it.
add_library(auvmap_common INTERFACE)
add_library(auvmap::common ALIAS auvmap_common)
target_link_libraries(auvmap_common INTERFACE auvmap::base auvmap::grid auvmap::flow auvmap::field auvmap::vehicle
                                              auvmap::config auvmap::replica)
