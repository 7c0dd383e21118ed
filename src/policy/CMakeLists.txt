set(_policy_deps lotus_core lotus_data lotus_skills lotus_nn torch)
set(_policy_defs "")
if(TARGET lotus_features)
  list(APPEND _policy_deps lotus_features)
  set(_policy_defs LOTUS_HAVE_FEATURES=1)
endif()
lotus_add_library(policy
  SOURCES language.cc networks.cc rollout.cc skill_stack.cc skill_training.cc stage_inputs.cc trainer.cc training.cc
          training_data.cc unit_report.cc
  DEPS ${_policy_deps})
target_compile_definitions(lotus_policy PRIVATE ${_policy_defs})
