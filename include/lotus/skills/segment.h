// A temporal segment of one demonstration and the skill it belongs to: the unit that skill
// discovery produces and that skill training consumes.
#pragma once

#include <string>
#include <vector>

namespace lotus::skills {

struct Segment {
  std::string task;  // task name (the dataset's data::DatasetInfo::task = the registered task name)
  int demo = 0;      // demo index i of data/demo_i in the task's dataset
  int start = 0;     // first frame
  int end = 0;       // one past the last frame: frames [start, end). A demo's segments are disjoint
                     // and cover all of its frames.
  int skill = -1;    // skill id (stable across stages); -1 = not assigned yet
  int length() const { return end - start; }
};

}  // namespace lotus::skills
