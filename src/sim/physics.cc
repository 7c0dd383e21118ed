#include "lotus/sim/physics.h"

#include <atomic>
#include <mutex>

#include "lotus/core/log.h"

namespace lotus::sim {
namespace {

std::atomic<uint64_t> g_warnings{0};
std::mutex g_last_mu;
std::string g_last_warning;

// MuJoCo 2.2's box-box collider sometimes returns phantom contacts: points far outside the smaller
// box with a depth of a large part of the bigger box (e.g. a can resting on the table, reported
// 0.6 m deep at the table's corner), which launch resting objects. Such a contact cannot be real:
// we drop contacts deeper than the smaller box is thick, or whose point lies outside either box
// (tolerance: half the depth plus the margin). Every other contact is kept as MuJoCo made it.
mjfCollision g_box_box = nullptr;

bool inside_box(const mjModel* m, const mjData* d, int g, const mjtNum* p, mjtNum tol) {
  const mjtNum* c = d->geom_xpos + 3 * g;
  const mjtNum* R = d->geom_xmat + 9 * g;
  const mjtNum* size = m->geom_size + 3 * g;
  mjtNum diff[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
  for (int k = 0; k < 3; ++k) {
    mjtNum local = R[k] * diff[0] + R[3 + k] * diff[1] + R[6 + k] * diff[2];
    if (local > size[k] + tol || local < -size[k] - tol) return false;
  }
  return true;
}

int sane_box_box(const mjModel* m, const mjData* d, mjContact* con, int g1, int g2, mjtNum margin) {
  int n = g_box_box(m, d, con, g1, g2, margin);
  const mjtNum* s1 = m->geom_size + 3 * g1;
  const mjtNum* s2 = m->geom_size + 3 * g2;
  mjtNum thin = 2 * mju_min(mju_min(mju_min(s1[0], s1[1]), s1[2]), mju_min(mju_min(s2[0], s2[1]), s2[2]));
  int kept = 0;
  for (int i = 0; i < n; ++i) {
    mjtNum depth = -con[i].dist;
    mjtNum tol = mju_max(depth, 0) / 2 + margin + 1e-3;
    if (depth > thin || !inside_box(m, d, g1, con[i].pos, tol) || !inside_box(m, d, g2, con[i].pos, tol)) continue;
    if (kept != i) con[kept] = con[i];
    ++kept;
  }
  return kept;
}

void on_error(const char* msg) { throw MujocoError(std::string("MuJoCo: ") + msg); }

void on_warning(const char* msg) {
  g_warnings.fetch_add(1);
  {
    std::lock_guard<std::mutex> lock(g_last_mu);
    g_last_warning = msg;
  }
  LOTUS_LOG(warn) << "MuJoCo warning: " << msg;
}

}  // namespace

void install_mujoco_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = on_error;
    mju_user_warning = on_warning;
    g_box_box = mjCOLLISIONFUNC[mjGEOM_BOX][mjGEOM_BOX];
    mjCOLLISIONFUNC[mjGEOM_BOX][mjGEOM_BOX] = sane_box_box;
  });
}

uint64_t mujoco_warning_count() { return g_warnings.load(); }

std::string last_mujoco_warning() {
  std::lock_guard<std::mutex> lock(g_last_mu);
  return g_last_warning;
}

ModelPtr copy_model(const mjModel* m) {
  install_mujoco_handlers();
  ModelPtr copy(mj_copyModel(nullptr, m));
  if (!copy) throw MujocoError("MuJoCo: mj_copyModel failed (out of memory?)");
  return copy;
}

DataPtr make_data(const mjModel* m) {
  install_mujoco_handlers();
  DataPtr d(mj_makeData(m));
  if (!d) throw MujocoError("MuJoCo: mj_makeData failed (out of memory?)");
  return d;
}

}  // namespace lotus::sim
