set(_gen "${CMAKE_BINARY_DIR}/generated")
file(GLOB _preset_files CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/configs/*.json")
add_custom_command(
  OUTPUT "${_gen}/presets.cc"
  COMMAND ${CMAKE_COMMAND} -DOUT=${_gen}/presets.cc -DPRESET_DIR=${PROJECT_SOURCE_DIR}/configs
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedPresets.cmake
  DEPENDS ${_preset_files} "${PROJECT_SOURCE_DIR}/cmake/EmbedPresets.cmake"
  COMMENT "Embedding presets from configs/")
# Always re-run (cheap); the file only changes when the revision does.
add_custom_target(lotus_git_revision
  COMMAND ${CMAKE_COMMAND} -DOUT=${_gen}/git_revision.cc -DSRC=${PROJECT_SOURCE_DIR}
          -P ${PROJECT_SOURCE_DIR}/cmake/GitRevision.cmake
  BYPRODUCTS "${_gen}/git_revision.cc")

lotus_add_library(core
  SOURCES config.cc files.cc log.cc lotus_config.cc process.cc progress.cc rng.cc run_info.cc runtime.cc strings.cc
          "${_gen}/presets.cc" "${_gen}/git_revision.cc"
  DEPS nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE_DEPS ${CMAKE_DL_LIBS})
add_dependencies(lotus_core lotus_git_revision)
target_compile_definitions(lotus_core PRIVATE LOTUS_VERSION="${PROJECT_VERSION}")
