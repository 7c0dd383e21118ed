// Fuzz target: the skill library reader (what discovery of a later stage, skill training, the
// meta-controller and the report read) and the queries the rest of lotus asks of a library. The
// input's first byte chooses how it becomes a file:
//   even: the rest is the file itself (HDF5 bytes: the layer and the checksum are fuzzed);
//   odd:  bytes 1 and 2 give a segment feature matrix's shape (up to 8 x 8), the rest is the
//         metadata text, written with a matching checksum (the content is fuzzed: a checksum finds
//         damage, it does not stop a crafted file).
// Starting from an empty corpus folder, the first run writes one valid seed of each kind there.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/skills/skill_library.h"
#include "skills/library_file.h"

namespace fs = std::filesystem;
using lotus::skills::RowMatrixF;
using lotus::skills::SkillLibrary;

namespace {
fs::path g_dir;

// Everything the rest of lotus asks of a loaded library.
void query(const SkillLibrary& lib) {
  (void)lib.partitions();
  for (int s = 0; s < lib.num_stages() && s < 64; ++s) (void)lib.skills_of_stage(s);
  for (const auto& t : lib.tasks()) {
    (void)lib.segments_of_task(t.name);
    (void)lib.skills_of_task(t.name);
    for (int d : t.demos) {
      (void)lib.skill_sequence(t.name, d);
      (void)lib.frame_skills(t.name, d);
    }
  }
  try {
    lib.check_compatible("tabletop-goal", "builtin-v1", "fuzz");
  } catch (const lotus::Error&) {
  }
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  g_dir = fs::temp_directory_path() / ("lotus-fuzz-library-" + std::to_string(::getpid()));
  fs::create_directories(g_dir);
  for (int i = 1; i < *argc; ++i) {
    const char* a = (*argv)[i];
    if (a[0] == '-' || !fs::is_directory(a)) continue;
    if (fs::is_empty(a)) {
      lotus::skills::test_fixtures::small_library().save(g_dir / "seed.h5");
      lotus::files::write_text_atomic(fs::path(a) / "seed_file",
                                      std::string(1, '\0') + lotus::files::read_text(g_dir / "seed.h5"));
      const std::string meta =
          R"({"suite": "s", "extractor": "e", "frame_dim": 4, "segment_feature": "global_pooling", "skills": [{"id": 0, "stage": 0, "first_task": "t"}, {"id": 1, "stage": 1, "first_task": "u"}], "tasks": [{"name": "t", "stage": 0, "demos": [0, 2], "lengths": [30, 12]}, {"name": "u", "stage": 1, "demos": [1], "lengths": [9]}], "segments": [[0, 0, 0, 10, 0], [0, 0, 10, 30, 1], [0, 2, 0, 12, 1], [1, 1, 0, 9, 1]], "stages": [{"stage": 0}]})";
      lotus::files::write_text_atomic(fs::path(a) / "seed_metadata", std::string("\x01\x04\x04", 3) + meta);
    }
    break;
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const fs::path file = g_dir / "lib.h5";
  try {
    if ((data[0] & 1) == 0) {
      std::ofstream out(file, std::ios::binary | std::ios::trunc);
      out.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
    } else {
      if (size < 3) return 0;
      RowMatrixF f(data[1] % 9, data[2] % 9);
      for (Eigen::Index i = 0; i < f.size(); ++i) f.data()[i] = static_cast<float>(i % 7) - 3.0f;
      lotus::skills::test_fixtures::write_library_file(
          file, std::string(reinterpret_cast<const char*>(data + 3), size - 3), f);
    }
    query(SkillLibrary::load(file));
  } catch (const lotus::Error&) {
  }
  return 0;
}
