lotus_add_library(policy
  SOURCES language.cc networks.cc rollout.cc skill_stack.cc skill_training.cc stage_inputs.cc trainer.cc training.cc
          training_data.cc unit_report.cc
  DEPS lotus_core lotus_data lotus_skills lotus_nn lotus_features torch)
