# libFuzzer targets (scripts/fuzz builds them with clang, ASan and UBSan into build-fuzz; see
# docs/fuzzing.md). Each target links only the rooms it exercises.
set(LOTUS_FUZZ_FLAGS -fsanitize=fuzzer)

add_executable(fuzz_config fuzz_config.cc)
target_link_libraries(fuzz_config PRIVATE lotus_core)
target_link_options(fuzz_config PRIVATE ${LOTUS_FUZZ_FLAGS})
target_compile_options(fuzz_config PRIVATE ${LOTUS_FUZZ_FLAGS})

add_executable(fuzz_dataset fuzz_dataset.cc)
target_include_directories(fuzz_dataset PRIVATE "${PROJECT_SOURCE_DIR}/tests")
target_link_libraries(fuzz_dataset PRIVATE lotus_data)
target_link_options(fuzz_dataset PRIVATE ${LOTUS_FUZZ_FLAGS})
target_compile_options(fuzz_dataset PRIVATE ${LOTUS_FUZZ_FLAGS})

# The run-folder files that compare and the metrics read (results.json, config.json), compiled
# from their sources so that the target needs no LibTorch.
add_executable(fuzz_run_folder fuzz_run_folder.cc "${PROJECT_SOURCE_DIR}/src/eval/compare.cc"
                               "${PROJECT_SOURCE_DIR}/src/eval/metrics.cc")
target_link_libraries(fuzz_run_folder PRIVATE lotus_core)
target_include_directories(fuzz_run_folder PRIVATE "${PROJECT_SOURCE_DIR}/include")
target_link_options(fuzz_run_folder PRIVATE ${LOTUS_FUZZ_FLAGS})
target_compile_options(fuzz_run_folder PRIVATE ${LOTUS_FUZZ_FLAGS})

# The skill library reader, compiled from its source (the skills room links the feature
# extractors, hence LibTorch).
add_executable(fuzz_skill_library fuzz_skill_library.cc "${PROJECT_SOURCE_DIR}/src/skills/skill_library.cc")
target_include_directories(fuzz_skill_library PRIVATE "${PROJECT_SOURCE_DIR}/tests" "${PROJECT_SOURCE_DIR}/include")
target_link_libraries(fuzz_skill_library PRIVATE lotus_data Eigen3::Eigen hdf5::hdf5_cpp hdf5::hdf5)
target_link_options(fuzz_skill_library PRIVATE ${LOTUS_FUZZ_FLAGS})
target_compile_options(fuzz_skill_library PRIVATE ${LOTUS_FUZZ_FLAGS})

# The report's loader and page, compiled from the report's sources and what they read (the eval
# room links the policies, hence LibTorch); the run folder is the report tests' fixture.
add_executable(fuzz_report fuzz_report.cc
               "${PROJECT_SOURCE_DIR}/src/eval/report.cc" "${PROJECT_SOURCE_DIR}/src/eval/report_compare.cc"
               "${PROJECT_SOURCE_DIR}/src/eval/report_html.cc" "${PROJECT_SOURCE_DIR}/src/eval/report_image.cc"
               "${PROJECT_SOURCE_DIR}/src/eval/report_svg.cc" "${PROJECT_SOURCE_DIR}/src/eval/pca.cc"
               "${PROJECT_SOURCE_DIR}/src/eval/metrics.cc" "${PROJECT_SOURCE_DIR}/src/eval/compare.cc"
               "${PROJECT_SOURCE_DIR}/src/skills/skill_library.cc" "${PROJECT_SOURCE_DIR}/src/policy/unit_report.cc"
               "${PROJECT_SOURCE_DIR}/src/sim/image_io.cc")
target_include_directories(fuzz_report PRIVATE "${PROJECT_SOURCE_DIR}/tests" "${PROJECT_SOURCE_DIR}/include")
target_link_libraries(fuzz_report PRIVATE lotus_data Eigen3::Eigen hdf5::hdf5_cpp hdf5::hdf5 PNG::PNG GIF::GIF)
target_link_options(fuzz_report PRIVATE ${LOTUS_FUZZ_FLAGS})
target_compile_options(fuzz_report PRIVATE ${LOTUS_FUZZ_FLAGS})

# lotus serve's wire format (decode, request parsing, replies), compiled from its source so that the
# target needs neither LibTorch nor the server.
add_executable(fuzz_serve_protocol fuzz_serve_protocol.cc "${PROJECT_SOURCE_DIR}/src/serve/protocol.cc")
target_include_directories(fuzz_serve_protocol PRIVATE "${PROJECT_SOURCE_DIR}/include")
target_link_libraries(fuzz_serve_protocol PRIVATE lotus_core lotus_msgpack)
target_link_options(fuzz_serve_protocol PRIVATE ${LOTUS_FUZZ_FLAGS})
target_compile_options(fuzz_serve_protocol PRIVATE ${LOTUS_FUZZ_FLAGS})
