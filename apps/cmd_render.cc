// lotus render: what the robot sees, as PNG frames and an animated GIF — of a dataset's demo, or of
// a task's fixed initial states.
#include <iostream>

#include "command.h"
#include "lotus/core/files.h"
#include "lotus/core/progress.h"
#include "lotus/core/strings.h"
#include "lotus/data/dataset.h"
#include "lotus/sim/env.h"
#include "lotus/sim/image_io.h"
#include "lotus/sim/render.h"

namespace lotus::app {
namespace {

namespace fs = std::filesystem;

struct RenderOptions {
  std::string dataset;
  int demo = 0;
  std::string suite = "tabletop-goal";
  std::string task;
  std::vector<int> init_states;
  std::string camera = "both";
  int every = 1;
  int scale = 2;
  bool no_png = false;
};

// Both cameras side by side, or one, upright and enlarged.
sim::Image compose(const uint8_t* agent, const uint8_t* eye, int size, const RenderOptions& o, bool upright_input) {
  auto up = [&](const uint8_t* img) {
    if (upright_input) {
      sim::Image im(size, size);
      std::copy(img, img + static_cast<size_t>(size) * size * 3, im.rgb.begin());
      return im;
    }
    return sim::upright_image(img, size, size);
  };
  sim::Image out;
  if (o.camera == "agentview")
    out = up(agent);
  else if (o.camera == "eye_in_hand")
    out = up(eye);
  else
    out = sim::side_by_side({up(agent), up(eye)}, 2);
  return sim::scale_up(out, o.scale);
}

void render_dataset(const RenderOptions& o, const fs::path& out) {
  data::DatasetReader reader(o.dataset);
  if (o.demo < 0 || o.demo >= reader.num_demos())
    throw Error(
        strings::format("%s has %d demos; there is no --demo %d", o.dataset.c_str(), reader.num_demos(), o.demo));
  const int64_t T = reader.demo_length(o.demo);
  data::ArrayU8 agent = reader.read_images(o.demo, data::kAgentview, 0, T, data::ImageOrder::upright);
  data::ArrayU8 eye;
  bool has_eye = false;
  for (const auto& k : reader.obs_keys(o.demo)) has_eye = has_eye || k == data::kEyeInHand;
  if (o.camera != "agentview") {
    if (!has_eye)
      throw Error(o.dataset + ": demo has no obs/" + std::string(data::kEyeInHand) + " (use --camera agentview)");
    eye = reader.read_images(o.demo, data::kEyeInHand, 0, T, data::ImageOrder::upright);
  }
  const int size = static_cast<int>(agent.dim(1));
  std::vector<sim::Image> frames;
  Progress bar("render " + reader.demo_names()[static_cast<size_t>(o.demo)], (T + o.every - 1) / o.every, "frame");
  for (int64_t t = 0; t < T; t += o.every) {
    frames.push_back(compose(agent.row(t), eye.empty() ? agent.row(t) : eye.row(t), size, o, true));
    if (!o.no_png) sim::write_png(out / strings::format("frame_%04lld.png", static_cast<long long>(t)), frames.back());
    bar.tick();
  }
  std::string name = reader.demo_names()[static_cast<size_t>(o.demo)] + ".gif";
  sim::write_gif(out / name, frames, 5 * o.every);
  std::cout << "wrote " << frames.size() << " frames of " << o.dataset << " "
            << reader.demo_names()[static_cast<size_t>(o.demo)] << " to " << out.string() << " (" << name << ")\n";
}

void render_init_states(const RenderOptions& o, const LotusConfig& cfg, const fs::path& out) {
  const sim::Task& task = sim::get_task(o.suite, o.task);
  sim::SimConfig sc = cfg.sim;
  sc.render = true;
  sim::Env env(task, sc);
  std::vector<int> ids = o.init_states;
  if (ids.empty())
    for (int i = 0; i < std::min(5, env.num_init_states()); ++i) ids.push_back(i);
  std::vector<sim::Image> frames;
  Progress bar("render " + task.name, static_cast<int64_t>(ids.size()), "state");
  for (int i : ids) {
    sim::Observation obs = env.reset(i);
    frames.push_back(compose(obs.agentview.data(), obs.eye_in_hand.data(), obs.image_size, o, false));
    if (!o.no_png) sim::write_png(out / strings::format("init_%03d.png", i), frames.back());
    bar.tick();
  }
  sim::write_gif(out / "init_states.gif", frames, 60);
  std::cout << "wrote " << frames.size() << " initial states of " << task.name << " to " << out.string() << "\n";
}

void setup(CLI::App& sub) {
  auto common = add_common(sub);
  auto o = std::make_shared<RenderOptions>();
  sub.add_option("--dataset", o->dataset, "render a demo of this dataset file")->check(CLI::ExistingFile);
  sub.add_option("--demo", o->demo, "demo number (k-th demo in the file)")->capture_default_str();
  sub.add_option("--suite", o->suite, "suite of --task")->capture_default_str()->check(non_empty());
  sub.add_option("--task", o->task, "render this task's fixed initial states (name or index)")->check(non_empty());
  sub.add_option("--init-states", o->init_states, "which initial states (default 0-4)")->delimiter(',');
  sub.add_option("--camera", o->camera, "agentview, eye_in_hand or both (side by side)")
      ->check(CLI::IsMember({"agentview", "eye_in_hand", "both"}))
      ->capture_default_str();
  sub.add_option("--every", o->every, "keep every n-th frame of a demo")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub.add_option("--scale", o->scale, "enlarge images n times")->check(CLI::Range(1, 16))->capture_default_str();
  sub.add_flag("--gif-only", o->no_png, "write only the animated GIF");
  sub.footer("Images are flipped upright for people (datasets and observations store them bottom-up).");
  sub.callback([=] {
    Context ctx = prepare(*common);
    if (common->out.empty()) throw Error("lotus render: --out DIR is required");
    if (o->dataset.empty() == o->task.empty()) throw Error("lotus render: give either --dataset FILE or --task NAME");
    fs::path out = common->out;
    files::ensure_dir(out);
    if (!o->dataset.empty())
      render_dataset(*o, out);
    else
      render_init_states(*o, ctx.cfg, out);
  });
}

Registrar reg{
    {"render", "write PNG frames and an animated GIF of a dataset demo or of a task's initial states", setup}};

}  // namespace
}  // namespace lotus::app
