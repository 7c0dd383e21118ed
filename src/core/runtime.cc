#include "lotus/core/runtime.h"

#include <dlfcn.h>
#include <malloc.h>

#include <thread>

#include "lotus/core/strings.h"

namespace lotus::runtime {
namespace {
RuntimeInfo g_info;
bool g_malloc_done = false;
}  // namespace

std::string blas_name() {
  using GetConfig = char* (*)();
  if (auto f = reinterpret_cast<GetConfig>(dlsym(RTLD_DEFAULT, "openblas_get_config")))
    return std::string("OpenBLAS (") + strings::trim(f()) + ")";
  if (dlsym(RTLD_DEFAULT, "bli_info_get_version_str")) return "BLIS";
  if (dlsym(RTLD_DEFAULT, "MKL_Get_Version")) return "MKL";
  return "reference BLAS (slow: scripts/bootstrap installs libopenblas0-pthread)";
}

RuntimeInfo init(int threads, bool tune_malloc) {
  if (tune_malloc && !g_malloc_done) {
    // Keep freed memory in the heap instead of returning it to the OS.
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    mallopt(M_TOP_PAD, 64 << 20);
    g_malloc_done = true;
  }
  int hw = static_cast<int>(std::thread::hardware_concurrency());
  if (hw <= 0) hw = 1;
  int n = threads > 0 ? threads : hw;
  // LibTorch is looked up in the process rather than linked, so programs and tests without it
  // (datasets, simulator) do not pay its start-up cost. Same for OpenBLAS below.
  using SetInt = void (*)(int);
  using GetInt = int (*)();
  auto set_torch = reinterpret_cast<SetInt>(dlsym(RTLD_DEFAULT, "_ZN2at15set_num_threadsEi"));  // at::set_num_threads
  auto get_torch = reinterpret_cast<GetInt>(dlsym(RTLD_DEFAULT, "_ZN2at15get_num_threadsEv"));  // at::get_num_threads
  if (set_torch) set_torch(n);
  // OpenBLAS runs inside torch's OpenMP threads; its own pool would oversubscribe the cores.
  if (auto f = reinterpret_cast<SetInt>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) f(1);

  g_info.hardware_threads = hw;
  g_info.threads = get_torch ? get_torch() : 0;
  g_info.malloc_tuned = g_malloc_done;
  g_info.blas = blas_name();
  return g_info;
}

const RuntimeInfo& info() { return g_info; }

std::string describe(const RuntimeInfo& i) {
  return strings::format("runtime: %d of %d hardware threads for LibTorch, malloc %s, BLAS %s", i.threads,
                         i.hardware_threads, i.malloc_tuned ? "tuned (no mmap, trim 1 GiB)" : "default",
                         i.blas.c_str());
}

}  // namespace lotus::runtime
