// Offscreen rendering on the CPU: an OpenGL context (OSMesa, or EGL surfaceless on Mesa) plus
// MuJoCo's visualisation/render contexts. The GL library is loaded at run time (dlopen) so only the
// chosen backend is in the process: MuJoCo's GL loader then cannot pick the wrong one.
//
// A GL context is current on one thread at a time: use a Renderer from one thread at a time
// (VectorEnv keeps one Renderer per worker thread). Images come out as glReadPixels returns
// them: rows bottom-up (OpenGL order), the order LIBERO stores.
#pragma once

#include <mujoco/mujoco.h>

#include <cstdint>
#include <memory>
#include <string>

#include "lotus/sim/sim_config.h"

namespace lotus::sim {

struct RenderSettings {
  int image_size = 128;          // square images, pixels
  int shadow_size = 0;           // shadow map size; 0 = shadows off
  int msaa = 0;                  // offscreen multisamples
  std::string backend = "auto";  // osmesa | egl | auto (OSMesa, else EGL)
  int llvmpipe_threads = 1;      // LP_NUM_THREADS for Mesa's llvmpipe; 0 = leave Mesa's default
};

RenderSettings render_settings(const SimConfig& cfg);

// Writes the settings into a model's <visual> block (offscreen size, shadow map, MSAA); a model
// must carry them before a Renderer is made from it.
void apply_render_settings(mjModel* m, const RenderSettings& s);

// The GL backend this process renders with ("osmesa" or "egl"), or "" before the first context.
// One process uses one backend: asking for the other one later is a lotus::Error.
std::string active_gl_backend();

// An offscreen GL context, made current on the creating thread.
class GlContext {
 public:
  GlContext(const std::string& backend, int llvmpipe_threads);
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  // Makes this context current on the calling thread (cheap when it already is).
  void make_current();
  const std::string& backend() const { return backend_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string backend_;
};

// Renders the cameras of one scene's models: a GlContext, an mjvScene and an mjrContext built from
// `m` (textures uploaded once). It can render any mjData of a model with the same structure.
class Renderer {
 public:
  Renderer(const mjModel* m, const RenderSettings& settings);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  int image_size() const { return settings_.image_size; }
  const RenderSettings& settings() const { return settings_; }

  // Renders camera ids cameras[0..n) of (m, d) into out[i] (image_size^2 * 3 bytes each, RGB,
  // rows bottom-up). The scene is built once and only the camera changes between images.
  // `d` must be current (mj_forward after the last state change).
  void render(const mjModel* m, mjData* d, const int* cameras, uint8_t* const* out, int n);

 private:
  RenderSettings settings_;
  GlContext gl_;
  mjvScene scene_;
  mjrContext context_;
  mjvOption option_;
  int ngeom_ = 0;  // model geom count, to reject models of another scene
};

}  // namespace lotus::sim
