# The field server: core (FieldServerCore: the global map's advance, the
# metrics, the agreement, progress and metrics documents; no DDS, no
# files), store (the SQLite record beside the measurement journal, the
# NetCDF map archive), dds (FieldServerPort: the topics around the core),
# web (the live view: its model, its HTTP server, its page, the feed from
# the loop), app (main: wiring).
add_subdirectory(core)
add_subdirectory(store)
add_subdirectory(dds)
add_subdirectory(web)
add_subdirectory(app)
