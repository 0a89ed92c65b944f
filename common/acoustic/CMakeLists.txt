# The acoustic link layer's wire formats, pure: fixed-size modem frames
# with fragments and a replay guard, and the messages they carry (quantised
# or exact measurement batches with one signature each, plan summaries,
# digests, repair asks).
auvmap_library(auvmap_acoustic SOURCES src/frame.cpp src/messages.cpp src/schedule.cpp src/link.cpp PUBLIC auvmap::replica)
auvmap_pure_numerics(auvmap_acoustic)
if(AUVMAP_BUILD_TESTS)
  auvmap_add_test(auvmap_acoustic_test SOURCES test/frame_test.cpp test/messages_test.cpp test/schedule_test.cpp test/link_test.cpp LIBS auvmap::acoustic)
endif()
