# The field server: core (metrics; no DDS, no files), store (the SQLite
# record beside the measurement journal, the NetCDF map archive), web (the
# live view: its model, its HTTP server, its page), app.
add_subdirectory(core)
add_subdirectory(store)
add_subdirectory(web)
add_subdirectory(app)
