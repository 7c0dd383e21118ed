#include "lotus/sim/render.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/osmesa.h>
#include <dlfcn.h>

#include <cstdlib>
#include <mutex>
#include <vector>

#include "lotus/core/log.h"
#include "lotus/sim/physics.h"

namespace lotus::sim {

RenderSettings render_settings(const SimConfig& cfg) {
  RenderSettings s;
  s.image_size = cfg.image_size;
  s.shadow_size = cfg.shadow_size;
  s.msaa = cfg.msaa;
  s.backend = cfg.renderer;
  s.llvmpipe_threads = cfg.llvmpipe_threads;
  return s;
}

void apply_render_settings(mjModel* m, const RenderSettings& s) {
  m->vis.global.offwidth = s.image_size;
  m->vis.global.offheight = s.image_size;
  // MuJoCo allocates a shadow map even when shadows are off; keep it tiny then.
  m->vis.quality.shadowsize = s.shadow_size > 0 ? s.shadow_size : 1;
  m->vis.quality.offsamples = s.msaa;
}

namespace {

// Entry points of the backend library, resolved with dlsym.
struct OsmesaApi {
  OSMesaContext (*create)(const int*, OSMesaContext) = nullptr;
  GLboolean (*make_current)(OSMesaContext, void*, GLenum, GLsizei, GLsizei) = nullptr;
  void (*destroy)(OSMesaContext) = nullptr;
  OSMesaContext (*current)() = nullptr;
};

struct EglApi {
  PFNEGLGETPROCADDRESSPROC get_proc = nullptr;
  PFNEGLINITIALIZEPROC initialize = nullptr;
  PFNEGLCHOOSECONFIGPROC choose_config = nullptr;
  PFNEGLBINDAPIPROC bind_api = nullptr;
  PFNEGLCREATECONTEXTPROC create_context = nullptr;
  PFNEGLMAKECURRENTPROC make_current = nullptr;
  PFNEGLDESTROYCONTEXTPROC destroy_context = nullptr;
  PFNEGLGETCURRENTCONTEXTPROC current = nullptr;
  PFNEGLGETERRORPROC get_error = nullptr;
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLConfig config = nullptr;
};

std::mutex g_backend_mu;
std::string g_backend;  // the process's backend, once chosen
OsmesaApi g_osmesa;
EglApi g_egl;

template <class F>
void resolve(void* lib, const char* name, F& out, const char* libname) {
  out = reinterpret_cast<F>(dlsym(lib, name));
  if (!out) throw Error(std::string("offscreen rendering: ") + libname + " lacks " + name);
}

bool load_osmesa(std::string* why) {
  void* lib = dlopen("libOSMesa.so.8", RTLD_NOW | RTLD_GLOBAL);
  if (!lib) lib = dlopen("libOSMesa.so", RTLD_NOW | RTLD_GLOBAL);
  if (!lib) {
    *why = std::string("cannot load libOSMesa.so.8 (install libosmesa6): ") + dlerror();
    return false;
  }
  resolve(lib, "OSMesaCreateContextAttribs", g_osmesa.create, "libOSMesa");
  resolve(lib, "OSMesaMakeCurrent", g_osmesa.make_current, "libOSMesa");
  resolve(lib, "OSMesaDestroyContext", g_osmesa.destroy, "libOSMesa");
  resolve(lib, "OSMesaGetCurrentContext", g_osmesa.current, "libOSMesa");
  return true;
}

bool load_egl(std::string* why) {
  void* lib = dlopen("libEGL.so.1", RTLD_NOW | RTLD_GLOBAL);
  if (!lib) {
    *why = std::string("cannot load libEGL.so.1 (install libegl1 libegl-mesa0 libgl1-mesa-dri): ") + dlerror();
    return false;
  }
  resolve(lib, "eglGetProcAddress", g_egl.get_proc, "libEGL");
  resolve(lib, "eglInitialize", g_egl.initialize, "libEGL");
  resolve(lib, "eglChooseConfig", g_egl.choose_config, "libEGL");
  resolve(lib, "eglBindAPI", g_egl.bind_api, "libEGL");
  resolve(lib, "eglCreateContext", g_egl.create_context, "libEGL");
  resolve(lib, "eglMakeCurrent", g_egl.make_current, "libEGL");
  resolve(lib, "eglDestroyContext", g_egl.destroy_context, "libEGL");
  resolve(lib, "eglGetCurrentContext", g_egl.current, "libEGL");
  resolve(lib, "eglGetError", g_egl.get_error, "libEGL");
  auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(g_egl.get_proc("eglGetPlatformDisplayEXT"));
  if (!get_display) {
    *why = "EGL has no eglGetPlatformDisplayEXT";
    return false;
  }
  g_egl.display = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  EGLint major = 0, minor = 0;
  if (g_egl.display == EGL_NO_DISPLAY || !g_egl.initialize(g_egl.display, &major, &minor)) {
    *why = "EGL surfaceless display (EGL_PLATFORM_SURFACELESS_MESA) is unavailable";
    return false;
  }
  const EGLint attribs[] = {EGL_RED_SIZE,
                            8,
                            EGL_GREEN_SIZE,
                            8,
                            EGL_BLUE_SIZE,
                            8,
                            EGL_ALPHA_SIZE,
                            8,
                            EGL_DEPTH_SIZE,
                            24,
                            EGL_STENCIL_SIZE,
                            8,
                            EGL_RENDERABLE_TYPE,
                            EGL_OPENGL_BIT,
                            EGL_SURFACE_TYPE,
                            EGL_PBUFFER_BIT,
                            EGL_NONE};
  EGLint n = 0;
  if (!g_egl.choose_config(g_egl.display, attribs, &g_egl.config, 1, &n) || n < 1) {
    *why = "EGL has no RGBA8/depth24 OpenGL config";
    return false;
  }
  return true;
}

// Chooses (once) and loads the backend; later calls must agree with the first.
std::string select_backend(const std::string& requested, int llvmpipe_threads) {
  std::lock_guard<std::mutex> lock(g_backend_mu);
  if (!g_backend.empty()) {
    if (requested != "auto" && requested != g_backend)
      throw Error("sim.renderer=" + requested + ": this process already renders with " + g_backend +
                  " (one GL backend per process)");
    return g_backend;
  }
  if (requested != "auto" && requested != "osmesa" && requested != "egl")
    throw Error("sim.renderer=" + requested + ": unknown backend (auto, osmesa, egl)");
  // llvmpipe reads LP_NUM_THREADS when the first context is made; a user's setting wins.
  if (llvmpipe_threads > 0 && !std::getenv("LP_NUM_THREADS"))
    setenv("LP_NUM_THREADS", std::to_string(llvmpipe_threads).c_str(), 1);
  std::string why_osmesa, why_egl;
  if ((requested == "osmesa" || requested == "auto") && load_osmesa(&why_osmesa)) {
    g_backend = "osmesa";
  } else if ((requested == "egl" || requested == "auto") && load_egl(&why_egl)) {
    g_backend = "egl";
  } else {
    std::string why = why_osmesa.empty() ? why_egl : why_egl.empty() ? why_osmesa : why_osmesa + "; " + why_egl;
    throw Error("sim.renderer=" + requested + ": no offscreen OpenGL: " + why);
  }
  LOTUS_LOG(debug) << "offscreen rendering with " << g_backend;
  return g_backend;
}

}  // namespace

std::string active_gl_backend() {
  std::lock_guard<std::mutex> lock(g_backend_mu);
  return g_backend;
}

struct GlContext::Impl {
  OSMesaContext osmesa = nullptr;
  std::vector<unsigned char> buffer;  // OSMesa's window buffer (MuJoCo draws into its own FBO)
  EGLContext egl = EGL_NO_CONTEXT;
};

GlContext::GlContext(const std::string& backend, int llvmpipe_threads) : impl_(std::make_unique<Impl>()) {
  backend_ = select_backend(backend, llvmpipe_threads);
  if (backend_ == "osmesa") {
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           24,
                           OSMESA_STENCIL_BITS,
                           8,
                           OSMESA_PROFILE,
                           OSMESA_COMPAT_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           2,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           1,
                           0};
    impl_->osmesa = g_osmesa.create(attribs, nullptr);
    if (!impl_->osmesa) throw Error("offscreen rendering: OSMesaCreateContextAttribs failed");
    impl_->buffer.assign(16 * 16 * 4, 0);
  } else {
    if (!g_egl.bind_api(EGL_OPENGL_API)) throw Error("offscreen rendering: eglBindAPI(EGL_OPENGL_API) failed");
    impl_->egl = g_egl.create_context(g_egl.display, g_egl.config, EGL_NO_CONTEXT, nullptr);
    if (impl_->egl == EGL_NO_CONTEXT)
      throw Error("offscreen rendering: eglCreateContext failed (EGL error " + std::to_string(g_egl.get_error()) + ")");
  }
  make_current();
}

