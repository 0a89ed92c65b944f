# The one I/O library: the measurement journal (SQLite), the signing keys
# and signatures (OpenSSL), atomic files, NetCDF flows, the cavity's disk
# cache, configuration from files, the host's cache size, the HTTP
# options' token file, and the processes' scaffolding (signals, logging,
# exit statuses).
find_package(OpenSSL REQUIRED)
auvmap_library(auvmap_io
  SOURCES src/journal.cpp src/signing.cpp src/atomic_file.cpp src/netcdf_flow.cpp src/cavity_cache.cpp
          src/config_files.cpp src/http_options.cpp src/host.cpp src/line_socket.cpp src/serial_line.cpp
  PUBLIC auvmap::common auvmap::geo auvmap::config spdlog::spdlog
  PRIVATE SQLite::SQLite3 OpenSSL::Crypto netCDF::netcdf)
if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_io_test
    SOURCES test/journal_test.cpp test/signing_test.cpp test/atomic_file_test.cpp test/netcdf_flow_test.cpp
            test/cavity_cache_test.cpp test/line_socket_test.cpp
    LIBS auvmap::io)
endif()
