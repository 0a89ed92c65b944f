auvmap_idl_library(auvmap_idl auvmap.idl)
