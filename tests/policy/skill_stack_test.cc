// Batched skill training (train.skill_training = batched) against one skill after another: the same
// seeds and batches give the same weights, losses and selected epochs (state and rgb, with
// dropout, input noise, validation and skills of different sizes that finish at different steps),
// and an interrupted batched stage resumes to the weights of an uninterrupted one (to float rounding).
#include "policy/skill_stack.h"

#include <gtest/gtest.h>

#include <cmath>

#include "lotus/core/config.h"
#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/policy/training.h"
#include "policy/training_loop.h"
#include "policy_test_util.h"
#include "support/test_support.h"

namespace lotus::policy {
namespace {

namespace fs = std::filesystem;

// The largest absolute difference between the parameters and buffers of two skill folders. The
// bias of a keypoint convolution is left out: the spatial softmax after it is invariant to it, so
// its gradient is rounding noise (about 1e-9), which AdamW scales up to steps of the learning rate's
// size; it changes nothing the network computes.
double weight_difference(const fs::path& a, const fs::path& b) {
  SkillPolicy na(read_net_json(a)), nb(read_net_json(b));
  load_weights(*na, a / "model.pt", torch::kCPU);
  load_weights(*nb, b / "model.pt", torch::kCPU);
  double d = 0;
  auto pb = nb->named_parameters();
  for (const auto& p : na->named_parameters())
    if (p.key().find("keypoint_conv.bias") == std::string::npos)
      d = std::max(d, (p.value() - pb[p.key()]).abs().max().item<double>());
  auto bb = nb->named_buffers();
  for (const auto& p : na->named_buffers())
    d = std::max(d, (p.value().to(torch::kFloat64) - bb[p.key()].to(torch::kFloat64)).abs().max().item<double>());
  return d;
}

// An rgb version of the synthetic store: 16x16 images whose bright square moves with the phase.
DemoStore rgb_store(std::vector<skills::Segment>* segments) {
  DemoStore s = test::synthetic_store(2, 3, 16, 21, segments);
  s.modality = policy::Modality::rgb;
  s.image_size = 16;
  s.objects.clear();
  s.object_dim = 0;
  Rng rng(3);
  const size_t px = 16 * 16 * 3;
  s.agentview.resize(static_cast<size_t>(s.frames) * px);
  s.eye_in_hand.resize(s.agentview.size());
  for (int64_t f = 0; f < s.frames; ++f) {
    const float phase = s.proprio[static_cast<size_t>(f * 3 + 2)], x = s.proprio[static_cast<size_t>(f * 3)];
    for (int y = 0; y < 16; ++y)
      for (int c = 0; c < 16; ++c) {
        const bool on = std::abs(c - int(x * 12) - 2) < 3 && std::abs(y - (phase > 0.5f ? 11 : 4)) < 3;
        for (int ch = 0; ch < 3; ++ch) {
          const size_t i = static_cast<size_t>(f) * px + static_cast<size_t>((y * 16 + c) * 3 + ch);
          s.agentview[i] = static_cast<uint8_t>(on ? 220 : rng.randint(0, 40));
          s.eye_in_hand[i] = static_cast<uint8_t>(on ? 40 : 120 + rng.randint(0, 40));
        }
      }
  }
  return s;
}

void expect_same_training(const DemoStore& store, const std::vector<skills::Segment>& segments, int skills,
                          LotusConfig cfg, double tolerance) {
  lotus::test::TempDir seq, bat;
  TrainOptions o;
  o.seed = 12;
  cfg.train.skill_training = "sequential";
  auto rs = train_skills(store, segments, skills, seq.path(), cfg, o);
  cfg.train.skill_training = "batched";
  auto rb = train_skills(store, segments, skills, bat.path(), cfg, o);
  ASSERT_EQ(rs.size(), rb.size());
  std::vector<int64_t> windows;
  for (size_t k = 0; k < rs.size(); ++k) {
    SCOPED_TRACE(rs[k].unit);
    EXPECT_EQ(rb[k].unit, rs[k].unit);
    EXPECT_EQ(rb[k].action, "trained");
    EXPECT_EQ(rb[k].train_windows, rs[k].train_windows);
    EXPECT_EQ(rb[k].best_epoch, rs[k].best_epoch);
    EXPECT_NEAR(rb[k].first_loss, rs[k].first_loss, tolerance * std::max(1.0, std::abs(rs[k].first_loss)));
    EXPECT_NEAR(rb[k].train_loss, rs[k].train_loss, tolerance * std::max(1.0, std::abs(rs[k].train_loss)));
    if (std::isfinite(rs[k].val_loss))
      EXPECT_NEAR(rb[k].val_loss, rs[k].val_loss, tolerance * std::max(1.0, std::abs(rs[k].val_loss)));
    EXPECT_LT(rs[k].train_loss, rs[k].first_loss);  // it learned something
    EXPECT_LE(weight_difference(seq / rs[k].unit, bat / rb[k].unit), tolerance);
    EXPECT_FALSE(fs::exists(bat / rb[k].unit / "state.pt"));
    windows.push_back(rs[k].train_windows);
  }
  // The skills have different partitions, so the stack shrank while it trained.
  EXPECT_NE(*std::min_element(windows.begin(), windows.end()), *std::max_element(windows.begin(), windows.end()));
}

// Rollout inference (eval.batch_skills): SkillStack::select/encode/decode_at for any choice of
// skills gives SkillPolicy::encode_steps/decode_at of each chosen skill (random weights and
// statistics, eval mode), with the skills in any order and rows reading different history steps.
void expect_inference_matches(const DemoStore& store, LotusConfig cfg) {
  torch::manual_seed(5);
  const NetSpec spec = make_spec(cfg, store, nullptr);
  std::vector<SkillPolicy> nets;
  for (int k = 0; k < 4; ++k) {
    SkillPolicy net(spec);
    torch::NoGradGuard ng;
    for (auto& p : net->parameters()) p.copy_(torch::randn_like(p) * 0.3);
    for (auto& b : net->named_buffers()) {
      if (b.key().find("num_batches") != std::string::npos) continue;
      const bool positive = b.key().find("_var") != std::string::npos || b.key().find("_std") != std::string::npos;
      b.value().copy_(positive ? torch::rand_like(b.value()) + 0.5 : torch::randn_like(b.value()));
    }
    net->eval();
    nets.push_back(net);
  }
  SkillStack stack(nets, torch::kCPU);
  const int64_t rows = 3, hist = spec.policy.history;
  for (const std::vector<int64_t>& skills :
       {std::vector<int64_t>{2, 0}, std::vector<int64_t>{0, 1, 2, 3}, std::vector<int64_t>{3}}) {
    SCOPED_TRACE(::testing::PrintToString(skills));
    const auto j = static_cast<int64_t>(skills.size());
    stack.select(skills);
    // frame i of slot s: store frame 7 * (s * rows + i) + step
    std::vector<int64_t> frames;
    for (int64_t t = 0; t < hist; ++t)
      for (int64_t i = 0; i < j * rows; ++i) frames.push_back((7 * i + t) % store.frames);
    const StepBatch all = FrameTensors(store, torch::kCPU).gather(torch::tensor(frames, torch::kLong));
    // tokens of every step, (hist, J * R, m, E) -> (J * R, hist, m, E)
    std::vector<torch::Tensor> per_step;
    for (int64_t t = 0; t < hist; ++t)
      per_step.push_back(stack.encode(all.index(torch::arange(t * j * rows, (t + 1) * j * rows)), rows));
    auto tokens = torch::stack(per_step, 1);
    auto omega = torch::randn({j * rows, spec.skill.subgoal_dim});
    std::vector<int64_t> at_v;
    for (int64_t i = 0; i < j * rows; ++i) at_v.push_back(i % hist);
    auto at = torch::tensor(at_v, torch::kLong);
    auto p = stack.decode_at(tokens, omega, at);
    ASSERT_EQ(p.means.size(0), j * rows);
    for (int64_t s = 0; s < j; ++s) {
      auto& net = nets[static_cast<size_t>(skills[static_cast<size_t>(s)])];
      torch::NoGradGuard ng;
      const auto r = torch::arange(s * rows, (s + 1) * rows);
      std::vector<torch::Tensor> own;
      for (int64_t t = 0; t < hist; ++t) own.push_back(net->encode_steps(all.index(r + t * j * rows)));
      auto own_tokens = torch::stack(own, 1);
      EXPECT_LE((own_tokens - tokens.index_select(0, r)).abs().max().item<double>(), 1e-5);
      auto q = net->decode_at(own_tokens, omega.index_select(0, r), at.index_select(0, r));
      EXPECT_LE((q.means - p.means.index_select(0, r)).abs().max().item<double>(), 1e-5);
      EXPECT_LE((q.stds - p.stds.index_select(0, r)).abs().max().item<double>(), 1e-5);
      EXPECT_LE((q.logits - p.logits.index_select(0, r)).abs().max().item<double>(), 1e-5);
    }
  }
  EXPECT_THROW(stack.select({4}), Error);
  EXPECT_THROW(stack.encode(FrameTensors(store, torch::kCPU).gather(torch::arange(5)), 3), Error);
}

TEST(SkillStack, RolloutInferenceOfChosenSkillsEqualsEachSkillsOwn) {
  std::vector<skills::Segment> segments;
  const DemoStore store = test::synthetic_store(2, 5, 24, 11, &segments);
  auto cfg = test::tiny_config();
  cfg.policy.history = 4;
  expect_inference_matches(store, cfg);
  cfg.policy.transformer.layers = 0;
  expect_inference_matches(store, cfg);
}

TEST(SkillStack, RolloutInferenceOfChosenSkillsEqualsEachSkillsOwnRgb) {
  std::vector<skills::Segment> segments;
  const DemoStore store = rgb_store(&segments);
  auto cfg = test::tiny_config();
  cfg.policy.modality = policy::Modality::rgb;
  cfg.policy.history = 3;
  expect_inference_matches(store, cfg);
}

// The state case of the equality tests: dropout, input noise, model selection on held-out demos,
// 24-56 steps per skill (batches of 16). Longer, the two drift apart from float rounding alone: past
// a few hundred steps this tiny problem is fitted to NLLs of -15 and less, where the Gaussians'
// scales sit at their floor and a difference of 1e-7 grows (without dropout or noise too).
LotusConfig state_case() {
  auto cfg = test::tiny_config();
  cfg.policy.transformer.dropout = 0.1;
  cfg.train.lowdim_noise = 0.1;
  cfg.train.val_fraction = 0.25;
  cfg.train.eval_every = 3;
  cfg.train.skill_epochs = 8;
  return cfg;
}

TEST(SkillStack, BatchedTrainingGivesTheWeightsOfOneSkillAfterAnother) {
  std::vector<skills::Segment> segments;
  const DemoStore store = test::synthetic_store(2, 5, 24, 11, &segments);
  expect_same_training(store, segments, 3, state_case(), 1e-5);
}

// policy.lowdim_fourier with the proprioception in the object token: the stack builds the same input.
TEST(SkillStack, BatchedTrainingWithFourierFeaturesGivesTheSameWeights) {
  std::vector<skills::Segment> segments;
  const DemoStore store = test::synthetic_store(2, 5, 24, 11, &segments);
  auto cfg = state_case();
  cfg.policy.lowdim_proprio = true;
  cfg.policy.lowdim_fourier = 3;
  expect_same_training(store, segments, 3, cfg, 1e-5);
}

// train.ema in the stack: per-skill averages, validated, selected and saved as run_unit's WeightAverage.
TEST(SkillStack, BatchedTrainingWithEmaGivesTheWeightsOfOneSkillAfterAnother) {
  std::vector<skills::Segment> segments;
  const DemoStore store = test::synthetic_store(2, 5, 24, 11, &segments);
  auto cfg = state_case();
  cfg.train.ema = 0.9;
  expect_same_training(store, segments, 3, cfg, 1e-5);
  cfg.train.val_fraction = 0;  // the last average kept
  expect_same_training(store, segments, 3, cfg, 1e-5);
}

TEST(SkillStack, SkillsSplitOverTwoThreadsGiveTheSameWeights) {
  std::vector<skills::Segment> segments;
  const DemoStore store = test::synthetic_store(2, 5, 24, 11, &segments);
  auto cfg = state_case();
  cfg.train.skill_workers = 2;  // two stacks, each trained by its own thread
  expect_same_training(store, segments, 3, cfg, 1e-5);
}

TEST(SkillStack, BatchedTrainingGivesTheWeightsOfOneSkillAfterAnotherRgb) {
  std::vector<skills::Segment> segments;
  const DemoStore store = rgb_store(&segments);
  auto cfg = test::tiny_config();
  cfg.policy.modality = policy::Modality::rgb;
  cfg.policy.encoder = "slim";
  cfg.policy.keypoints = 8;
  cfg.policy.transformer.dropout = 0.1;
  cfg.train.lowdim_noise = 0.1;
  cfg.train.shift = 2;
  cfg.train.batch_size = 8;
  cfg.train.val_fraction = 0.34;
  cfg.train.eval_every = 2;
  cfg.train.skill_epochs = 6;  // a few dozen steps per skill (see the state case for why not more)
  // 2e-5: the largest weight difference is 1.02e-5 on an AMD EPYC with AVX-512 (the same at 5a17fa8,
  // before the rollout path was added) and was under 1e-5 on the previous machine: the convolutions'
  // kernels round differently per CPU.
  expect_same_training(store, segments, 3, cfg, 2e-5);
}

TEST(SkillStack, InterruptedBatchedTrainingResumesToTheSameWeights) {
  std::vector<skills::Segment> segments;
  const DemoStore store = test::synthetic_store(2, 4, 24, 11, &segments);
  auto cfg = test::tiny_config();
  cfg.train.ema = 0.95;  // the averages are checkpointed and resumed too
  cfg.policy.transformer.dropout = 0.1;
  cfg.train.lowdim_noise = 0.1;
  cfg.train.val_fraction = 0.25;
  cfg.train.eval_every = 2;
  cfg.train.skill_epochs = 12;
  cfg.train.skill_training = "batched";
  lotus::test::TempDir whole, cut;
  TrainOptions o;
  o.seed = 4;
  auto full = train_skills(store, segments, 3, whole.path(), cfg, o);
  TrainOptions killed = o;
  killed.after_skill_step = [](int64_t step) {
    if (step == 23) throw Error("killed");
  };
  EXPECT_THROW(train_skills(store, segments, 3, cut.path(), cfg, killed), Error);
  int checkpoints = 0;
  for (int k = 0; k < 3; ++k) checkpoints += fs::exists(cut / ("skill_" + std::to_string(k)) / "state.pt");
  EXPECT_GE(checkpoints, 2);
  auto resumed = train_skills(store, segments, 3, cut.path(), cfg, o);
  for (size_t k = 0; k < full.size(); ++k) {
    SCOPED_TRACE(full[k].unit);
    EXPECT_TRUE(resumed[k].resumed);
    EXPECT_EQ(resumed[k].best_epoch, full[k].best_epoch);
    // To float rounding, not bit for bit: after the resume a skill shares its steps with other
    // skills at other points of their epochs (other padding, another slot), and a reduction over
    // a slot's rows may round differently.
    EXPECT_NEAR(resumed[k].train_loss, full[k].train_loss, 1e-6 * std::max(1.0, std::abs(full[k].train_loss)));
    EXPECT_LE(weight_difference(whole / full[k].unit, cut / full[k].unit), 1e-6);
  }
  // The finished stage is skipped as a whole.
  auto again = train_skills(store, segments, 3, cut.path(), cfg, o);
  for (const auto& r : again) EXPECT_EQ(r.action, "skipped (done)");
}

// A first stage of skills 0 and 1 (skill 2's data unused) trained into `first`, and the options of
// the next stage, which fine-tunes them.
struct FirstStage {
  std::vector<skills::Segment> segments;
  DemoStore store;
  LotusConfig cfg = test::tiny_config();
  lotus::test::TempDir first;
  TrainOptions next;
  explicit FirstStage(int skill_epochs) : store(test::synthetic_store(2, 4, 24, 11, &segments)) {
    cfg.train.skill_epochs = skill_epochs;
    TrainOptions o;
    o.seed = 2;
    train_skills(store, segments, 2, first.path(), cfg, o);
    next.seed = 3;
    next.previous = first.path();
  }
};

TEST(SkillStack, FineTunedAndNewSkillsTrainTogether) {
  FirstStage f(6);
  const auto& [segments, store, unused_cfg, first, next] = f;
  auto cfg = f.cfg;
  cfg.train.finetune_lr = 1e-4;
  lotus::test::TempDir seq, bat;
  cfg.train.skill_training = "sequential";
  auto rs = train_skills(store, segments, 3, seq.path(), cfg, next);
  cfg.train.skill_training = "batched";
  auto rb = train_skills(store, segments, 3, bat.path(), cfg, next);
  ASSERT_EQ(rb.size(), 3u);
  EXPECT_EQ(rb[0].action, "fine-tuned");
  EXPECT_EQ(rb[1].action, "fine-tuned");
  EXPECT_EQ(rb[2].action, "trained");
  for (size_t k = 0; k < 3; ++k) EXPECT_LE(weight_difference(seq / rs[k].unit, bat / rb[k].unit), 1e-5) << k;
}

// train.skill_finetune_lr replaces train.finetune_lr for the skills alone, on both paths: skills
// fine-tuned with (finetune_lr 1e-3, skill_finetune_lr 1e-4) match those fine-tuned with finetune_lr
// 1e-4, and differ from those fine-tuned at 1e-3.
TEST(SkillStack, SkillFineTuneRateAppliesToTheSkills) {
  FirstStage f(4);
  const auto& [segments, store, unused_cfg, first, next] = f;
  auto cfg = f.cfg;
  for (const char* path : {"sequential", "batched"}) {
    SCOPED_TRACE(path);
    cfg.train.skill_training = path;
    lotus::test::TempDir low, split, high;
    cfg.train.finetune_lr = 1e-4;
    cfg.train.skill_finetune_lr = 0;
    train_skills(store, segments, 2, low.path(), cfg, next);
    cfg.train.finetune_lr = 1e-3;
    cfg.train.skill_finetune_lr = 1e-4;
    train_skills(store, segments, 2, split.path(), cfg, next);
    cfg.train.skill_finetune_lr = 0;
    train_skills(store, segments, 2, high.path(), cfg, next);
    for (const char* unit : {"skill_0", "skill_1"}) {
      EXPECT_LE(weight_difference(low / unit, split / unit), 1e-7) << unit;
      EXPECT_GT(weight_difference(high / unit, split / unit), 1e-4) << unit;
    }
  }
}

}  // namespace
}  // namespace lotus::policy
