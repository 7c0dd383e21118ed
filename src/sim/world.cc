#include "lotus/sim/world.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "lotus/core/strings.h"
#include "lotus/sim/assets.h"
#include "lotus/sim/render.h"

namespace lotus::sim {
namespace {

int lookup(const mjModel* m, int type, const std::string& name, const char* kind, const std::string& scene) {
  int id = mj_name2id(m, type, name.c_str());
  if (id >= 0) return id;
  int n = type == mjOBJ_BODY     ? m->nbody
          : type == mjOBJ_SITE   ? m->nsite
          : type == mjOBJ_JOINT  ? m->njnt
          : type == mjOBJ_GEOM   ? m->ngeom
          : type == mjOBJ_CAMERA ? m->ncam
                                 : m->nu;
  std::vector<std::string> names;
  for (int i = 0; i < n; ++i)
    if (const char* s = mj_id2name(m, type, i)) names.emplace_back(s);
  std::string hint = strings::closest(name, names);
  throw Error("scene " + scene + " has no " + kind + " named '" + name + "'" +
              (hint.empty() ? std::string() : " (did you mean '" + hint + "'?)"));
}

}  // namespace

World::World(const std::string& scene, const SimConfig& cfg) : scene_(scene), model_(load_scene(scene)) {
  model_->opt.timestep = 0.05 / cfg.substeps;
  apply_render_settings(model_.get(), render_settings(cfg));
  data_ = make_data(model_.get());
  mj_forward(model_.get(), data_.get());
}

int World::body(const std::string& n) const { return lookup(model(), mjOBJ_BODY, n, "body", scene_); }
int World::site(const std::string& n) const { return lookup(model(), mjOBJ_SITE, n, "site", scene_); }
int World::joint(const std::string& n) const { return lookup(model(), mjOBJ_JOINT, n, "joint", scene_); }
int World::geom(const std::string& n) const { return lookup(model(), mjOBJ_GEOM, n, "geom", scene_); }
int World::camera(const std::string& n) const { return lookup(model(), mjOBJ_CAMERA, n, "camera", scene_); }
int World::actuator(const std::string& n) const { return lookup(model(), mjOBJ_ACTUATOR, n, "actuator", scene_); }
bool World::has_body(const std::string& n) const { return mj_name2id(model(), mjOBJ_BODY, n.c_str()) >= 0; }
bool World::has_site(const std::string& n) const { return mj_name2id(model(), mjOBJ_SITE, n.c_str()) >= 0; }

int World::state_size() const {
  const mjModel* m = model();
  return 1 + m->nq + m->nv + m->na + 7 * m->nmocap + m->nu + m->nv;
}

std::vector<double> World::state() const {
  std::vector<double> s(static_cast<size_t>(state_size()));
  get_state(s.data());
  return s;
}

void World::get_state(double* out) const {
  const mjModel* m = model();
  const mjData* d = data();
  double* p = out;
  auto put = [&p](const double* src, int n) {
    std::memcpy(p, src, sizeof(double) * static_cast<size_t>(n));
    p += n;
  };
  *p++ = d->time;
  put(d->qpos, m->nq);
  put(d->qvel, m->nv);
  put(d->act, m->na);
  put(d->mocap_pos, 3 * m->nmocap);
  put(d->mocap_quat, 4 * m->nmocap);
  put(d->ctrl, m->nu);
  put(d->qacc_warmstart, m->nv);
}

void World::set_state(const double* s, int n) {
  if (n != state_size())
    throw Error("scene " + scene_ + ": a state of size " + std::to_string(n) + " does not fit (expected " +
                std::to_string(state_size()) + ")");
  const mjModel* m = model();
  mjData* d = data();
  const double* p = s;
  auto get = [&p](double* dst, int k) {
    std::memcpy(dst, p, sizeof(double) * static_cast<size_t>(k));
    p += k;
  };
  auto write_all = [&] {
    p = s;
    d->time = *p++;
    get(d->qpos, m->nq);
    get(d->qvel, m->nv);
    get(d->act, m->na);
    get(d->mocap_pos, 3 * m->nmocap);
    get(d->mocap_quat, 4 * m->nmocap);
    get(d->ctrl, m->nu);
    get(d->qacc_warmstart, m->nv);
  };
  write_all();
  // mj_forward renormalises quaternions in qpos and refines qacc_warmstart (last-bit changes):
  // write the saved values back so the next step starts exactly where the saved trajectory did.
  forward();
  write_all();
}

void World::forward() { mj_forward(model(), data()); }

void World::update_positions() { mj_fwdPosition(model(), data()); }

Vec3 World::body_pos(int b) const {
  const double* p = data()->xpos + 3 * b;
  return {p[0], p[1], p[2]};
}
Quat World::body_quat(int b) const {
  const double* q = data()->xquat + 4 * b;
  return {q[0], q[1], q[2], q[3]};
}
Vec3 World::site_pos(int s) const {
  const double* p = data()->site_xpos + 3 * s;
  return {p[0], p[1], p[2]};
}
const double* World::site_mat(int s) const { return data()->site_xmat + 9 * s; }
Vec3 World::site_size(int s) const {
  const double* z = model()->site_size + 3 * s;
  return {z[0], z[1], z[2]};
}
double World::joint_qpos(int j) const { return data()->qpos[model()->jnt_qposadr[j]]; }

bool World::is_in_subtree(int body, int root) const {
  const mjModel* m = model();
  while (body > 0) {
    if (body == root) return true;
    body = m->body_parentid[body];
  }
  return root == 0;
}

bool World::in_contact(int a, int b) const {
  const mjModel* m = model();
  const mjData* d = data();
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    if (c.exclude) continue;
    int b1 = m->geom_bodyid[c.geom1], b2 = m->geom_bodyid[c.geom2];
    if ((is_in_subtree(b1, a) && is_in_subtree(b2, b)) || (is_in_subtree(b1, b) && is_in_subtree(b2, a))) return true;
  }
  return false;
}

