// Config of the built-in MuJoCo benchmark. Owned by the sim room.
#pragma once

#include <cstdint>
#include <string>

#include "lotus/core/config.h"

namespace lotus::sim {

struct SimConfig : config::Section {
  // Observations and rendering.
  int image_size = 128;           // square camera images (LIBERO: 128)
  bool render = true;             // render camera images; false = physics only (state policies)
  std::string renderer = "auto";  // offscreen GL: osmesa, egl, or auto (OSMesa, else EGL)
  int shadow_size = 0;            // shadow map size; 0 = no shadows (fastest on CPU)
  int msaa = 0;                   // offscreen multisamples; 0 = none (fastest on CPU)
  int llvmpipe_threads = 1;       // Mesa llvmpipe rasteriser threads per context; 0 = Mesa default

  // Physics and control.
  int substeps = 16;           // physics steps per 50 ms control step (timestep 3.125 ms; LIBERO: 25 x 2 ms)
  double horizon_scale = 1.0;  // multiplies every task's horizon

  // Fixed initial states (the benchmark's init files).
  uint64_t init_seed = 0;    // seed of the fixed initial states of every task
  int num_init_states = 50;  // fixed initial states per task

  // Scripted experts and dataset generation.
  double expert_noise = 1.0;              // scale of the experts' action noise (0 = noiseless)
  std::string expert_label = "executed";  // actions datasets record: executed (noisy) or clean (DART-style)
  int success_hold = 0;                   // steps a demo goes on once solved (LIBERO's collection: 10)
  int demos = 50;                         // successful demonstrations per task
  double max_attempts = 3.0;              // give up on a task after max_attempts * demos episodes
  int threads = 0;                        // worker threads of datagen and vector envs; 0 = hardware threads

  template <class V>
  void visit(V& v) {
    v("image_size", image_size, "camera image height and width in pixels", 16, 512);
    v("render", render, "render camera images (false: physics only, images left empty; datasets always have images)");
    v("renderer", renderer, "offscreen GL backend (auto: OSMesa, falling back to EGL)",
      config::Choices{"auto", "osmesa", "egl"});
    v("shadow_size", shadow_size, "shadow map size in pixels; 0 = no shadows", 0, 8192);
    v("msaa", msaa, "offscreen multisample count; 0 = none", 0, 16);
    v("llvmpipe_threads", llvmpipe_threads,
      "Mesa llvmpipe rasteriser threads (LP_NUM_THREADS, set before the first GL context); 0 = Mesa default", 0, 64);
    v("substeps", substeps, "physics steps per 50 ms control step (timestep = 0.05 s / substeps)", 5, 100);
    v("horizon_scale", horizon_scale, "factor on every task's episode horizon", 0.05, 20.0);
    v("init_seed", init_seed, "seed of the fixed initial states of every task (the benchmark's init files)");
    v("num_init_states", num_init_states, "fixed initial states per task", 1, 1000);
    v("expert_noise", expert_noise, "scale of the scripted experts' action noise (0 = none)", 0.0, 5.0);
    v("expert_label", expert_label,
      "actions datasets record: executed (the noisy actions the expert ran) or clean (the expert's noise-free "
      "action at every state its noisy actions reached, DART-style)",
      config::Choices{"executed", "clean"});
    v("success_hold", success_hold,
      "datagen: a demo goes on past the first success until the goal has held this many more steps, then one "
      "step (the expert finishes its plan, then holds still), as LIBERO's demonstrations were collected "
      "(collect_demonstration.py: 10); 0 = it ends at the first success",
      0, 1000);
    v("demos", demos, "successful demonstrations per task written by datagen", 1, 10000);
    v("max_attempts", max_attempts, "datagen gives up on a task after max_attempts * demos episodes", 1.0, 100.0);
    v("threads", threads, "worker threads of datagen and vector envs; 0 = hardware threads", 0, 256);
  }
};

}  // namespace lotus::sim
