auvmap_library(auvmap_replica
  SOURCES src/measurement_log.cpp src/knowledge.cpp src/map_history.cpp src/anti_entropy.cpp src/comms.cpp
  PUBLIC auvmap::config)
auvmap_pure_numerics(auvmap_replica)
if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_replica_test
    SOURCES test/map_history_test.cpp test/knowledge_test.cpp test/knowledge_transport_test.cpp test/comms_test.cpp
    LIBS auvmap::replica auvmap::io)
endif()
auvmap_add_benchmark(history_benchmark SOURCES test/history_benchmark.cpp LIBS auvmap::replica)
