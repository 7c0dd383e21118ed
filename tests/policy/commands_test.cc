// `lotus train-skills` / `lotus train-meta` end to end on a small LIBERO-layout dataset and a
// JSON skill partition: both modalities that read the file (state, rgb), resume-by-skip, errors.
#include <gtest/gtest.h>

#include "data/dataset_fixtures.h"
#include "lotus/core/files.h"
#include "lotus/policy/stage_inputs.h"
#include "support/test_support.h"

namespace lotus::policy {
namespace {

namespace fs = std::filesystem;

const char* kSmallNets = R"({
  "policy": {"embed_dim": 16, "lowdim_hidden": 16, "history": 3, "encoder": "slim", "keypoints": 4,
             "transformer": {"layers": 1, "heads": 2, "head_dim": 8, "mlp_dim": 16},
             "gmm": {"modes": 2, "hidden": 16, "layers": 0}, "language": {"dim": 16}},
  "skill": {"subgoal_dim": 8, "subgoal_horizon": 4},
  "meta": {"k_max": 4, "latent_dim": 4, "encoder_hidden": [16], "head_hidden": [16], "query_every": 2},
  "train": {"skill_epochs": 2, "meta_epochs": 2, "batch_size": 8, "val_fraction": 0.34}
})";

struct Fixture {
  lotus::test::TempDir dir;
  fs::path data, library, config;
  Fixture() {
    data = dir / "task.hdf5";
    data::test_fixtures::write_file(data, 3, 8);  // demos of 12, 13, 14 frames
    const std::string task = data::test_fixtures::make_info().problem_name;
    config::Json segs = config::Json::array();
    for (int d = 0; d < 3; ++d) {
      segs.push_back({task, d, 0, 6, 0});
      segs.push_back({task, d, 6, 12 + d, 1});
    }
    library = dir / "library.json";
    files::write_text_atomic(library, config::Json{{"num_skills", 2}, {"segments", segs}}.dump());
    config = dir / "nets.json";
    files::write_text_atomic(config, kSmallNets);
  }
  std::vector<std::string> args(const std::string& cmd, const std::string& modality, const fs::path& out) const {
    return {cmd,
            "--data",
            data.string(),
            "--library",
            library.string(),
            "--config",
            config.string(),
            "--set",
            "policy.modality=" + modality,
            "--threads",
            "1",
            "--out",
            out.string()};
  }
};

TEST(TrainCommands, SkillsThenMetaForStateAndRgb) {
  Fixture f;
  for (const std::string m : {"state", "rgb"}) {
    const fs::path out = f.dir / ("policy-" + m);
    auto r = lotus::test::run_lotus(f.args("train-skills", m, out));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("skill_1"), std::string::npos) << r.out;
    EXPECT_TRUE(fs::exists(out / "skill_0" / "model.pt"));
    EXPECT_TRUE(fs::exists(out / "config.json"));
    auto meta = lotus::test::run_lotus(f.args("train-meta", m, out));
    ASSERT_EQ(meta.exit_code, 0) << meta.err;
    EXPECT_TRUE(fs::exists(out / "meta" / "model.pt"));
    EXPECT_EQ(count_skills(out), 2);
    auto again = lotus::test::run_lotus(f.args("train-skills", m, out));
    ASSERT_EQ(again.exit_code, 0) << again.err;
    EXPECT_NE(again.out.find("skipped (done)"), std::string::npos) << again.out;
  }
}

// train.base_meta_epochs / base_skill_epochs: train-meta and train-skills without --previous are a base
// stage (that many epochs), with it a lifelong one (meta_epochs, skill_epochs).
TEST(TrainCommands, TrainMetaWithoutPreviousIsTheBaseStage) {
  Fixture f;
  const fs::path base = f.dir / "base", next = f.dir / "next";
  auto with_base_epochs = [&](std::vector<std::string> a) {
    a.insert(a.end(), {"--set", "train.base_meta_epochs=1", "--set", "train.base_skill_epochs=3", "--quiet"});
    return a;
  };
  ASSERT_EQ(lotus::test::run_lotus(with_base_epochs(f.args("train-skills", "state", base))).exit_code, 0);
  EXPECT_EQ(config::read_json_file(base / "skill_0" / "done.json")["epochs"], 3);
  auto meta = lotus::test::run_lotus(with_base_epochs(f.args("train-meta", "state", base)));
  ASSERT_EQ(meta.exit_code, 0) << meta.err;
  auto done = config::read_json_file(base / "meta" / "done.json");
  EXPECT_EQ(done["epochs"], 1);
  EXPECT_EQ(done["action"], "trained");
  auto skills_ft = f.args("train-skills", "state", next);
  skills_ft.insert(skills_ft.end(), {"--previous", base.string()});
  ASSERT_EQ(lotus::test::run_lotus(with_base_epochs(skills_ft)).exit_code, 0);
  done = config::read_json_file(next / "skill_0" / "done.json");
  EXPECT_EQ(done["epochs"], 2);  // kSmallNets' skill_epochs
  EXPECT_EQ(done["action"], "fine-tuned");
  auto ft = f.args("train-meta", "state", next);
  ft.insert(ft.end(), {"--previous", base.string()});
  auto tuned = lotus::test::run_lotus(with_base_epochs(ft));
  ASSERT_EQ(tuned.exit_code, 0) << tuned.err;
  done = config::read_json_file(next / "meta" / "done.json");
  EXPECT_EQ(done["epochs"], 2);  // kSmallNets' meta_epochs
  EXPECT_EQ(done["action"], "fine-tuned");
}

TEST(TrainCommands, ErrorsNameTheProblem) {
  Fixture f;
  auto meta_first = lotus::test::run_lotus(f.args("train-meta", "state", f.dir / "empty"));
  EXPECT_NE(meta_first.exit_code, 0);
  EXPECT_NE(meta_first.err.find("train-skills first"), std::string::npos) << meta_first.err;
  files::write_text_atomic(f.library, R"({"segments": [["no_such_task", 0, 0, 5]]})");
  auto bad = lotus::test::run_lotus(f.args("train-skills", "state", f.dir / "x"));
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("library.json"), std::string::npos) << bad.err;
}

TEST(StageInputs, LoadsTheDatasetForEachModality) {
  Fixture f;
  LotusConfig cfg;
  cfg.policy.modality = policy::Modality::rgb;
  auto in = load_stage_inputs({f.data.string()}, f.library.string(), 2, cfg);
  EXPECT_EQ(in.num_skills, 2);
  EXPECT_EQ(in.store.demos.size(), 2u);
  EXPECT_EQ(in.store.frames, 12 + 13);
  EXPECT_EQ(in.store.image_size, 8);
  EXPECT_EQ(in.store.proprio_dim, 4 + 2);
  EXPECT_EQ(in.store.agentview.size(), size_t(25 * 8 * 8 * 3));
  EXPECT_TRUE(in.store.objects.empty());
  cfg.policy.modality = policy::Modality::state;
  auto st = load_stage_inputs({f.dir.path().string()}, f.library.string(), 0, cfg);
  EXPECT_EQ(st.store.demos.size(), 3u);
  EXPECT_EQ(st.store.object_dim, 14);
  EXPECT_TRUE(st.store.agentview.empty());
}

}  // namespace
}  // namespace lotus::policy
