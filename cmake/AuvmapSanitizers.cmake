# AUVMAP_SANITIZERS = "address;undefined" or "thread" instruments every target.
if(AUVMAP_SANITIZERS)
  list(JOIN AUVMAP_SANITIZERS "," _auvmap_san)
  add_compile_options(-fsanitize=${_auvmap_san} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${_auvmap_san})
  message(STATUS "auvmap: sanitizers ${_auvmap_san}")
endif()
