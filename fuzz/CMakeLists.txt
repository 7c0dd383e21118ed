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
