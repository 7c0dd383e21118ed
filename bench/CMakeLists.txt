add_custom_target(lotus_bench)

# Policy room: training samples/s and rollout env-steps/s against the PyTorch-Python peer.
add_executable(policy_bench policy_bench.cc)
target_include_directories(policy_bench PRIVATE "${PROJECT_SOURCE_DIR}/src")
target_compile_definitions(policy_bench PRIVATE LOTUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(policy_bench PRIVATE lotus_policy lotus_core)
add_dependencies(lotus_bench policy_bench)

# Sim room: control steps/s (2 cameras at 128 and 64, physics only), render frames/s, VectorEnv.
add_executable(lotus_sim_bench sim_bench.cc)
target_link_libraries(lotus_sim_bench PRIVATE lotus_sim)
target_link_options(lotus_sim_bench PRIVATE "LINKER:--as-needed")  # no LibTorch needed
add_dependencies(lotus_bench lotus_sim_bench)

# Skills room: skill-discovery time from given features against the numpy + scikit-learn peer.
add_executable(discovery_bench discovery_bench.cc)
target_compile_definitions(discovery_bench PRIVATE LOTUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(discovery_bench PRIVATE lotus_skills lotus_core)
add_dependencies(lotus_bench discovery_bench)

# Lifelong room: a whole lotus run split into phases; evaluation env steps/s vs the simulator alone.
add_executable(lifelong_bench lifelong_bench.cc)
target_link_libraries(lifelong_bench PRIVATE lotus_lifelong lotus_eval lotus_sim lotus_core)
add_dependencies(lotus_bench lifelong_bench)

# Policy room: a stage's skill phase, batched skills against one after another and the peer.
add_executable(skills_bench skills_bench.cc)
target_include_directories(skills_bench PRIVATE "${PROJECT_SOURCE_DIR}/src")
target_compile_definitions(skills_bench PRIVATE LOTUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(skills_bench PRIVATE lotus_policy lotus_core)
add_dependencies(lotus_bench skills_bench)

# Serve room: a served policy's round trip and steps/s (1 and 20 sessions) against calling it in
# process (bench/serve_bench.py drives both).
add_executable(serve_bench serve_bench.cc)
target_link_libraries(serve_bench PRIVATE lotus_serve lotus_sim lotus_core)
add_dependencies(lotus_bench serve_bench)

# Policy room (issue 13): a hierarchical policy's skills with their own subgoal against the
# meta-controller's, offline on a stage's demos of one task (a diagnosis, not a benchmark).
add_executable(subgoal_probe subgoal_probe.cc)
target_include_directories(subgoal_probe PRIVATE "${PROJECT_SOURCE_DIR}/src")
target_link_libraries(subgoal_probe PRIVATE lotus_lifelong lotus_policy lotus_skills lotus_core)
add_dependencies(lotus_bench subgoal_probe)
