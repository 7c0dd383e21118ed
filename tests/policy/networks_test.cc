// Shapes of every policy in every modality, save -> load identity, and the meta-controller's mask
// following the library size after a checkpoint reload.
#include "lotus/policy/networks.h"

#include <gtest/gtest.h>

#include <cmath>

#include "policy/training_loop.h"
#include "policy_test_util.h"
#include "support/test_support.h"

namespace lotus::policy {
namespace {

NetSpec spec_for(const std::string& name) {
  const Modality modality = modality_of(name);
  auto cfg = test::tiny_config();
  cfg.policy.modality = modality;
  cfg.policy.encoder = "slim";
  cfg.policy.keypoints = 4;
  NetSpec s;
  s.policy = cfg.policy;
  s.skill = cfg.skill;
  s.meta = cfg.meta;
  s.proprio_dim = 3;
  s.image_size = modality == Modality::rgb ? 32 : 0;
  s.object_dim = modality == Modality::state ? 4 : 0;
  s.feature_dim = modality == Modality::features ? 10 : 0;
  s.language_dim = 12;
  s.language_id = "test";
  return s;
}

StepBatch random_steps(const NetSpec& s, int64_t n) {
  StepBatch b;
  b.proprio = torch::randn({n, s.proprio_dim});
  if (s.policy.modality == Modality::rgb) {
    b.agentview = torch::rand({n, 3, s.image_size, s.image_size});
    b.eye_in_hand = torch::rand({n, 3, s.image_size, s.image_size});
  }
  if (s.policy.modality == Modality::state) b.objects = torch::randn({n, s.object_dim});
  if (s.policy.modality == Modality::features) b.features = torch::randn({n, s.feature_dim});
  return b;
}

class PerModality : public ::testing::TestWithParam<std::string> {};

TEST_P(PerModality, SkillPolicyShapes) {
  torch::manual_seed(0);
  auto s = spec_for(GetParam());
  SkillPolicy net(s);
  const int64_t b = 3, t = 4;
  auto tokens = net->encode_steps(random_steps(s, b * t));
  EXPECT_EQ(tokens.sizes(), (std::vector<int64_t>{b * t, s.policy.modality == Modality::rgb ? 3 : 2, 32}));
  auto omega = net->encode_subgoal(random_steps(s, b));
  EXPECT_EQ(omega.sizes(), (std::vector<int64_t>{b, 16}));
  auto p = net->forward(random_steps(s, b * t), random_steps(s, b), t);
  EXPECT_EQ(p.means.sizes(), (std::vector<int64_t>{b, t, 5, 7}));
  EXPECT_EQ(p.logits.sizes(), (std::vector<int64_t>{b, t, 5}));
  // decode_at (rollouts) gives the mixture of decode at the asked step of each row.
  net->eval();
  auto hist = tokens.view({b, t, tokens.size(1), 32});
  auto full = net->decode(hist, omega);
  auto at = torch::tensor(std::vector<int64_t>{3, 1, 0}, torch::kLong);
  auto one = net->decode_at(hist, omega, at);
  EXPECT_EQ(one.means.sizes(), (std::vector<int64_t>{b, 5, 7}));
  for (int64_t i = 0; i < b; ++i) {
    const int64_t k = at[i].item<int64_t>();
    EXPECT_TRUE(torch::allclose(one.means[i], full.means[i][k], 1e-5, 1e-5));
    EXPECT_TRUE(torch::allclose(one.stds[i], full.stds[i][k], 1e-5, 1e-5));
    EXPECT_TRUE(torch::allclose(one.logits[i], full.logits[i][k], 1e-5, 1e-5));
  }
}

TEST_P(PerModality, MetaControllerShapes) {
  torch::manual_seed(0);
  auto s = spec_for(GetParam());
  MetaController net(s, 3);
  const int64_t b = 2, t = 4;
  auto tokens = net->encode_steps(random_steps(s, b * t), torch::randn({b * t, 12}));
  const int64_t n = s.policy.modality == Modality::rgb ? 3 : 3;  // [agentview | lowdim, proprio, language]
  EXPECT_EQ(tokens.sizes(), (std::vector<int64_t>{b * t, n, 32}));
  auto st = net->state(tokens.view({b, t, n, 32}));
  EXPECT_EQ(st.sizes(), (std::vector<int64_t>{b, t, 32}));
  net->eval();
  auto at = torch::tensor(std::vector<int64_t>{2, 3}, torch::kLong);
  auto st_at = net->state_at(tokens.view({b, t, n, 32}), at);
  auto st_eval = net->state(tokens.view({b, t, n, 32}));
  for (int64_t i = 0; i < b; ++i) EXPECT_TRUE(torch::allclose(st_at[i], st_eval[i][at[i].item<int64_t>()], 1e-5, 1e-5));
  net->train();
  auto o = net->forward_train(st, torch::randn({b, t, 16}));
  EXPECT_EQ(o.logits.sizes(), (std::vector<int64_t>{b, t, 6}));
  EXPECT_EQ(o.subgoal.sizes(), (std::vector<int64_t>{b, t, 16}));
  EXPECT_EQ(o.posterior.kl().sizes(), (std::vector<int64_t>{b, t}));
  EXPECT_TRUE(std::isinf(o.logits[0][0][3].item<float>()));
  auto pr = net->predict(st, torch::zeros({b, t, 8}));
  EXPECT_EQ(pr.logits.sizes(), (std::vector<int64_t>{b, t, 6}));
}

TEST_P(PerModality, FlatPolicyShapes) {
  torch::manual_seed(0);
  auto s = spec_for(GetParam());
  FlatPolicy net(s);
  const int64_t b = 2, t = 4;
  auto tokens = net->encode_steps(random_steps(s, b * t), torch::randn({b * t, 12}));
  const int64_t n = s.policy.modality == Modality::rgb ? 4 : 3;
  EXPECT_EQ(tokens.sizes(), (std::vector<int64_t>{b * t, n, 32}));
  auto p = net->decode(tokens.view({b, t, n, 32}));
  EXPECT_EQ(p.means.sizes(), (std::vector<int64_t>{b, t, 5, 7}));
  net->eval();
  auto full = net->decode(tokens.view({b, t, n, 32}));
  auto at = torch::tensor(std::vector<int64_t>{0, 3}, torch::kLong);
  auto one = net->decode_at(tokens.view({b, t, n, 32}), at);
  for (int64_t i = 0; i < b; ++i)
    EXPECT_TRUE(torch::allclose(one.means[i], full.means[i][at[i].item<int64_t>()], 1e-5, 1e-5));
}

INSTANTIATE_TEST_SUITE_P(Modalities, PerModality, ::testing::Values("rgb", "features", "state"));

// policy.language.normalize: embeddings centred on the training instructions' mean and divided by
// one scale, the RMS of the centred entries (values worked out by hand below).
TEST(LanguageNorm, CentresOnTheTrainingInstructionsAndScalesToUnitRms) {
  LanguageNorm norm(2, true);
  // Rows (1, 0) and (0, 1): mean (0.5, 0.5); centred rows (+-0.5, -+0.5); RMS 0.5.
  auto table = torch::tensor({1.0f, 0.0f, 0.0f, 1.0f}).view({2, 2});
  norm->set_statistics(table);
  auto out = norm->forward(table);
  EXPECT_TRUE(torch::allclose(out, torch::tensor({1.0f, -1.0f, -1.0f, 1.0f}).view({2, 2})));
  // An instruction met later: (0.6, 0.8) -> ((0.6 - 0.5) / 0.5, (0.8 - 0.5) / 0.5) = (0.2, 0.6).
  EXPECT_TRUE(torch::allclose(norm->forward(torch::tensor({0.6f, 0.8f}).view({1, 2})),
                              torch::tensor({0.2f, 0.6f}).view({1, 2})));
  // One instruction: centring leaves nothing, so the scale is the raw RMS (|(3, 4)| / sqrt(2)).
  LanguageNorm single(2, true);
  auto one = torch::tensor({3.0f, 4.0f}).view({1, 2});
  single->set_statistics(one);
  EXPECT_TRUE(torch::allclose(single->forward(torch::tensor({3.0f, 4.0f + 5.0f / std::sqrt(2.0f)}).view({1, 2})),
                              torch::tensor({0.0f, 1.0f}).view({1, 2})));
  // Disabled: the raw vectors, and no buffers in the checkpoint.
  LanguageNorm off(2, false);
  off->set_statistics(table);
  EXPECT_TRUE(torch::equal(off->forward(table), table));
  EXPECT_TRUE(off->buffers().empty());
}

// The statistics travel with a flat policy's weights, and two instructions that differ in a few
// entries of a unit vector of 768 reach the transformer as clearly different tokens.
TEST(LanguageNorm, FlatPolicyTokensTellSimilarInstructionsApart) {
  torch::manual_seed(3);
  auto s = spec_for("state");
  s.language_dim = 768;
  auto table = torch::zeros({2, 768});
  table.narrow(1, 0, 700).fill_(1.0);
  table[0][700] = 3.0;
  table[1][701] = 3.0;
  table = table / table.norm(2, 1, true);  // cosine 0.99
  auto spread = [&](bool normalize) {
    s.policy.language.normalize = normalize;
    torch::manual_seed(3);
    FlatPolicy net(s);
    net->language_norm->set_statistics(table);
    net->eval();
    auto steps = random_steps(s, 1);
    auto a = net->encode_steps(steps, table.narrow(0, 0, 1)), b = net->encode_steps(steps, table.narrow(0, 1, 1));
    return (a - b).abs().max().item<double>();
  };
  const double raw = spread(false), normalized = spread(true);
  EXPECT_GT(normalized, 20 * raw);
  EXPECT_GT(normalized, 0.1);
}

// policy.lowdim_proprio: the object token's MLP reads the proprioception too (it can form
// object-to-gripper offsets); without it, only the proprio token changes with the proprioception.
TEST(ObservationEncoder, LowdimProprioFeedsTheObjectToken) {
  for (bool with : {false, true}) {
    auto s = spec_for("state");
    s.policy.lowdim_proprio = with;
    torch::manual_seed(4);
    ObservationEncoder enc{ObservationEncoderOptions(s)};
    enc->eval();
    auto a = random_steps(s, 2);
    auto b = a;
    b.proprio = a.proprio + 1.0;
    auto ta = enc->forward(a), tb = enc->forward(b);
    const bool object_token_moved = !torch::allclose(ta.select(1, 0), tb.select(1, 0));
    EXPECT_EQ(object_token_moved, with);
    EXPECT_FALSE(torch::allclose(ta.select(1, 1), tb.select(1, 1)));  // the proprio token always
  }
}

// policy.lowdim_fourier: the MLP input is [x, sin(2^k x), cos(2^k x)] of the standardised inputs
// (objects, then proprio with lowdim_proprio), computed here element by element.
TEST(ObservationEncoder, FourierFeaturesOfTheLowdimInputs) {
  PolicyConfig p;
  p.lowdim_proprio = true;
  p.lowdim_fourier = 3;
  auto objects = torch::tensor({{0.5f, -1.25f}}), proprio = torch::tensor({{2.0f}});
  auto in = lowdim_mlp_input(p, objects, proprio);
  ASSERT_EQ(in.size(1), lowdim_mlp_width(p, 2, 1));
  ASSERT_EQ(in.size(1), 3 * 7);
  const float x[3] = {0.5f, -1.25f, 2.0f};
  for (int d = 0; d < 3; ++d) {
    EXPECT_FLOAT_EQ(in[0][d].item<float>(), x[d]);
    for (int k = 0; k < 3; ++k) {
      const double phase = std::ldexp(static_cast<double>(x[d]), k);
      EXPECT_NEAR(in[0][3 + d * 3 + k].item<float>(), std::sin(phase), 1e-6) << d << " " << k;
      EXPECT_NEAR(in[0][12 + d * 3 + k].item<float>(), std::cos(phase), 1e-6) << d << " " << k;
    }
  }
  p.lowdim_fourier = 0;
  EXPECT_TRUE(torch::equal(lowdim_mlp_input(p, objects, proprio), torch::cat({objects, proprio}, 1)));
  p.lowdim_proprio = false;
  EXPECT_TRUE(torch::equal(lowdim_mlp_input(p, objects, proprio), objects));
  // The encoders take the widened input (a policy and its checkpoint round trip).
  auto s = spec_for("state");
  s.policy.lowdim_fourier = 4;
  ObservationEncoder enc{ObservationEncoderOptions(s)};
  enc->eval();
  EXPECT_EQ(enc->forward(random_steps(s, 2)).size(0), 2);
}

// A checkpoint of another architecture is refused by name (LibTorch's Module::load would take the
// stored tensors whatever their shapes, and fail later in a matrix product).
TEST(Checkpoint, LoadingIntoAnotherShapeIsAnError) {
  lotus::test::TempDir dir;
  auto s = spec_for("state");
  s.policy.lowdim_proprio = true;
  SkillPolicy wide(s);
  save_weights(*wide, dir / "wide.pt");
  s.policy.lowdim_proprio = false;
  SkillPolicy narrow(s);
  try {
    load_weights(*narrow, dir / "wide.pt", torch::kCPU);
    FAIL() << "loaded a checkpoint of another shape";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("obs.lowdim_in.weight"), std::string::npos) << e.what();
  }
}

// policy.std_floor and policy.input_clip: a dimension that never varied gets the floor as its std,
// and standardised inputs are clamped to +-input_clip (an object at rest in every base demo, moved
// 0.5 later: 50 sigma with the 0.01 floor, 5 with a floor of 0.1, at most 3 with a clip of 3).
TEST(ObservationEncoder, StdFloorAndInputClipBoundStandardisedInputs) {
  auto s = spec_for("state");
  auto at_rest = [&] {
    StepBatch b;
    b.proprio = torch::randn({50, s.proprio_dim});
    b.objects = torch::randn({50, s.object_dim});
    b.objects.select(1, 0).fill_(0.2);  // never moves
    return b;
  };
  auto moved = [&](ObservationEncoder& enc) {
    StepBatch b = at_rest();
    b.objects.select(1, 0).fill_(0.7);
    enc->eval();
    return enc->normalize(b).objects.select(1, 0).mean().item<double>();
  };
  ObservationEncoder plain{ObservationEncoderOptions(s)};
  plain->set_statistics(at_rest());
  EXPECT_NEAR(moved(plain), 50.0, 1e-3);
  s.policy.std_floor = 0.1;
  ObservationEncoder floored{ObservationEncoderOptions(s)};
  floored->set_statistics(at_rest());
  EXPECT_NEAR(moved(floored), 5.0, 1e-4);
  s.policy.std_floor = 0.01;
  s.policy.input_clip = 3.0;
  ObservationEncoder clipped{ObservationEncoderOptions(s)};
  clipped->set_statistics(at_rest());
  EXPECT_NEAR(moved(clipped), 3.0, 1e-6);
  auto b = at_rest();
  auto n = clipped->normalize(b);
  EXPECT_LE(n.proprio.abs().max().item<double>(), 3.0);
  EXPECT_LE(n.objects.abs().max().item<double>(), 3.0);
}

// meta.skill_head_latent = false (default, the reference): the skill logits come from the state
// alone, so the posterior's z (which has seen the subgoal, hence the skill) cannot leak the label;
// the subgoal head reads z either way.
TEST(MetaController, SkillHeadReadsTheLatentOnlyWhenAsked) {
  for (bool latent : {false, true}) {
    auto s = spec_for("state");
    s.meta.skill_head_latent = latent;
    torch::manual_seed(5);
    MetaController net(s, 3);
    net->eval();
    auto state = torch::randn({2, 4, s.policy.embed_dim});
    auto z0 = torch::zeros({2, 4, s.meta.latent_dim}), z1 = torch::randn({2, 4, s.meta.latent_dim});
    auto a = net->predict(state, z0), b = net->predict(state, z1);
    EXPECT_EQ(torch::equal(a.logits, b.logits), !latent);
    EXPECT_FALSE(torch::equal(a.subgoal, b.subgoal));
  }
}

TEST(Checkpoint, SaveLoadGivesIdenticalOutputs) {
  torch::manual_seed(1);
  lotus::test::TempDir dir;
  for (const std::string m : {"rgb", "state", "state+proprio"}) {
    auto s = spec_for(m == "rgb" ? "rgb" : "state");
    s.policy.lowdim_proprio = m == "state+proprio";
    SkillPolicy a(s);
    // Non-default statistics must travel with the weights.
    auto stats = random_steps(s, 20);
    a->obs->set_statistics(stats);
    save_weights(*a, dir / (m + ".pt"));
    write_net_json(s, dir.path());
    SkillPolicy b(read_net_json(dir.path()));
    EXPECT_EQ(b->spec.policy.lowdim_proprio, s.policy.lowdim_proprio);
    load_weights(*b, dir / (m + ".pt"), torch::kCPU);
    a->eval();
    b->eval();
    auto steps = random_steps(s, 8), sub = random_steps(s, 2);
    auto pa = a->forward(steps, sub, 4), pb = b->forward(steps, sub, 4);
    EXPECT_TRUE(torch::equal(pa.means, pb.means));
    EXPECT_TRUE(torch::equal(pa.stds, pb.stds));
    EXPECT_TRUE(torch::equal(pa.logits, pb.logits));
  }
}

TEST(Checkpoint, MetaMaskFollowsTheLibrarySizeAfterReload) {
  torch::manual_seed(2);
  lotus::test::TempDir dir;
  auto s = spec_for("state");
  MetaController old_net(s, 2);
  save_weights(*old_net, dir / "meta.pt");
  MetaController grown(s, 3);  // a skill was added at this stage
  load_weights(*grown, dir / "meta.pt", torch::kCPU);
  EXPECT_EQ(grown->num_skills(), 3);
  grown->eval();
  auto tokens = grown->encode_steps(random_steps(s, 4), torch::randn({4, 12}));
  auto st = grown->state(tokens.view({1, 4, 3, 32}));
  auto prob = torch::softmax(grown->predict(st, torch::zeros({1, 4, 8})).logits, -1);
  EXPECT_GT(prob.select(-1, 2).min().item<float>(), 0.0f);     // the new skill is selectable
  EXPECT_EQ(prob.narrow(-1, 3, 3).max().item<float>(), 0.0f);  // beyond K_c still masked
  // The same weights under the old size give zero probability to skill 2.
  MetaController same(s, 2);
  load_weights(*same, dir / "meta.pt", torch::kCPU);
  same->eval();
  auto p2 = torch::softmax(same->predict(st, torch::zeros({1, 4, 8})).logits, -1);
  EXPECT_EQ(p2.select(-1, 2).max().item<float>(), 0.0f);
  EXPECT_THROW(MetaController(s, 7), lotus::Error);  // beyond K_max
}

// policy.object_tokens: one MLP shared by every object (plus a learned identity), pooled by
// attention with a query from the instruction: the token is the same when two objects trade places
// together with their identities, and when an object's identity and pose are swapped with another's;
// the token count is the single-MLP encoder's.
TEST(ObjectTokens, SharedWeightsAndAttentionPooling) {
  torch::manual_seed(3);
  for (bool relative : {false, true}) {
    NetSpec s = spec_for("state");
    s.policy.object_tokens = true;
    s.object_poses = 3;
    s.policy.object_relative = relative;
    s.object_dim = 7 * 3 + 2 + (relative ? 9 : 0);  // 3 poses, 2 fixture joints, the offsets
    ObservationEncoder enc(ObservationEncoderOptions(s).cond_dim(12));
    enc->eval();
    StepBatch x = random_steps(s, 5);
    auto cond = torch::randn({5, 12});
    torch::NoGradGuard ng;
    auto before = enc->forward(x, cond);
    ASSERT_EQ(before.sizes(), (std::vector<int64_t>{5, 2, s.policy.embed_dim}));
    EXPECT_EQ(enc->num_tokens(), 2);
    // Objects 0 and 2 trade places, with their poses, offsets and identities.
    StepBatch y = x;
    y.objects = x.objects.clone();
    y.objects.narrow(1, 0, 7).copy_(x.objects.narrow(1, 14, 7));
    y.objects.narrow(1, 14, 7).copy_(x.objects.narrow(1, 0, 7));
    if (relative) {
      y.objects.narrow(1, 23, 3).copy_(x.objects.narrow(1, 29, 3));
      y.objects.narrow(1, 29, 3).copy_(x.objects.narrow(1, 23, 3));
    }
    auto id = enc->named_parameters()["object_id"];
    auto saved = id.clone();
    id.select(0, 0).copy_(saved.select(0, 2));
    id.select(0, 2).copy_(saved.select(0, 0));
    // The statistics are per input: swap them too.
    for (const char* b : {"objects_mean", "objects_std"}) {
      auto t = enc->named_buffers()[b];
      auto c = t.clone();
      t.narrow(0, 0, 7).copy_(c.narrow(0, 14, 7));
      t.narrow(0, 14, 7).copy_(c.narrow(0, 0, 7));
    }
    auto after = enc->forward(y, cond);
    EXPECT_LT((after - before).abs().max().item<double>(), 1e-5) << "relative " << relative;
    // A changed fixture joint (outside the pooled objects) changes the token.
    y.objects.select(1, 21).add_(1.0);
    EXPECT_GT((enc->forward(y, cond) - before).abs().max().item<double>(), 1e-4);
  }
  // Without the object count the encoder cannot split the vector.
  NetSpec s = spec_for("state");
  s.policy.object_tokens = true;
  EXPECT_THROW(ObservationEncoder(ObservationEncoderOptions(s)), Error);
}

}  // namespace
}  // namespace lotus::policy
