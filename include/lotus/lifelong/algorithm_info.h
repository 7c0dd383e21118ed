// What each lifelong algorithm is, in one place (header-only, no LibTorch): the names that
// `--algo` / lifelong.algo accept, in the order of the paper's Table 1 (which comparison tables
// follow), and the properties the config, the registry (algorithm.cc), the report and the tests
// read instead of comparing names:
//   sequential           flat ResNet-T policy fine-tuned on each stage's new tasks only
//   er                   the same flat policy with experience replay
//   buds                 hierarchical policy; skills re-discovered from scratch every stage (multitask
//                        clustering) on all data available then (new tasks + replay), trained from scratch
//   lotus-ft             LOTUS without replay
//   lotus                continual skill discovery + skill/meta fine-tuning with replay (the paper)
//   lotus-no-new-skills  LOTUS that never adds skills after the base stage (ablation)
#pragma once

#include <string>
#include <vector>

namespace lotus::lifelong {

struct AlgorithmInfo {
  std::string name;           // as --algo and lifelong.algo take it, and run folders record it
  std::string label;          // as the paper's tables print it
  bool hierarchical = false;  // skill policies + meta-controller (else one flat language-conditioned policy)
  bool replay = false;        // experience replay of earlier tasks' demonstrations
  bool continual = false;     // hierarchical: the skill library carries over and grows (false: re-discovered
                              // from scratch every stage, so skill ids are not comparable across stages)
  bool new_skills = false;    // hierarchical, continual: a new task may add skills
  std::string description;
};

// Every algorithm, in the paper's order.
inline const std::vector<AlgorithmInfo>& algorithm_infos() {
  static const std::vector<AlgorithmInfo> a = {
      {"sequential", "Sequential", false, false, false, false, "flat policy fine-tuned on each stage's new tasks only"},
      {"er", "ER", false, true, false, false, "flat policy with experience replay"},
      {"buds", "BUDS", true, true, false, true,
       "hierarchical; skills re-discovered and trained from scratch every stage on new tasks + replay"},
      {"lotus-ft", "LOTUS-ft", true, false, true, true, "LOTUS without replay"},
      {"lotus", "LOTUS", true, true, true, true,
       "continual skill discovery, skill and meta-controller fine-tuning with replay (the paper)"},
      {"lotus-no-new-skills", "LOTUS (no new skills)", true, true, true, false,
       "LOTUS that never adds skills after the base stage (ablation)"},
  };
  return a;
}

// nullptr when `name` is no algorithm.
inline const AlgorithmInfo* find_algorithm_info(const std::string& name) {
  for (const auto& a : algorithm_infos())
    if (a.name == name) return &a;
  return nullptr;
}

inline std::vector<std::string> algorithm_names() {
  std::vector<std::string> out;
  for (const auto& a : algorithm_infos()) out.push_back(a.name);
  return out;
}

}  // namespace lotus::lifelong
