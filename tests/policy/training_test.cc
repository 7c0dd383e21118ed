// Training loops on small in-memory data: the skill NLL falls well below its start, the
// meta-controller reaches near-perfect skill-id accuracy, an interrupted unit resumes to the
// same weights, fine-tuning copies untouched skills, train.windows_rule bounds an epoch at one
// pass, and the trained policy runs batched.
#include "lotus/policy/training.h"

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <tuple>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/policy/rollout.h"
#include "policy/training_loop.h"
#include "policy_test_util.h"
#include "support/test_support.h"

namespace lotus::policy {
namespace {

namespace fs = std::filesystem;

TEST(Augment, OneDrawPerSampleSharedByAllItsImages) {
  torch::manual_seed(0);
  auto base = torch::rand({2, 1, 3, 16, 16});
  auto imgs = base.expand({2, 5, 3, 16, 16}).contiguous();
  Rng rng(4);
  auto out = augment_images(imgs, 2, 0.3, 1.0, rng);
  ASSERT_EQ(out.sizes(), imgs.sizes());
  for (int m = 1; m < 5; ++m) EXPECT_TRUE(torch::equal(out[0][m], out[0][0])) << m;
  EXPECT_FALSE(torch::allclose(out[0][0], imgs[0][0]));
  EXPECT_GE(out.min().item<float>(), 0.0f);
  EXPECT_LE(out.max().item<float>(), 1.0f);
  // Shift only: the output is a translated crop of the replicate-padded input.
  Rng r2(5);
  auto sh = augment_images(imgs, 2, 0.0, 0.0, r2);
  namespace F = torch::nn::functional;
  auto padded = F::pad(imgs[0], F::PadFuncOptions({2, 2, 2, 2}).mode(torch::kReplicate));
  bool found = false;
  for (int oy = 0; oy <= 4 && !found; ++oy)
    for (int ox = 0; ox <= 4 && !found; ++ox) found = torch::equal(sh[0], padded.narrow(2, oy, 16).narrow(3, ox, 16));
  EXPECT_TRUE(found);
}

struct Trained {
  lotus::test::TempDir dir;
  DemoStore store;
  std::vector<skills::Segment> segments;
  std::vector<UnitReport> skills;
  UnitReport meta;
};

// Trains skills and meta-controller once for the tests below.
Trained& trained() {
  static Trained* t = [] {
    auto* t = new Trained;
    t->store = test::synthetic_store(2, 4, 24, 11, &t->segments);
    auto cfg = test::tiny_config();
    cfg.train.skill_epochs = 25;
    cfg.train.meta_epochs = 30;
    TrainOptions o;
    o.seed = 5;
    t->skills = train_skills(t->store, t->segments, 3, t->dir.path(), cfg, o);
    t->meta = train_meta(t->store, t->segments, 3, t->dir.path(), cfg, o);
    return t;
  }();
  return *t;
}

TEST(TrainSkills, NegativeLogLikelihoodFallsWellBelowItsStart) {
  auto& t = trained();
  ASSERT_EQ(t.skills.size(), 3u);
  for (const auto& r : t.skills) {
    EXPECT_EQ(r.action, "trained");
    EXPECT_GT(r.train_windows, 0);
    EXPECT_LT(r.train_loss, r.first_loss - 4.0) << r.unit << ": first " << r.first_loss << " last " << r.train_loss;
    EXPECT_TRUE(fs::exists(t.dir / r.unit / "model.pt"));
    EXPECT_TRUE(fs::exists(t.dir / r.unit / "done.json"));
    EXPECT_FALSE(fs::exists(t.dir / r.unit / "state.pt"));
  }
  EXPECT_EQ(count_skills(t.dir.path()), 3);
}

TEST(TrainMeta, SkillIdAccuracyNearPerfectOnTrainingWindows) {
  auto& t = trained();
  EXPECT_GE(t.meta.accuracy, 0.95) << "loss " << t.meta.first_loss << " -> " << t.meta.train_loss;
  EXPECT_LT(t.meta.train_loss, t.meta.first_loss);
}

TEST(TrainSkills, FinishedUnitsAreSkippedAndUntouchedSkillsCopied) {
  auto& t = trained();
  auto cfg = test::tiny_config();
  cfg.train.skill_epochs = 2;
  TrainOptions o;
  o.seed = 6;
  o.previous = t.dir.path();
  o.train_only = {1};
  lotus::test::TempDir next;
  auto r = train_skills(t.store, t.segments, 3, next.path(), cfg, o);
  EXPECT_EQ(r[0].action, "copied");
  EXPECT_EQ(r[1].action, "fine-tuned");
  EXPECT_EQ(r[2].action, "copied");
  EXPECT_EQ(files::read_text(t.dir / "skill_0" / "model.pt"), files::read_text(next / "skill_0" / "model.pt"));
  auto again = train_skills(t.store, t.segments, 3, next.path(), cfg, o);
  EXPECT_EQ(again[1].action, "skipped (done)");
  // A skill with neither data nor previous weights cannot be built.
  lotus::test::TempDir fresh;
  TrainOptions none;
  EXPECT_THROW(train_skills(t.store, t.segments, 4, fresh.path(), cfg, none), Error);
}

TEST(RunUnit, InterruptedTrainingResumesToTheSameWeights) {
  torch::manual_seed(0);
  auto data = torch::randn({64, 5});
  auto target = data.matmul(torch::randn({5, 1}));
  TrainConfig cfg;
  cfg.batch_size = 8;
  cfg.lr = 1e-2;
  cfg.lr_min = 1e-3;
  cfg.val_fraction = 0;
  auto make_unit = [&](torch::nn::Linear& lin, const fs::path& dir, int* fail_after) {
    TrainUnit u;
    u.name = "unit";
    u.dir = dir;
    u.module = lin.ptr().get();
    u.epochs = 5;
    u.train_windows = 64;
    u.seed = 9;
    u.loss = [&, fail_after](const torch::Tensor& ids, bool, Rng& rng) {
      if (fail_after && (*fail_after)-- == 0) throw Error("killed");
      auto noise = torch::randn({ids.size(0), 1}) * 0.01 + rng.uniform() * 1e-3;  // both generators in play
      return torch::mse_loss(lin->forward(data.index_select(0, ids)), target.index_select(0, ids) + noise);
    };
    return u;
  };
  for (double ema : {0.0, 0.9}) {  // with train.ema the average is checkpointed and resumed too
    SCOPED_TRACE(ema);
    cfg.ema = ema;
    lotus::test::TempDir a, b;
    torch::manual_seed(3);
    torch::nn::Linear la(5, 1);
    run_unit(make_unit(la, a.path(), nullptr), cfg, "trained");
    torch::manual_seed(3);
    torch::nn::Linear lb(5, 1);  // the same initial weights
    int fail_after = 8 * 2 + 3;  // dies inside epoch 3, after epochs 1-2 were checkpointed
    EXPECT_THROW(run_unit(make_unit(lb, b.path(), &fail_after), cfg, "trained"), Error);
    EXPECT_TRUE(fs::exists(b / "state.pt"));
    EXPECT_FALSE(fs::exists(b / "done.json"));
    torch::nn::Linear lc(5, 1);  // a fresh process: weights come from state.pt
    auto r = run_unit(make_unit(lc, b.path(), nullptr), cfg, "trained");
    EXPECT_TRUE(r.resumed);
    EXPECT_TRUE(torch::equal(la->weight, lc->weight));
    EXPECT_TRUE(torch::equal(la->bias, lc->bias));
  }
}

// train.ema: the average follows min(decay, (1 + n) / (10 + n)) at the n-th update, covers the
// floating buffers (not integer ones), and swap() exchanges it with the live weights.
TEST(WeightAverage, FollowsTheWarmedUpDecayAndSwaps) {
  torch::nn::BatchNorm1d bn(2);
  const double decay = 0.5;
  WeightAverage avg(*bn, decay);
  ASSERT_TRUE(avg.on());
  torch::NoGradGuard ng;
  double expect_w = 1.0, expect_mean = 0.0;  // BatchNorm's initial weight and running mean
  for (int n = 0; n < 6; ++n) {
    const double w = 2.0 + n, m = -1.0 * n;
    bn->weight.fill_(w);
    bn->running_mean.fill_(m);
    bn->num_batches_tracked.fill_(100 + n);
    avg.update();
    const double d = std::min(decay, (1.0 + n) / (10.0 + n));
    expect_w = d * expect_w + (1 - d) * w;
    expect_mean = d * expect_mean + (1 - d) * m;
  }
  avg.swap();
  EXPECT_NEAR(bn->weight[0].item<double>(), expect_w, 1e-6);
  EXPECT_NEAR(bn->running_mean[1].item<double>(), expect_mean, 1e-6);
  EXPECT_EQ(bn->num_batches_tracked.item<int64_t>(), 105);  // integer buffers are not averaged
  avg.swap();
  EXPECT_EQ(bn->weight[0].item<double>(), 7.0);
  EXPECT_EQ(bn->running_mean[0].item<double>(), -5.0);
  WeightAverage off(*bn, 0.0);
  EXPECT_FALSE(off.on());
  off.update();
  off.swap();
  EXPECT_EQ(bn->weight[0].item<double>(), 7.0);
}

// A unit training `lin` on the squared output over the rows of `data` (one window per row), with
// `seen` told the window ids of every batch.
TrainUnit linear_unit(const fs::path& dir, torch::nn::Linear& lin, const torch::Tensor& data, int epochs,
                      std::function<void(const torch::Tensor&)> seen = {}) {
  TrainUnit u;
  u.name = "unit";
  u.dir = dir;
  u.module = lin.ptr().get();
  u.epochs = epochs;
  u.train_windows = data.size(0);
  u.seed = 1;
  u.loss = [lin, data, seen](const torch::Tensor& ids, bool, Rng&) mutable {
    if (seen) seen(ids);
    return lin->forward(data.index_select(0, ids)).pow(2).mean();
  };
  return u;
}

// A truncated state.pt of an unfinished unit (a kill while a disk filled up, a copy cut short)
// gave a LibTorch stream error and blocked every resume; the unit now starts again from its first
// epoch and ends as an uninterrupted one.
TEST(RunUnit, AnUnreadableCheckpointRestartsTheUnit) {
  TrainConfig cfg;
  cfg.batch_size = 4;
  cfg.windows_per_epoch = 0;
  cfg.val_fraction = 0;
  torch::manual_seed(3);
  auto data = torch::randn({16, 3});
  torch::nn::Linear init(3, 1);
  auto train = [&](const fs::path& dir) {
    torch::nn::Linear lin(3, 1);
    {
      torch::NoGradGuard g;
      lin->weight.copy_(init->weight);
      lin->bias.copy_(init->bias);
    }
    TrainUnit u = linear_unit(dir, lin, data, 3);
    UnitReport r = run_unit(u, cfg, "trained");
    return std::make_pair(r, lin->weight.detach().clone());
  };
  lotus::test::TempDir a, b;
  auto [ra, wa] = train(a.path());
  ASSERT_TRUE(fs::exists(a / "model.pt"));
  const std::string bytes = files::read_text(a / "model.pt");
  files::write_text_atomic(b / "state.pt", bytes.substr(0, bytes.size() / 2));  // a torch archive cut in half
  auto [rb, wb] = train(b.path());
  EXPECT_FALSE(rb.resumed);
  EXPECT_EQ(rb.epochs, 3);
  EXPECT_TRUE(torch::equal(wa, wb)) << wa << wb;
  EXPECT_EQ(ra.train_loss, rb.train_loss);
}

// train.windows_per_epoch with train.windows_rule: "fixed" draws that many windows every epoch
// (repeating a small training set), "at_most" never more than one pass over it, "at_least" one pass
// over a large set and that many windows of a small one.
TEST(RunUnit, WindowsRuleFixedRepeatsSmallSetsAtMostDoesNotAtLeastFloors) {
  auto drawn = [](const std::string& rule, int64_t train_windows) {
    torch::manual_seed(0);
    torch::nn::Linear lin(3, 1);
    auto data = torch::randn({train_windows, 3});
    std::map<int64_t, int> seen;
    TrainConfig cfg;
    cfg.batch_size = 8;
    cfg.val_fraction = 0;
    cfg.windows_per_epoch = 32;
    cfg.windows_rule = rule;
    lotus::test::TempDir dir;
    TrainUnit u = linear_unit(dir.path(), lin, data, 2, [&](const torch::Tensor& ids) {
      for (int64_t i = 0; i < ids.size(0); ++i) seen[ids[i].item<int64_t>()]++;
    });
    run_unit(u, cfg, "trained");
    return seen;
  };
  auto total = [](const std::map<int64_t, int>& m) {
    int n = 0;
    for (const auto& [id, c] : m) n += c;
    return n;
  };
  // 10 windows: fixed draws 32 per epoch (each window 6-7 times over 2 epochs), at_most 10 per epoch.
  auto fixed = drawn("fixed", 10), at_most = drawn("at_most", 10);
  EXPECT_EQ(total(fixed), 64);
  EXPECT_EQ(total(at_most), 20);
  ASSERT_EQ(at_most.size(), 10u);
  for (const auto& [id, c] : at_most) EXPECT_EQ(c, 2) << "window " << id;
  // 100 windows: both draw 32 per epoch.
  EXPECT_EQ(total(drawn("fixed", 100)), 64);
  EXPECT_EQ(total(drawn("at_most", 100)), 64);
  // at_least: 10 windows are repeated up to 32 per epoch (whole shuffled passes, then part of one);
  // 100 windows are one pass each epoch, every window once.
  auto small = drawn("at_least", 10), large = drawn("at_least", 100);
  EXPECT_EQ(total(small), 64);
  ASSERT_EQ(small.size(), 10u);
  for (const auto& [id, c] : small) EXPECT_TRUE(c == 6 || c == 7) << "window " << id << ": " << c;
  EXPECT_EQ(total(large), 200);
  ASSERT_EQ(large.size(), 100u);
  for (const auto& [id, c] : large) EXPECT_EQ(c, 2) << "window " << id;
}

// at_least is a floor on the stage: a unit that is part of a smaller stage (a skill's partition)
// repeats its windows by the stage's factor, not up to the floor by itself; a stage at or above the
// floor is one pass for every unit.
TEST(RunUnit, AtLeastScalesEveryUnitOfASmallStageByTheSameFactor) {
  TrainConfig cfg;
  cfg.windows_per_epoch = 32;
  cfg.windows_rule = "at_least";
  EXPECT_EQ(cfg.epoch_windows(10), 32);      // the unit is the stage
  EXPECT_EQ(cfg.epoch_windows(10, 20), 16);  // half of a 20-window stage: half of the floor
  EXPECT_EQ(cfg.epoch_windows(7, 20), 12);   // 7 x 32 / 20 = 11.2, rounded up
  EXPECT_EQ(cfg.epoch_windows(10, 40), 10);  // the stage is above the floor: one pass
  EXPECT_EQ(cfg.epoch_windows(100, 100), 100);
  cfg.windows_rule = "at_most";
  EXPECT_EQ(cfg.epoch_windows(10, 20), 10);  // the other rules ignore the stage
  cfg.windows_rule = "fixed";
  EXPECT_EQ(cfg.epoch_windows(10, 20), 32);
}

// One epoch's order: whole shuffled passes, the last one cut; the same draws for the same Rng.
TEST(RunUnit, EpochOrderIsWholeShuffledPassesThenPartOfOne) {
  Rng a(3), b(3);
  const auto o = epoch_order(10, 32, a);
  ASSERT_EQ(o.size(), 32u);
  for (int pass = 0; pass < 3; ++pass) {
    std::set<int64_t> ids(o.begin() + 10 * pass, o.begin() + 10 * (pass + 1));
    EXPECT_EQ(ids.size(), 10u) << "pass " << pass;
    EXPECT_EQ(*ids.begin(), 0);
    EXPECT_EQ(*ids.rbegin(), 9);
  }
  EXPECT_EQ(epoch_order(10, 32, b), o);
  EXPECT_NE(std::vector<int64_t>(o.begin(), o.begin() + 10), std::vector<int64_t>(o.begin() + 10, o.begin() + 20));
  EXPECT_EQ(epoch_order(10, 4, a).size(), 4u);
  EXPECT_TRUE(epoch_order(0, 8, a).empty());
}

// train.new_share: every batch is round(share x batch) new-task windows (whole shuffled passes over
// them), then replayed ones (passes over those); the last batch is cut; without both kinds, or with
// share 0, the order is the unmixed one (the same draws).
TEST(RunUnit, NewShareFillsEveryBatchWithThatShareOfNewWindows) {
  std::vector<uint8_t> fresh(10, 0);
  fresh[2] = fresh[5] = fresh[9] = 1;
  const WindowMix mix{&fresh, 0.5, 8};
  ASSERT_TRUE(mix.on(10));
  Rng a(3), b(3);
  const auto o = epoch_order(10, 30, a, mix);
  ASSERT_EQ(o.size(), 30u);
  std::map<int64_t, int> count;
  for (size_t i = 0; i < o.size(); ++i) {
    const size_t in_batch = i % 8;
    // 4 new then 4 replayed per batch; the cut last batch (6): 4 new, 2 replayed.
    EXPECT_EQ(fresh[static_cast<size_t>(o[i])] == 1, in_batch < 4) << "position " << i;
    count[o[i]]++;
  }
  // 16 new draws over 3 windows (passes of 3: 6/5/5), 14 replayed over 7 (2 each).
  for (int64_t id : {2, 5, 9}) EXPECT_TRUE(count[id] == 5 || count[id] == 6) << id << ": " << count[id];
  EXPECT_EQ(count[2] + count[5] + count[9], 16);
  for (int64_t id : {0, 1, 3, 4, 6, 7, 8}) EXPECT_EQ(count[id], 2) << id;
  // The first 3 new draws are one whole pass.
  std::set<int64_t> first_pass{o[0], o[1], o[2]};
  EXPECT_EQ(first_pass, (std::set<int64_t>{2, 5, 9}));
  EXPECT_EQ(epoch_order(10, 30, b, mix), o);
  // A share rounds to at least one window of each kind per batch.
  const auto tiny = epoch_order(10, 8, a, WindowMix{&fresh, 0.01, 8});
  EXPECT_EQ(std::count_if(tiny.begin(), tiny.end(), [&](int64_t id) { return fresh[size_t(id)] == 1; }), 1);
  const auto most = epoch_order(10, 8, a, WindowMix{&fresh, 1.0, 8});
  EXPECT_EQ(std::count_if(most.begin(), most.end(), [&](int64_t id) { return fresh[size_t(id)] == 1; }), 7);
  // Off: share 0, every window new, none new, flags of another unit: the unmixed order.
  std::vector<uint8_t> all(10, 1), none(10, 0), other(9, 1);
  for (const WindowMix& off : {WindowMix{&fresh, 0.0, 8}, WindowMix{&all, 0.5, 8}, WindowMix{&none, 0.5, 8},
                               WindowMix{&other, 0.5, 8}, WindowMix{nullptr, 0.5, 8}}) {
    EXPECT_FALSE(off.on(10));
    Rng c(3), d(3);
    EXPECT_EQ(epoch_order(10, 30, c, off), epoch_order(10, 30, d));
  }
}

// run_unit draws its batches by the unit's new-window flags.
TEST(RunUnit, NewShareReachesEveryBatchOfTheLoop) {
  torch::manual_seed(0);
  torch::nn::Linear lin(3, 1);
  auto data = torch::randn({40, 3});
  TrainConfig cfg;
  cfg.batch_size = 8;
  cfg.val_fraction = 0;
  cfg.new_share = 0.25;
  lotus::test::TempDir dir;
  std::vector<int64_t> per_batch;
  TrainUnit u = linear_unit(dir.path(), lin, data, 2, [&](const torch::Tensor& ids) {
    int64_t n = 0;
    for (int64_t i = 0; i < ids.size(0); ++i) n += ids[i].item<int64_t>() >= 36;
    per_batch.push_back(n);
  });
  u.new_windows.assign(40, 0);
  std::fill(u.new_windows.begin() + 36, u.new_windows.end(), 1);  // 4 of 40: 10% in proportion
  run_unit(u, cfg, "trained");
  ASSERT_EQ(per_batch.size(), 10u);
  for (int64_t n : per_batch) EXPECT_EQ(n, 2);  // 0.25 x 8
}

// train_skills and train_flat mix exactly the networks whose windows hold both the new tasks
// (TrainOptions::new_tasks) and others: here skill 2 (both tasks) and the flat policy; skills 0 and
// 1 (one task each) and every network when both tasks are new train as without the mix.
TEST(TrainSkills, NewShareMixesOnlyNetworksWithNewAndReplayedWindows) {
  auto& t = trained();
  auto weights = [&](const fs::path& f) {
    const bool flat = f.filename() == "flat";
    std::vector<torch::Tensor> ps;
    if (flat)
      ps = load_trained<FlatPolicy>(f, torch::kCPU)->parameters();
    else
      ps = load_trained<SkillPolicy>(f, torch::kCPU)->parameters();
    return torch::cat([&] {
      std::vector<torch::Tensor> v;
      for (auto& p : ps) v.push_back(p.detach().reshape({-1}));
      return v;
    }());
  };
  auto same = [](const torch::Tensor& a, const torch::Tensor& b) { return torch::equal(a, b); };
  auto run = [&](double share, std::vector<std::string> new_tasks, const fs::path& out) {
    auto cfg = test::tiny_config();
    cfg.train.skill_epochs = 2;
    cfg.train.flat_epochs = 2;
    cfg.train.new_share = share;
    TrainOptions o;
    o.seed = 8;
    o.new_tasks = std::move(new_tasks);
    train_skills(t.store, t.segments, 3, out, cfg, o);
    train_flat(t.store, out, cfg, o);
  };
  lotus::test::TempDir plain, mixed, both;
  run(0.0, {}, plain.path());
  run(0.5, {"task1"}, mixed.path());
  run(0.5, {"task0", "task1"}, both.path());
  for (const char* unit : {"skill_0", "skill_1", "skill_2", "flat"}) {
    const bool mixes = std::string(unit) == "skill_2" || std::string(unit) == "flat";
    EXPECT_EQ(!same(weights(mixed / unit), weights(plain / unit)), mixes) << unit;
    EXPECT_TRUE(same(weights(both / unit), weights(plain / unit))) << unit;
  }
}

// The steps of one epoch of train_skills on the trained() fixture's 3 skills, all in one stack (so
// after_skill_step sees every step), with the given windows_per_epoch / windows_rule / skill_floor.
int64_t one_epoch_skill_steps(const std::string& rule, int per_epoch, int skill_floor,
                              std::vector<UnitReport>* reports = nullptr) {
  auto& t = trained();
  auto cfg = test::tiny_config();
  cfg.train.skill_epochs = 1;
  cfg.train.skill_workers = 1;
  cfg.train.windows_rule = rule;
  cfg.train.windows_per_epoch = per_epoch;
  cfg.train.skill_floor = skill_floor;
  TrainOptions o;
  o.seed = 7;
  int64_t n = 0;
  o.after_skill_step = [&](int64_t) { ++n; };
  lotus::test::TempDir out;
  auto rs = train_skills(t.store, t.segments, 3, out.path(), cfg, o);
  if (reports) *reports = rs;
  return n;
}

// train_skills gives every skill the stage's factor: the batched stack runs as many steps as its
// largest skill needs at windows_per_epoch / (the stage's windows) repeats.
TEST(TrainSkills, AtLeastFloorRepeatsEverySkillByTheStagesFactor) {
  auto& t = trained();
  auto cfg = test::tiny_config();
  ASSERT_EQ(cfg.train.val_fraction, 0.0);
  const int64_t stage = demo_windows(t.store, cfg.policy.history, 1).size();
  const int64_t bs = cfg.train.batch_size;
  std::vector<UnitReport> floored;
  const int64_t base = one_epoch_skill_steps("at_least", 0, 0);
  const int64_t more = one_epoch_skill_steps("at_least", static_cast<int>(3 * stage), 0, &floored);
  int64_t want_base = 0, want_more = 0;
  for (const auto& r : floored) {
    want_base = std::max<int64_t>(want_base, (r.train_windows + bs - 1) / bs);
    want_more = std::max<int64_t>(want_more, (3 * r.train_windows + bs - 1) / bs);
  }
  EXPECT_EQ(base, want_base);
  EXPECT_EQ(more, want_more);
  EXPECT_GT(more, 2 * base);
  // A floor below the stage's windows leaves every skill at one pass.
  EXPECT_EQ(one_epoch_skill_steps("at_least", static_cast<int>(stage / 2), 0), base);
}

// train.skill_floor: the at_least floor on the skill policies alone, whatever windows_rule the other
// networks use: the same steps as windows_rule = at_least with that floor.
TEST(TrainSkills, SkillFloorIsTheAtLeastFloorOnTheSkillsOnly) {
  auto& t = trained();
  auto cfg = test::tiny_config();
  const int stage = static_cast<int>(demo_windows(t.store, cfg.policy.history, 1).size());
  const int64_t floored = one_epoch_skill_steps("at_least", 3 * stage, 0);
  EXPECT_EQ(one_epoch_skill_steps("fixed", 0, 3 * stage), floored);
  EXPECT_EQ(one_epoch_skill_steps("fixed", 32, 3 * stage), floored);  // the skills' floor replaces a fixed epoch
  EXPECT_GT(floored, 2 * one_epoch_skill_steps("fixed", 0, 0));
}

// train.skill_selection = last: no held-out demos for the skills (more training windows), no validation,
// the last epoch kept; loss keeps the epoch of the lowest validation loss.
TEST(TrainSkills, SkillSelectionLastTrainsOnEveryDemoAndKeepsTheLastEpoch) {
  auto& t = trained();
  auto run = [&](const std::string& selection) {
    auto cfg = test::tiny_config();
    cfg.train.skill_epochs = 4;
    cfg.train.eval_every = 1;
    cfg.train.val_fraction = 0.5;
    cfg.train.skill_selection = selection;
    TrainOptions o;
    o.seed = 7;
    lotus::test::TempDir out;
    return train_skills(t.store, t.segments, 3, out.path(), cfg, o);
  };
  const auto by_loss = run("loss"), last = run("last");
  ASSERT_EQ(by_loss.size(), last.size());
  for (size_t k = 0; k < last.size(); ++k) {
    EXPECT_EQ(by_loss[k].selection, "loss") << k;
    EXPECT_TRUE(std::isfinite(by_loss[k].val_loss)) << k;
    EXPECT_EQ(last[k].selection, "last") << k;
    EXPECT_EQ(last[k].best_epoch, 4) << k;
    EXPECT_GT(last[k].train_windows, by_loss[k].train_windows) << k;
  }
}

// train.finetune_lr: a unit fine-tuned from the previous stage restarts its cosine schedule at
// finetune_lr (the paper's 1e-4) instead of lr, and ends at lr_min scaled alike.
TEST(RunUnit, FineTunedUnitsUseTheFineTuneLearningRate) {
  TrainConfig cfg;
  cfg.lr = 1e-3;
  cfg.lr_min = 1e-4;
  cfg.finetune_lr = 1e-4;
  EXPECT_DOUBLE_EQ(epoch_lr(cfg, false, 0, 10), 1e-3);
  EXPECT_DOUBLE_EQ(epoch_lr(cfg, true, 0, 10), 1e-4);
  EXPECT_NEAR(epoch_lr(cfg, false, 5, 10), 0.5 * (1e-3 + 1e-4), 1e-12);
  EXPECT_NEAR(epoch_lr(cfg, true, 5, 10), 0.5 * (1e-4 + 1e-5), 1e-12);
  cfg.finetune_lr = 0;  // 0: the same schedule as from scratch
  EXPECT_DOUBLE_EQ(epoch_lr(cfg, true, 0, 10), 1e-3);
  cfg.finetune_lr = 1e-4;
  // One AdamW step moves every weight by about the learning rate: 10x less when fine-tuning.
  auto step = [&](bool finetune) {
    torch::manual_seed(0);
    torch::nn::Linear lin(3, 1);
    auto before = lin->weight.detach().clone();
    auto data = torch::randn({8, 3});
    cfg.batch_size = 8;
    cfg.val_fraction = 0;
    cfg.weight_decay = 0;
    lotus::test::TempDir dir;
    TrainUnit u = linear_unit(dir.path(), lin, data, 1);
    u.finetune = finetune;
    run_unit(u, cfg, "trained");
    return (lin->weight.detach() - before).abs().max().item<double>();
  };
  const double scratch = step(false), tuned = step(true);
  EXPECT_NEAR(scratch, 1e-3, 1e-4);
  EXPECT_NEAR(tuned, 1e-4, 1e-5);
}

TEST(Rollout, HierarchicalPolicyActsPerEnvironment) {
  auto& t = trained();
  auto cfg = test::tiny_config();
  auto pi = load_hierarchical_policy(t.dir.path(), cfg, 3, 1);
  const int envs = 5;
  pi->reset(envs);
  EXPECT_EQ(pi->current_skills(), std::vector<int>(envs, -1));
  std::vector<sim::Observation> obs(envs);
  for (int step = 0; step < 12; ++step) {
    for (int e = 0; e < envs; ++e) {
      // Env e replays demo e of the store (task 0 demos 0-3, then task 1 demo 0).
      const auto& d = t.store.demos[size_t(e)];
      const int64_t f = d.offset + std::min(step * 2, d.length - 1);
      auto& o = obs[size_t(e)];
      o.joint_states.assign(t.store.proprio.begin() + f * 3, t.store.proprio.begin() + f * 3 + 1);
      o.gripper_states = {t.store.proprio[size_t(f * 3 + 1)], t.store.proprio[size_t(f * 3 + 2)]};
      o.object_states.assign(t.store.objects.begin() + f * 4, t.store.objects.begin() + f * 4 + 4);
    }
    auto a = pi->act(obs, step % 2 ? "open the drawer" : "open the drawer");
    ASSERT_EQ(a.size(), size_t(envs));
    for (const auto& act : a)
      for (double x : act) {
        EXPECT_GE(x, -1.0);
        EXPECT_LE(x, 1.0);
      }
    for (int k : pi->current_skills()) {
      EXPECT_GE(k, 0);
      EXPECT_LT(k, 3);
    }
  }
  std::vector<sim::Observation> wrong(envs + 1, obs[0]);
  EXPECT_THROW(pi->act(wrong, "open the drawer"), Error);
}

// eval.batch_skills: the batched rollout (every active skill in one call) gives the actions and
// skill choices of one call per skill, step by step on the same observations.
TEST(Rollout, BatchedSkillsActAsOneCallPerSkill) {
  auto& t = trained();
  auto cfg = test::tiny_config();
  cfg.eval.batch_skills = true;
  auto batched = load_hierarchical_policy(t.dir.path(), cfg, 3, 1);
  cfg.eval.batch_skills = false;
  auto single = load_hierarchical_policy(t.dir.path(), cfg, 3, 1);
  const int envs = 8;
  batched->reset(envs);
  single->reset(envs);
  std::vector<sim::Observation> obs(envs);
  int mixed_steps = 0;
  for (int step = 0; step < 30; ++step) {
    for (int e = 0; e < envs; ++e) {
      const auto& d = t.store.demos[size_t(e) % t.store.demos.size()];
      const int64_t f = d.offset + std::min<int64_t>((step * (e + 1)) % (d.length + 5), d.length - 1);
      auto& o = obs[size_t(e)];
      o.joint_states.assign(t.store.proprio.begin() + f * 3, t.store.proprio.begin() + f * 3 + 1);
      o.gripper_states = {t.store.proprio[size_t(f * 3 + 1)], t.store.proprio[size_t(f * 3 + 2)]};
      o.object_states.assign(t.store.objects.begin() + f * 4, t.store.objects.begin() + f * 4 + 4);
    }
    if (step == 17) {
      batched->reset_env(3);
      single->reset_env(3);
    }
    auto a = batched->act(obs, "open the drawer"), b = single->act(obs, "open the drawer");
    ASSERT_EQ(batched->current_skills(), single->current_skills()) << "step " << step;
    auto k = batched->current_skills();
    mixed_steps += std::set<int>(k.begin(), k.end()).size() > 1;
    for (int e = 0; e < envs; ++e)
      for (int i = 0; i < 7; ++i)
        EXPECT_NEAR(a[size_t(e)][size_t(i)], b[size_t(e)][size_t(i)], 1e-5) << "step " << step;
  }
  // the batched call had several skills at once on some steps
  EXPECT_GT(mixed_steps, 0);
}

// With train.ema and no validation, model.pt holds the average, not the last weights.
TEST(RunUnit, WithEmaTheModelIsTheAverage) {
  TrainConfig cfg;
  cfg.batch_size = 4;
  cfg.val_fraction = 0;
  cfg.lr = 1e-2;
  torch::manual_seed(3);
  auto data = torch::randn({16, 3});
  auto train = [&](double ema) {
    cfg.ema = ema;
    torch::manual_seed(4);
    torch::nn::Linear lin(3, 1);
    lotus::test::TempDir dir;
    std::vector<torch::Tensor> seen;  // the live weights at every step
    TrainUnit u = linear_unit(dir.path(), lin, data, 3,
                              [&](const torch::Tensor&) { seen.push_back(lin->weight.detach().clone()); });
    run_unit(u, cfg, "trained");
    torch::nn::Linear saved(3, 1);
    load_weights(*saved, dir / "model.pt", torch::kCPU);
    return std::make_tuple(saved->weight.detach().clone(), lin->weight.detach().clone(), seen);
  };
  auto [plain, plain_live, plain_seen] = train(0.0);
  auto [avg, avg_live, seen] = train(0.8);
  EXPECT_TRUE(torch::equal(plain, plain_live));
  EXPECT_TRUE(torch::equal(avg, avg_live));  // the module ends holding what model.pt holds
  ASSERT_EQ(seen.size(), plain_seen.size());
  for (size_t i = 0; i < seen.size(); ++i) EXPECT_TRUE(torch::equal(seen[i], plain_seen[i]));  // training unchanged
  // seen[k] are the weights before step k; the average of the weights after steps 1..N-1 plus the
  // last step's (the plain run's final weights): the same formula as WeightAverage.
  torch::Tensor expect = seen[0].clone();
  for (size_t n = 0; n < seen.size(); ++n) {
    const auto& after = n + 1 < seen.size() ? seen[n + 1] : plain;
    const double d = std::min(0.8, (1.0 + double(n)) / (10.0 + double(n)));
    expect = d * expect + (1 - d) * after;
  }
  EXPECT_LE((avg - expect).abs().max().item<double>(), 1e-6);
  EXPECT_GT((avg - plain).abs().max().item<double>(), 1e-4);
}

// train.selection = rollout: the scorer sees each candidate as <unit>/model.pt every select_every
// epochs and at the last; model.pt ends holding the best-scoring candidate (a tie: the later one),
// done.json the curve; a unit killed part-way resumes to the same curve and weights.
TEST(RunUnit, RolloutSelectionKeepsTheBestScoringEpoch) {
  TrainConfig cfg;
  cfg.batch_size = 4;
  cfg.val_fraction = 0;
  cfg.lr = 1e-2;
  cfg.selection = "rollout";
  cfg.select_every = 2;
  torch::manual_seed(3);
  auto data = torch::randn({16, 3});
  const std::map<int, double> score = {{2, 0.25}, {4, 0.75}, {6, 0.5}, {7, 0.75}};  // a tie at 4 and 7 keeps 7
  const std::map<int, double> peak = {{2, 0.25}, {4, 0.75}, {6, 0.5}, {7, 0.5}};
  auto train = [&](const fs::path& dir, const std::map<int, double>& scores, int kill_at,
                   std::map<int, torch::Tensor>* candidates) {
    torch::manual_seed(4);
    torch::nn::Linear lin(3, 1);
    TrainUnit u = linear_unit(dir, lin, data, 7);
    u.scorer = [&, dir, kill_at, candidates](int epoch) {
      if (epoch == kill_at) throw Error("killed");
      torch::nn::Linear seen(3, 1);
      load_weights(*seen, dir / "model.pt", torch::kCPU);
      if (candidates) (*candidates)[epoch] = seen->weight.detach().clone();
      return std::vector<TaskSuccess>{{"a", scores.at(epoch)}, {"b", scores.at(epoch)}};
    };
    return run_unit(u, cfg, "trained");
  };
  auto model = [](const fs::path& dir) {
    torch::nn::Linear m(3, 1);
    load_weights(*m, dir / "model.pt", torch::kCPU);
    return m->weight.detach().clone();
  };
  lotus::test::TempDir a, b, c;
  std::map<int, torch::Tensor> cand;
  UnitReport r = train(a.path(), score, -1, &cand);
  EXPECT_EQ(r.selection, "rollout");
  EXPECT_EQ(r.best_epoch, 7);
  EXPECT_DOUBLE_EQ(r.success, 0.75);
  ASSERT_EQ(r.curve.size(), 4u);
  EXPECT_EQ(r.curve[1].epoch, 4);
  EXPECT_EQ(r.curve[1].tasks.at(1).task, "b");
  EXPECT_TRUE(torch::equal(model(a.path()), cand.at(7)));
  EXPECT_FALSE(torch::equal(cand.at(4), cand.at(7)));
  EXPECT_FALSE(fs::exists(a / "best.pt"));
  EXPECT_FALSE(fs::exists(a / "selection.json"));
  UnitReport saved = report_from_json(config::read_json_file(a / "done.json"));
  EXPECT_EQ(saved.best_epoch, 7);
  ASSERT_EQ(saved.curve.size(), 4u);
  EXPECT_DOUBLE_EQ(saved.curve[2].success, 0.5);

  UnitReport rp = train(b.path(), peak, -1, nullptr);  // the peak at epoch 4 is kept, not the last epoch
  EXPECT_EQ(rp.best_epoch, 4);
  EXPECT_TRUE(torch::equal(model(b.path()), cand.at(4)));

  EXPECT_THROW(train(c.path(), peak, 6, nullptr), Error);  // killed at the third selection point
  EXPECT_TRUE(fs::exists(c / "best.pt"));
  UnitReport resumed = train(c.path(), peak, -1, nullptr);
  EXPECT_TRUE(resumed.resumed);
  EXPECT_EQ(resumed.best_epoch, 4);
  ASSERT_EQ(resumed.curve.size(), 4u);
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ(resumed.curve[i].epoch, rp.curve[i].epoch);
  EXPECT_TRUE(torch::equal(model(c.path()), cand.at(4)));
}

// policy.action_chunk: the targets of a frame are the next K actions of its demo, the last one
// repeated past the demo's end.
TEST(ActionChunk, TargetsAreTheNextKFramesCappedAtTheDemosEnd) {
  // Two demos: frames 0-3 and 4-8.
  auto last = torch::tensor(std::vector<int64_t>{3, 3, 3, 3, 8, 8, 8, 8, 8});
  auto idx = chunk_frames(torch::tensor(std::vector<int64_t>{0, 2, 3, 4, 7}), last, 3);
  const std::vector<int64_t> want{0, 1, 2, 2, 3, 3, 3, 3, 3, 4, 5, 6, 7, 8, 8};
  ASSERT_EQ(idx.sizes(), (std::vector<int64_t>{5, 3}));
  for (int64_t i = 0; i < 15; ++i) EXPECT_EQ(idx.reshape({-1})[i].item<int64_t>(), want[size_t(i)]) << i;
}

// Temporal ensembling: the action of step t is the mean of the predictions for t by the last K
// chunks (the newest chunk's first action, the one before's second, ...).
TEST(ActionChunk, EnsembleAveragesEveryPredictionOfTheCurrentStep) {
  const int k = 3;
  auto chunk = [&](double base) {  // action j of the chunk: base + j in every dimension
    std::vector<double> c;
    for (int j = 0; j < k; ++j)
      for (int d = 0; d < kActionDim; ++d) c.push_back(base + j);
    return c;
  };
  std::vector<std::vector<double>> c{chunk(10)};
  EXPECT_DOUBLE_EQ(ensemble_chunks(c, k)[0], 10);  // one prediction so far: its first action
  c.push_back(chunk(20));
  EXPECT_DOUBLE_EQ(ensemble_chunks(c, k)[3], (20 + 11) / 2.0);
  c.push_back(chunk(30));
  EXPECT_DOUBLE_EQ(ensemble_chunks(c, k)[6], (30 + 21 + 12) / 3.0);
  c.push_back(chunk(40));  // the oldest (10) no longer predicts this step
  EXPECT_DOUBLE_EQ(ensemble_chunks(c, k)[0], (40 + 31 + 22) / 3.0);
  EXPECT_THROW(ensemble_chunks({}, k), Error);
}

// A flat policy with chunks trains, saves and acts; skill policies refuse chunks.
TEST(ActionChunk, FlatPolicyTrainsAndActsWithChunks) {
  auto cfg = test::tiny_config();
  cfg.policy.action_chunk = 4;
  cfg.train.flat_epochs = 6;
  cfg.train.windows_per_epoch = 256;
  const DemoStore store = test::synthetic_store(2, 4, 24, 5);
  lotus::test::TempDir dir;
  const auto r = train_flat(store, dir.path(), cfg, TrainOptions{});
  EXPECT_LT(r.train_loss, r.first_loss - 5.0) << "the chunk NLL falls";
  auto pi = load_flat_policy(dir.path(), cfg, 1);
  const int envs = 3;
  pi->reset(envs);
  std::vector<sim::Observation> obs(envs);
  for (int step = 0; step < 6; ++step) {
    for (int e = 0; e < envs; ++e) {
      const auto& d = store.demos[size_t(e)];
      const int64_t f = d.offset + step;
      auto& o = obs[size_t(e)];
      o.joint_states.assign(store.proprio.begin() + f * 3, store.proprio.begin() + f * 3 + 1);
      o.gripper_states = {store.proprio[size_t(f * 3 + 1)], store.proprio[size_t(f * 3 + 2)]};
      o.object_states.assign(store.objects.begin() + f * 4, store.objects.begin() + f * 4 + 4);
    }
    const auto a = pi->act(obs, "open the drawer");
    ASSERT_EQ(a.size(), size_t(envs));
    for (const auto& act : a)
      for (double x : act) EXPECT_TRUE(std::isfinite(x) && x >= -1 && x <= 1);
  }
  NetSpec spec;
  spec.policy = cfg.policy;
  spec.proprio_dim = 3;
  spec.object_dim = 4;
  EXPECT_THROW(SkillPolicy{spec}, Error);
}

}  // namespace
}  // namespace lotus::policy
