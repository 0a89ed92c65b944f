# The agent: core (AgentStep and the planners behind one interface; no
# DDS; the knowledge and gossip decisions it shares with the field server
# live in common/), dds (AgentPort: the topics around the core; SimVehicle:
# the sim vehicle driver), vehicle (the drivers of real vehicles: huxley),
# app (main: wiring).
add_subdirectory(core)
add_subdirectory(dds)
add_subdirectory(vehicle)
add_subdirectory(app)
