lotus_add_library(lifelong
  SOURCES plan.cc run_state.cc
  DEPS lotus_core lotus_eval)
