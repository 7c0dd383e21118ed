// Lifelong-stage clustering: new segment vectors are assigned one at a time, in order, to the
// existing partitions or to new ones. Old labels never change; new partitions get the labels
// num_skills, num_skills + 1, ... in order of creation.
#pragma once

#include <vector>

#include "lotus/skills/matrix.h"
#include "lotus/skills/skills_config.h"

namespace lotus::skills {

struct IncrementalResult {
  std::vector<int> labels;     // per new row
  std::vector<double> scores;  // silhouette rule: the best partition's silhouette per new row;
                               // medoid_spread: distance to the chosen centre
  int num_skills = 0;          // skills after the stage (old + created)
};

// The paper's rule. For new item x and partition P_k: a_k = mean distance of x to P_k's members,
// s_k = (b_k - a_k) / max(a_k, b_k) with b_k = min over the other partitions of their mean distance
// (x's silhouette if it joined P_k). The best partition is the one with the highest s_k; x joins it
// when s_k >= cfg.silhouette_threshold (or always, when !cfg.allow_new_skills), else x starts a new
// partition. Later items see the items assigned before them. With a single partition, x joins it.
// With cfg.min_new_skill_segments > 0, partitions created here that end with fewer members are
// dissolved and their items join their nearest old partition (by mean distance).
IncrementalResult assign_by_silhouette(const RowMatrixF& old_x, const std::vector<int>& old_labels, int num_skills,
                                       const RowMatrixF& new_x, const ClusteringConfig& cfg);

// The reference code's rule (UT-Austin-RPL/Lotus add_new_data): centres are the cosine medoids of
// each (skill, task) group; x goes to the nearest centre whose group has >= medoid_min_members
// members (or whose skill has one centre) unless its distance exceeds the largest distance between
// that skill's centres (1 for a single centre), which creates a new skill. Afterwards new skills
// with fewer than fold_below members are folded into the nearest centre of an old skill whose group
// has >= fold_target_min_members members (or whose skill has one centre), and the labels are made
// contiguous again. `old_groups`/`new_group` identify the task of each item.
IncrementalResult assign_by_medoid_spread(const RowMatrixF& old_x, const std::vector<int>& old_labels,
                                          const std::vector<int>& old_groups, int num_skills, const RowMatrixF& new_x,
                                          int new_group, const ClusteringConfig& cfg);

}  // namespace lotus::skills
