// subgoal_probe RUN STAGE TASK: where a hierarchical policy loses a task, offline, on the demos the
// stage learned it from. For every skill that holds segments of TASK in the stage's library, over
// the task's training and held-out demos (the stage's own split): the skill's action NLL and
// mode error with the subgoal embedding its training gives it (its encoder on the subgoal frame)
// against the one the meta-controller predicts at that frame (z at the prior mean, as at rollout),
// the distance between the two embeddings, and the meta-controller's skill-id accuracy there.
// A skill that acts well with its own subgoal and badly with the predicted one says the
// meta-controller's subgoal is the weak link; bad with both says the skill is. Also the mode's error
// per action axis (x y z, rotation, gripper) and which skills the meta-controller picks there. A
// window is read at its last step, as at rollout; windows near a segment's end are padded with its
// last frame, so that frame counts once per padded window. The demos are every
// demo of TASK in the library, so for a stage's new task the split is the stage's own, and for a
// replayed task "train" also holds the earlier stages' demos. Not part of the tests.
//
//   build/bench/subgoal_probe runs/floor/lotus-w16k/seed1 2 turn_on_the_stove
#include <torch/torch.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>

#include "lotus/core/error.h"
#include "lotus/core/files.h"
#include "lotus/core/rng.h"
#include "lotus/lifelong/run_state.h"
#include "lotus/lotus_config.h"
#include "lotus/policy/demo_store.h"
#include "lotus/policy/language.h"
#include "lotus/skills/skill_library.h"
#include "policy/checkpoint.h"
#include "policy/training_loop.h"

namespace fs = std::filesystem;
using namespace lotus;
using namespace lotus::policy;

namespace {

struct Sums {
  double nll_own = 0, nll_meta = 0, err_own = 0, err_meta = 0, dist = 0, own_norm = 0;
  int64_t right = 0, frames = 0;
  std::map<int64_t, int64_t> picks;  // the meta-controller's skill id -> frames
  torch::Tensor axis_err;            // summed abs error of the mode per action axis, own subgoal
};

void print_row(const char* split, int skill, const Sums& s) {
  if (s.frames == 0) return;
  const double n = double(s.frames);
  std::string picks;
  for (const auto& [id, count] : s.picks)
    picks += (picks.empty() ? "" : " ") + std::to_string(id) + ":" + std::to_string(count);
  std::string axes;
  const auto per_axis = (s.axis_err / n).contiguous();
  for (int64_t i = 0; i < per_axis.numel(); ++i) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%s%.2f", i ? " " : "", per_axis[i].item<double>());
    axes += buf;
  }
  std::printf("| %d | %s | %lld | %.1f | %.1f | %.3f | %.3f | %s | %.2f | %.2f | %s |\n", skill, split,
              static_cast<long long>(s.frames), s.nll_own / n, s.nll_meta / n, s.err_own / n, s.err_meta / n,
              axes.c_str(), s.dist / s.own_norm, double(s.right) / n, picks.c_str());
}

