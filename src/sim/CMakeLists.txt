# The built-in MuJoCo tabletop benchmark. Scene files (assets/**/*.xml) are embedded at build time.
set(_gen "${CMAKE_BINARY_DIR}/generated")
file(GLOB_RECURSE _asset_files CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/assets/*.xml")
add_custom_command(
  OUTPUT "${_gen}/sim_assets.cc"
  COMMAND ${CMAKE_COMMAND} -DOUT=${_gen}/sim_assets.cc -DASSET_DIR=${PROJECT_SOURCE_DIR}/assets
          -P ${CMAKE_CURRENT_SOURCE_DIR}/EmbedAssets.cmake
  DEPENDS ${_asset_files} "${CMAKE_CURRENT_SOURCE_DIR}/EmbedAssets.cmake"
  COMMENT "Embedding scene files from assets/")

lotus_add_library(sim
  SOURCES assets.cc datagen.cc env.cc expert.cc image_io.cc physics.cc predicates.cc render.cc suites.cc
          vector_env.cc world.cc
          "${_gen}/sim_assets.cc"
  DEPS lotus_core lotus_data mujoco::mujoco Threads::Threads
  PRIVATE_DEPS PNG::PNG GIF::GIF ${CMAKE_DL_LIBS})
# GL headers only (types and constants); the libraries are loaded at run time.
target_include_directories(lotus_sim PRIVATE "${OSMESA_INCLUDE_DIR}")
