lotus_add_library(policy
  SOURCES flat_policy.cc language.cc meta_controller.cc networks.cc rollout.cc skill_policy.cc skill_stack.cc
          skill_training.cc stage_inputs.cc training_loop.cc training.cc checkpoint.cc losses.cc
          demo_store.cc unit_report.cc
  DEPS lotus_core lotus_data lotus_skills lotus_nn lotus_features torch)
