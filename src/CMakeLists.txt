foreach(room ${LOTUS_ROOMS})
  add_subdirectory(${room})
endforeach()
