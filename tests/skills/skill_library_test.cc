#include "lotus/skills/skill_library.h"

#include <H5Cpp.h>
#include <gtest/gtest.h>

#include <fstream>

#include "library_file.h"
#include "lotus/core/error.h"
#include "support/test_support.h"

namespace lotus::skills {
namespace {

using test_fixtures::small_library;

TEST(SkillLibrary, QueriesForTraining) {
  SkillLibrary lib = small_library();
  EXPECT_EQ(lib.num_skills(), 3);
  EXPECT_EQ(lib.num_stages(), 2);
  auto p = lib.partitions();
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[1].size(), 2u);
  EXPECT_EQ(p[0][1].task, "t1");
  EXPECT_EQ(lib.segments_of_task("t1").size(), 2u);
  EXPECT_EQ(lib.skill_sequence("t0", 0), (std::vector<int>{0, 1}));
  EXPECT_EQ(lib.frame_skills("t1", 5).size(), 25u);
  EXPECT_EQ(lib.frame_skills("t1", 5)[20], 0);
  EXPECT_EQ(lib.skills_of_stage(1), std::vector<int>{2});
  EXPECT_EQ(lib.skills_of_task("t0"), (std::vector<int>{0, 1}));
  EXPECT_THROW(lib.add_task({"t1", 2, {0}, {10}}, {{"t1", 0, 0, 10, 0}}, RowMatrixF::Zero(1, 4)), Error);
  EXPECT_THROW(lib.add_task({"t2", 2, {0}, {10}}, {{"t2", 0, 0, 10, 9}}, RowMatrixF::Zero(1, 4)), Error);
}

TEST(SkillLibrary, SaveLoadRoundTrip) {
  test::TempDir dir;
  SkillLibrary lib = small_library();
  lib.save(dir / "lib.h5");
  SkillLibrary back = SkillLibrary::load(dir / "lib.h5");
  EXPECT_EQ(back.provenance().suite, "tabletop-goal");
  EXPECT_EQ(back.provenance().extractor, "builtin-v1");
  EXPECT_EQ(back.provenance().frame_dim, 4);
  EXPECT_EQ(back.num_skills(), 3);
  EXPECT_EQ(back.skills()[2].stage, 1);
  EXPECT_EQ(back.skills()[2].first_task, "t1");
  ASSERT_EQ(back.segments().size(), lib.segments().size());
  for (size_t i = 0; i < lib.segments().size(); ++i) {
    EXPECT_EQ(back.segments()[i].task, lib.segments()[i].task);
    EXPECT_EQ(back.segments()[i].demo, lib.segments()[i].demo);
    EXPECT_EQ(back.segments()[i].end, lib.segments()[i].end);
    EXPECT_EQ(back.segments()[i].skill, lib.segments()[i].skill);
  }
  EXPECT_EQ(back.segment_features(), lib.segment_features());
  EXPECT_EQ(back.tasks()[0].demos, (std::vector<int>{0, 3}));
  EXPECT_EQ(back.stages().size(), 1u);
  // No temporaries left beside it.
  int files = 0;
  for (auto& e : std::filesystem::directory_iterator(dir.path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

void expect_load_error(const std::filesystem::path& p, const std::string& text) {
  try {
    SkillLibrary::load(p);
    FAIL() << "loaded " << p;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
  }
}

TEST(SkillLibrary, CorruptedFilesAreRejected) {
  test::TempDir dir;
  small_library().save(dir / "lib.h5");
  std::string bytes;
  {
    std::ifstream in(dir / "lib.h5", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  // A changed segment feature (the float 7.0 of row 1) -> checksum mismatch.
  float seven = 7.0f;
  auto at = bytes.find(std::string(reinterpret_cast<const char*>(&seven), 4));
  ASSERT_NE(at, std::string::npos);
  std::string changed = bytes;
  changed[at + 3] ^= 0x10;
  std::ofstream(dir / "changed.h5", std::ios::binary) << changed;
  expect_load_error(dir / "changed.h5", "corrupted skill library");
  // Truncated.
  std::ofstream(dir / "short.h5", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  expect_load_error(dir / "short.h5", "");
  // Not HDF5 at all, and missing.
  std::ofstream(dir / "text.h5") << "hello";
  expect_load_error(dir / "text.h5", "not a skill library");
  expect_load_error(dir / "missing.h5", "no such skill library");
}

TEST(SkillLibrary, CraftedFilesWithAValidChecksumAreRejectedBeforeAllocating) {
  // A checksum finds damage, not a crafted file: the content is checked like any other.
  test::TempDir dir;
  using test_fixtures::write_library_file;
  const std::string meta =
      R"({"suite": "s", "extractor": "e", "frame_dim": 4, "segment_feature": "global_pooling",
          "skills": [{"id": 0, "stage": 0, "first_task": "t"}], "tasks": [{"name": "t", "stage": 0, "demos": [0],
          "lengths": [LEN]}], "segments": [[0, 0, 0, LEN, 0]], "stages": []})";
  auto with_length = [&](const std::string& len) {
    std::string m = meta;
    for (size_t at; (at = m.find("LEN")) != std::string::npos;) m.replace(at, 3, len);
    return m;
  };
  // The parts are right: it loads.
  write_library_file(dir / "ok.h5", with_length("30"), RowMatrixF::Zero(1, 4));
  EXPECT_EQ(SkillLibrary::load(dir / "ok.h5").frame_skills("t", 0).size(), 30u);
  // A demo of 2^31 - 1 frames: frame_skills would allocate 8 GB from a file of a few KB.
  write_library_file(dir / "long.h5", with_length("2147483647"), RowMatrixF::Zero(1, 4));
  expect_load_error(dir / "long.h5", "more than the 1048576 a demo may have");
  // segment_features declared (2^40, 4) in a small file: refused before anything is allocated.
  write_library_file(dir / "huge.h5", with_length("30"), RowMatrixF::Zero(0, 4), hsize_t{1} << 40);
  expect_load_error(dir / "huge.h5", "segment_features: declares");
  // A segment vector kind lotus does not have: named, not taken as a default.
  std::string other = with_length("30");
  other.replace(other.find("global_pooling"), 14, "mean3");
  write_library_file(dir / "feature.h5", other, RowMatrixF::Zero(1, 4));
  expect_load_error(dir / "feature.h5", "metadata segment_feature \"mean3\" is none of global_pooling, start_mid_end");
  // Metadata nested 100,000 deep (it overflowed the stack).
  write_library_file(dir / "deep.h5", std::string(100000, '[') + std::string(100000, ']'), RowMatrixF::Zero(0, 4));
  expect_load_error(dir / "deep.h5", "nested more than 64 levels deep");
}

TEST(SkillLibrary, ACraftedLibraryIsReadOutsideTheProcess) {
  // Found by fuzz/fuzz_report: this library, read in-process, left libhdf5's free lists damaged,
  // so that reading an intact file after it leaked memory and read freed memory (ASan). The
  // library is now read by a child process: an error here, and this process's libhdf5 untouched.
  const auto bad = std::filesystem::path(LOTUS_SOURCE_DIR) / "tests/data/files/fuzz-library-damages-hdf5-state.h5";
  test::TempDir dir;
  small_library().save(dir / "lib.h5");
  const SkillLibrary before = SkillLibrary::load(dir / "lib.h5");
  const ssize_t open_before = H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL);
  for (int i = 0; i < 3; ++i) expect_load_error(bad, "corrupt");
  EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), open_before);
  const SkillLibrary after = SkillLibrary::load(dir / "lib.h5");
  EXPECT_EQ(after.segment_features(), before.segment_features());
  EXPECT_EQ(after.skill_sequence("t0", 0), before.skill_sequence("t0", 0));
}

TEST(SkillLibrary, WrongSuiteOrExtractorIsRejected) {
  SkillLibrary lib = small_library();
  EXPECT_NO_THROW(lib.check_compatible("tabletop-goal", "builtin-v1", "x"));
  try {
    lib.check_compatible("tabletop-object", "builtin-v1", "lib.h5");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("built from suite 'tabletop-goal', not 'tabletop-object'"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(lib.check_compatible("", "raw_pixels-16", "x"), Error);
}

}  // namespace
}  // namespace lotus::skills
