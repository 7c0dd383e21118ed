#include "losses.h"

#include "lotus/nn/cvae.h"

namespace lotus::policy {

namespace {

// The rows `ids` of a window set on the frames' device: B windows of T frames, their (B*T,) global
// frame indices.
struct WindowBatch {
  torch::Tensor ids, flat;
  int64_t b = 0, t = 0;
};
WindowBatch window_batch(const FrameTensors& frames, const torch::Tensor& windows, const torch::Tensor& ids_in) {
  WindowBatch w;
  w.ids = ids_in.to(frames.device);
  w.b = w.ids.size(0);
  w.t = windows.size(1);
  w.flat = windows.index_select(0, w.ids).reshape({-1});
  return w;
}

}  // namespace

torch::Tensor skill_loss(SkillPolicy& net, const FrameTensors& frames, const torch::Tensor& windows,
                         const torch::Tensor& subgoals, const torch::Tensor& ids_in, bool train, const TrainConfig& cfg,
                         Rng& rng) {
  const auto [ids, flat, b, t] = window_batch(frames, windows, ids_in);
  StepBatch steps = frames.gather(flat);
  StepBatch sub = frames.gather(subgoals.index_select(0, ids), /*agentview_only=*/true);
  if (train && steps.agentview.defined() && cfg.augment)
    augment_batch({&steps.agentview, &steps.eye_in_hand, &sub.agentview}, {t, t, 1}, b, cfg, rng);
  auto params = net->forward(steps, sub, t);
  return -params.log_prob(frames.actions.index_select(0, flat).view({b, t, kActionDim})).mean();
}

torch::Tensor meta_state(MetaController& net, const FrameTensors& frames, const MetaTargets& mt,
                         const torch::Tensor& flat, int64_t b, bool train, const TrainConfig& cfg, Rng& rng) {
  const int64_t t = flat.size(0) / b;
  StepBatch steps = frames.gather(flat, /*agentview_only=*/true);
  if (train && steps.agentview.defined() && cfg.augment) augment_batch({&steps.agentview}, {t}, b, cfg, rng);
  auto language = mt.language.index_select(0, mt.frame_task.index_select(0, flat));
  auto tokens = net->encode_steps(steps, language);
  return net->state(tokens.view({b, t, tokens.size(1), tokens.size(2)}));
}

torch::Tensor meta_loss(MetaController& net, const FrameTensors& frames, const MetaTargets& mt,
                        const torch::Tensor& windows, const torch::Tensor& ids_in, bool train, const TrainConfig& cfg,
                        Rng& rng) {
  const auto [ids, flat, b, t] = window_batch(frames, windows, ids_in);
  auto st = meta_state(net, frames, mt, flat, b, train, cfg, rng);
  auto target = mt.omega.index_select(0, flat).view({b, t, -1});
  auto o = net->forward_train(st, target);
  auto ce = nn::masked_cross_entropy(o.logits, mt.skill.index_select(0, flat).view({b, t}), net->num_skills());
  return ce + net->spec.meta.subgoal_weight * torch::mse_loss(o.subgoal, target) +
         net->spec.meta.kl_weight * o.posterior.kl().mean();
}

torch::Tensor flat_loss(FlatPolicy& net, const FrameTensors& frames, const MetaTargets& mt,
                        const torch::Tensor& windows, const torch::Tensor& ids_in, bool train, const TrainConfig& cfg,
                        Rng& rng) {
  const auto [ids, flat, b, t] = window_batch(frames, windows, ids_in);
  StepBatch steps = frames.gather(flat);
  if (train && steps.agentview.defined() && cfg.augment)
    augment_batch({&steps.agentview, &steps.eye_in_hand}, {t, t}, b, cfg, rng);
  auto language = mt.language.index_select(0, mt.frame_task.index_select(0, flat));
  auto tokens = net->encode_steps(steps, language);
  auto params = net->decode(tokens.view({b, t, tokens.size(1), tokens.size(2)}));
  const int64_t k = net->spec.policy.action_chunk;
  if (k == 1) return -params.log_prob(frames.actions.index_select(0, flat).view({b, t, kActionDim})).mean();
  auto chunk = chunk_frames(flat, frames.demo_last, k).reshape({-1});
  return -params.log_prob(frames.actions.index_select(0, chunk).view({b, t, k * kActionDim})).mean();
}

}  // namespace lotus::policy