GlContext::~GlContext() {
  if (impl_->osmesa) g_osmesa.destroy(impl_->osmesa);
  if (impl_->egl != EGL_NO_CONTEXT) {
    if (g_egl.current() == impl_->egl)
      g_egl.make_current(g_egl.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    g_egl.destroy_context(g_egl.display, impl_->egl);
  }
}

void GlContext::make_current() {
  if (impl_->osmesa) {
    if (g_osmesa.current() == impl_->osmesa) return;
    if (!g_osmesa.make_current(impl_->osmesa, impl_->buffer.data(), GL_UNSIGNED_BYTE, 16, 16))
      throw Error("offscreen rendering: OSMesaMakeCurrent failed");
  } else {
    if (g_egl.current() == impl_->egl) return;
    if (!g_egl.make_current(g_egl.display, EGL_NO_SURFACE, EGL_NO_SURFACE, impl_->egl))
      throw Error("offscreen rendering: eglMakeCurrent failed (is the context current on another thread?)");
  }
}

Renderer::Renderer(const mjModel* m, const RenderSettings& settings)
    : settings_(settings), gl_(settings.backend, settings.llvmpipe_threads), ngeom_(m->ngeom) {
  install_mujoco_handlers();
  if (m->vis.global.offwidth < settings.image_size || m->vis.global.offheight < settings.image_size)
    throw Error("renderer: the model's offscreen buffer is smaller than sim.image_size=" +
                std::to_string(settings.image_size) + " (apply_render_settings first)");
  mjv_defaultScene(&scene_);
  mjr_defaultContext(&context_);
  mjv_defaultOption(&option_);
  mjv_makeScene(m, &scene_, 1000);
  try {
    // MuJoCo's GL loader fills process-wide function pointers: one context set-up at a time.
    static std::mutex make_mu;
    std::lock_guard<std::mutex> lock(make_mu);
    mjr_makeContext(m, &context_, mjFONTSCALE_50);
  } catch (...) {
    mjv_freeScene(&scene_);
    throw;
  }
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  scene_.flags[mjRND_SHADOW] = settings.shadow_size > 0;
  scene_.flags[mjRND_REFLECTION] = 0;
  scene_.flags[mjRND_SKYBOX] = 0;
  scene_.flags[mjRND_FOG] = 0;
}

Renderer::~Renderer() {
  try {
    gl_.make_current();
    mjr_freeContext(&context_);
  } catch (...) {
    // The context is current elsewhere: its GL objects go away with the context.
  }
  mjv_freeScene(&scene_);
}

void Renderer::render(const mjModel* m, mjData* d, const int* cameras, uint8_t* const* out, int n) {
  if (m->ngeom != ngeom_) throw Error("renderer: model of another scene (built for a different model)");
  gl_.make_current();
  mjrRect viewport{0, 0, settings_.image_size, settings_.image_size};
  mjvCamera cam;
  mjv_defaultCamera(&cam);
  cam.type = mjCAMERA_FIXED;
  for (int i = 0; i < n; ++i) {
    cam.fixedcamid = cameras[i];
    // The geometry is the same for every camera: build it once, then only move the camera.
    if (i == 0)
      mjv_updateScene(m, d, &option_, nullptr, &cam, mjCAT_ALL, &scene_);
    else
      mjv_updateCamera(m, d, &cam, &scene_);
    mjr_render(viewport, &scene_, &context_);
    mjr_readPixels(out[i], nullptr, viewport, &context_);
  }
}

}  // namespace lotus::sim
