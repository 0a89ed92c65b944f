# One INTERFACE target carrying the project's warning flags. Link it PRIVATE.
add_library(auvmap_warnings INTERFACE)
add_library(auvmap::warnings ALIAS auvmap_warnings)
target_compile_options(auvmap_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wnon-virtual-dtor)
if(AUVMAP_WARNINGS_AS_ERRORS)
  target_compile_options(auvmap_warnings INTERFACE -Werror)
endif()
