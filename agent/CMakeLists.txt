# The agent: core (the planners; no DDS; the knowledge and gossip
# decisions it shares with the field server live in common/), app.
add_subdirectory(core)
add_subdirectory(app)
