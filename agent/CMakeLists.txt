# The agent: core (the agent's knowledge, gossip decisions, planners; no
# DDS), dds adapters, app (the auvmap-agent process).
add_subdirectory(core)
add_subdirectory(dds)
add_subdirectory(app)
