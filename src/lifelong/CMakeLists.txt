lotus_add_library(lifelong
  SOURCES algorithm.cc datasets.cc driver.cc external_eval.cc grid.cc plan.cc replay_buffer.cc run_state.cc
  DEPS lotus_core lotus_eval lotus_data lotus_policy lotus_skills lotus_features lotus_sim)