namespace {

// Corners of a box geom (or the bounding box of another type) in the frame given by (pos, mat).
void extend_box(Box& box, const mjModel* m, int g, const double* pos, const double* mat) {
  const double* s = m->geom_size + 3 * g;
  double half[3];
  switch (m->geom_type[g]) {
    case mjGEOM_BOX:
      half[0] = s[0];
      half[1] = s[1];
      half[2] = s[2];
      break;
    case mjGEOM_SPHERE:
      half[0] = half[1] = half[2] = s[0];
      break;
    case mjGEOM_CAPSULE:
      half[0] = half[1] = s[0];
      half[2] = s[0] + s[1];
      break;
    case mjGEOM_CYLINDER:
      half[0] = half[1] = s[0];
      half[2] = s[1];
      break;
    default:
      half[0] = half[1] = half[2] = m->geom_rbound[g];
      break;
  }
  for (int corner = 0; corner < 8; ++corner) {
    double local[3] = {corner & 1 ? half[0] : -half[0], corner & 2 ? half[1] : -half[1],
                       corner & 4 ? half[2] : -half[2]};
    double world[3];
    mju_rotVecMat(world, local, mat);
    for (int k = 0; k < 3; ++k) {
      box.lo[k] = std::min(box.lo[k], pos[k] + world[k]);
      box.hi[k] = std::max(box.hi[k], pos[k] + world[k]);
    }
  }
}

Box empty_box() {
  constexpr double inf = std::numeric_limits<double>::infinity();
  return Box{{inf, inf, inf}, {-inf, -inf, -inf}};
}

}  // namespace

Box World::collision_box(int b) const {
  const mjModel* m = model();
  const mjData* d = data();
  Box box = empty_box();
  for (int g = 0; g < m->ngeom; ++g) {
    if (!is_in_subtree(m->geom_bodyid[g], b) || (m->geom_contype[g] == 0 && m->geom_conaffinity[g] == 0)) continue;
    extend_box(box, m, g, d->geom_xpos + 3 * g, d->geom_xmat + 9 * g);
  }
  return box;
}

Box World::local_collision_box(int b) const {
  const mjModel* m = model();
  const mjData* d = data();
  Box box = empty_box();
  const double* bpos = d->xpos + 3 * b;
  const double* bmat = d->xmat + 9 * b;
  for (int g = 0; g < m->ngeom; ++g) {
    if (!is_in_subtree(m->geom_bodyid[g], b) || (m->geom_contype[g] == 0 && m->geom_conaffinity[g] == 0)) continue;
    // geom pose relative to the body: R_b^T (p_g - p_b), R_b^T R_g
    double rel[3], pos[3], mat[9];
    for (int k = 0; k < 3; ++k) rel[k] = d->geom_xpos[3 * g + k] - bpos[k];
    mju_mulMatTVec(pos, bmat, rel, 3, 3);
    mju_mulMatTMat(mat, bmat, d->geom_xmat + 9 * g, 3, 3, 3);
    extend_box(box, m, g, pos, mat);
  }
  return box;
}

void World::set_free_pose(int b, const Vec3& pos, const Quat& quat) {
  const mjModel* m = model();
  int j = m->body_jntadr[b];
  if (j < 0 || m->jnt_type[j] != mjJNT_FREE)
    throw Error("scene " + scene_ + ": body '" + mj_id2name(m, mjOBJ_BODY, b) + "' has no free joint");
  double* q = data()->qpos + m->jnt_qposadr[j];
  q[0] = pos[0];
  q[1] = pos[1];
  q[2] = pos[2];
  double n = std::sqrt(quat[0] * quat[0] + quat[1] * quat[1] + quat[2] * quat[2] + quat[3] * quat[3]);
  for (int k = 0; k < 4; ++k) q[3 + k] = quat[k] / n;
  double* v = data()->qvel + m->jnt_dofadr[j];
  for (int k = 0; k < 6; ++k) v[k] = 0;
}

void World::remove_from_play(int b) {
  mjModel* m = model();
  for (int g = 0; g < m->ngeom; ++g) {
    if (!is_in_subtree(m->geom_bodyid[g], b)) continue;
    m->geom_contype[g] = 0;
    m->geom_conaffinity[g] = 0;
    m->geom_group[g] = 5;  // not drawn (mjvOption enables groups 0-2)
  }
  // Hold it still where it is parked: cancel gravity at the centre of mass of each body.
  for (int i = 0; i < m->nbody; ++i) {
    if (!is_in_subtree(i, b)) continue;
    double* f = data()->xfrc_applied + 6 * i;
    f[0] = f[1] = 0;
    f[2] = -m->opt.gravity[2] * m->body_mass[i];
  }
}

}  // namespace lotus::sim