int run(int argc, char** argv) {
  if (argc != 4) throw Error("usage: subgoal_probe RUN STAGE TASK");
  const fs::path run = argv[1];
  char* end = nullptr;
  const long stage_arg = std::strtol(argv[2], &end, 10);
  if (end == argv[2] || *end != '\0' || stage_arg < 0)
    throw Error(std::string("STAGE ") + argv[2] + ": expected a stage number (0, 1, ...)");
  const int stage = static_cast<int>(stage_arg);
  const std::string task = argv[3];
  if (!fs::exists(run / "config.json")) throw Error(run.string() + ": no config.json");
  LotusConfig cfg = resolve_config(ConfigLayers{"", {(run / "config.json").string()}, {}, std::nullopt});
  torch::set_num_threads(1);
  const fs::path sdir = run / ("stage_" + std::to_string(stage)), pdir = sdir / "policy";
  const auto lib = skills::SkillLibrary::load(sdir / "library.h5");
  const auto segments = lib.segments_of_task(task);
  if (segments.empty()) throw Error(sdir.string() + "/library.h5: no segments of task " + task);

  // The task's dataset and the demos its segments come from.
  const auto plan = config::parse_text(files::read_text(run / "plan.json"), (run / "plan.json").string());
  std::string dataset;
  for (const auto& t : plan.at("tasks"))
    if (t.at("name").get<std::string>() == task) dataset = t.at("dataset").get<std::string>();
  if (dataset.empty()) throw Error((run / "plan.json").string() + ": no task " + task);
  std::set<int> demo_ids;
  for (const auto& s : segments) demo_ids.insert(s.demo);
  const DemoStore store = DemoStore::load({{dataset, std::vector<int>(demo_ids.begin(), demo_ids.end())}}, cfg);
  const FrameTensors frames(store, torch::kCPU);
  // The stage's split (split_validation is per task, so the task's demos alone give the same one).
  const auto val =
      split_validation(store, cfg.train.val_fraction, derive_seed(cfg.seed, lifelong::unit_name(stage, "train")));
  std::vector<bool> train(val.size());
  for (size_t i = 0; i < val.size(); ++i) train[i] = !val[i];

  const int T = cfg.policy.history, H = cfg.skill.subgoal_horizon;
  const int num_skills = lib.num_skills();
  MetaController meta = load_trained<MetaController>(pdir / "meta", torch::kCPU, num_skills);
  meta->eval();
  const auto lang = make_language_embedding(cfg.policy.language);
  const torch::Tensor language = torch::tensor(lang->embed(store.demos.front().language)).view({1, -1});
  // The meta-controller's history ending at a frame: up to T frames at its query stride back to the
  // demo's start, read at its last step (a rollout's history grows from its first query alike).
  std::vector<int64_t> demo_start(static_cast<size_t>(store.frames));
  for (const auto& d : store.demos) std::fill_n(demo_start.begin() + d.offset, d.length, d.offset);
  const int stride = cfg.meta.query_every;
  const FrameLabels labels = frame_labels(store, segments, H);

  std::string held;
  for (size_t i = 0; i < val.size(); ++i)
    if (val[i]) held += (held.empty() ? "demo_" : ", demo_") + std::to_string(store.demos[i].demo);
  std::printf("%s stage %d, %s: %zu demos (%zu held out: %s)\n\n", run.string().c_str(), stage, task.c_str(),
              store.demos.size(), static_cast<size_t>(std::count(val.begin(), val.end(), true)), held.c_str());
  std::printf(
      "| skill | demos | frames | NLL, own subgoal | NLL, meta's subgoal | action error, own | action error, "
      "meta's | error per axis, own | subgoal distance / norm | meta skill-id accuracy | meta's picks (skill:frames) "
      "|\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n");
  torch::NoGradGuard ng;
  for (int k = 0; k < num_skills; ++k) {
    SkillPolicy skill{nullptr};  // loaded once, for the first split with windows
    for (int split = 0; split < 2; ++split) {
      const WindowSet w = skill_windows(store, segments, k, T, H, split == 0 ? &train : &val);
      if (w.size() == 0) continue;
      if (!skill) {
        skill = load_trained<SkillPolicy>(pdir / ("skill_" + std::to_string(k)), torch::kCPU);
        skill->eval();
      }
      Sums s;
      for (int64_t a = 0; a < w.size(); a += 128) {
        const int64_t b = std::min<int64_t>(128, w.size() - a);
        std::vector<int64_t> flat(w.frames.begin() + a * T, w.frames.begin() + (a + b) * T), last, mflat, mlast;
        std::vector<int64_t> sub(w.subgoal.begin() + a, w.subgoal.begin() + a + b);
        for (int64_t i = 0; i < b; ++i) {
          const int64_t f = flat[static_cast<size_t>(i * T + T - 1)];
          last.push_back(f);
          const int64_t back = std::min<int64_t>(T - 1, (f - demo_start[static_cast<size_t>(f)]) / stride);
          for (int64_t j = 0; j < T; ++j) mflat.push_back(f - (back - std::min(j, back)) * stride);
          mlast.push_back(back);
        }
        auto flat_t = torch::tensor(flat, torch::kLong), mflat_t = torch::tensor(mflat, torch::kLong);
        auto own = skill->encode_subgoal(frames.gather(torch::tensor(sub, torch::kLong), true));
        StepBatch msteps = frames.gather(mflat_t, /*agentview_only=*/true);
        auto mtok = meta->encode_steps(msteps, language.expand({mflat_t.size(0), -1}));
        mtok = mtok.view({b, T, mtok.size(1), mtok.size(2)});
        auto st = meta->state_at(mtok, torch::tensor(mlast, torch::kLong));
        auto o = meta->predict(st, torch::zeros({b, meta->spec.meta.latent_dim}));
        auto pred = o.subgoal;
        auto ids = o.logits.argmax(-1);
        auto tokens = skill->encode_steps(frames.gather(flat_t));
        tokens = tokens.view({b, T, tokens.size(1), tokens.size(2)});
        // The action of the window's last frame, as at rollout.
        auto act = frames.actions.index_select(0, torch::tensor(last, torch::kLong));
        auto at = torch::full({b}, T - 1, torch::kLong);
        for (int which = 0; which < 2; ++which) {
          auto g = skill->decode_at(tokens, which == 0 ? own : pred, at);
          const double nll = -g.log_prob(act).sum().item<double>();
          const auto abs_err = (g.mode() - act).abs();
          const double err = abs_err.mean(-1).sum().item<double>();
          if (which == 0) s.axis_err = s.axis_err.defined() ? s.axis_err + abs_err.sum(0) : abs_err.sum(0);
          (which == 0 ? s.nll_own : s.nll_meta) += nll;
          (which == 0 ? s.err_own : s.err_meta) += err;
        }
        s.dist += (pred - own).norm(2, -1).sum().item<double>();
        s.own_norm += own.norm(2, -1).sum().item<double>();
        for (int64_t i = 0; i < b; ++i) {
          const int64_t id = ids[i].item<int64_t>();
          s.right += id == labels.skill[static_cast<size_t>(last[static_cast<size_t>(i)])];
          ++s.picks[id];
        }
        s.frames += b;
      }
      print_row(split == 0 ? "train" : "held out", k, s);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "subgoal_probe: %s\n", e.what());
    return 1;
  }
}
