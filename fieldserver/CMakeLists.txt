# The field server: core (metrics; no DDS, no files), store (the SQLite
# record beside the measurement journal, the NetCDF map archive), app.
add_subdirectory(core)
add_subdirectory(store)
add_subdirectory(app)
