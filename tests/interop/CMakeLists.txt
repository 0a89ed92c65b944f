# A second DDS implementation: a Cyclone DDS client with C types that
# Cyclone's own idlc generates from the same idl/auvmap.idl (final
# extensibility, as fastddsgen's types are).
find_package(CycloneDDS REQUIRED)
idlc_generate(TARGET auvmap_cyclone_types FILES ${PROJECT_SOURCE_DIR}/idl/auvmap.idl DEFAULT_EXTENSIBILITY final)
add_executable(auvmap-test-cyclone-reader cyclone_reader.c)
target_link_libraries(auvmap-test-cyclone-reader PRIVATE auvmap_cyclone_types CycloneDDS::ddsc m)
