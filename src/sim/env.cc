#include "lotus/sim/env.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <tuple>

#include "lotus/core/rng.h"
#include "lotus/core/strings.h"
#include "lotus/sim/render.h"
#include "rotation.h"

namespace lotus::sim {
namespace {

// The controller's target stays this close to the actual joint values.
constexpr double kLeadPosition = 0.03;
constexpr double kLeadRotation = 0.3;
// Finger servo targets: open (per finger, m from closed) and closed (a little past contact, for grip force).
constexpr double kFingerOpen = 0.05;
constexpr double kFingerClosed = -0.01;
// Zero-action control steps that let a freshly placed initial state come to rest.
constexpr int kSettleSteps = 10;

const char* kArmJoints[6] = {"gripper_x", "gripper_y", "gripper_z", "gripper_yaw", "gripper_pitch", "gripper_roll"};

// Fixed initial states, computed once per process: (suite, task, init_seed, substeps, index) -> state.
std::mutex g_init_mu;
std::map<std::tuple<std::string, std::string, uint64_t, int, int>, std::vector<double>> g_init_cache;

double clampd(double v, double lo, double hi) { return std::max(lo, std::min(hi, v)); }

}  // namespace

Env::Env(const Task& task, const SimConfig& cfg) : Env(task, cfg, cfg.render) {}

Env::Env(const Task& task, const SimConfig& cfg, bool render)
    : task_(&task), suite_(&get_suite(task.suite)), cfg_(cfg), world_(task.scene, cfg) {
  const mjModel* m = world_.model();
  gripper_body_ = world_.body("gripper");
  ee_site_ = world_.site("ee");
  for (int i = 0; i < 6; ++i) {
    arm_joints_[i] = world_.joint(kArmJoints[i]);
    arm_actuators_[i] = world_.actuator(kArmJoints[i]);
    velocity_actuators_[i] = world_.actuator(std::string(kArmJoints[i]) + "_vel");
  }
  finger_joints_ = {world_.joint("finger_left"), world_.joint("finger_right")};
  finger_actuators_ = {world_.actuator("finger_left"), world_.actuator("finger_right")};
  // A suite's object or fixture joint that this task's scene does not have is -1: zeros in the
  // observation (the kitchen suite's scenes each hold a few of its objects and fixtures).
  for (const auto& o : suite_->objects) object_bodies_.push_back(world_.has_body(o) ? world_.body(o) : -1);
  for (const auto& j : suite_->fixture_joints)
    fixture_joints_.push_back(mj_name2id(m, mjOBJ_JOINT, j.c_str()) >= 0 ? world_.joint(j) : -1);
  if (mj_name2id(m, mjOBJ_JOINT, "stove_knob") >= 0) {
    knob_joint_ = world_.joint("stove_knob");
    burner_geom_ = world_.geom("stove_burner");
  }
  // Objects of the scene that this task does not use leave the world.
  for (size_t i = 0; i < suite_->objects.size(); ++i)
    if (object_bodies_[i] >= 0 &&
        std::find(task.objects.begin(), task.objects.end(), suite_->objects[i]) == task.objects.end())
      world_.remove_from_play(object_bodies_[i]);
  for (const auto& o : task.objects)
    if (std::find(suite_->objects.begin(), suite_->objects.end(), o) == suite_->objects.end())
      throw Error("task " + task.name + ": object '" + o + "' is not one of suite " + suite_->name + "'s objects");
  for (const auto& f : task.fixture_init) {
    const int j = world_.joint(f.joint);
    const double* range = m->jnt_range + 2 * j;
    if (m->jnt_type[j] != mjJNT_SLIDE && m->jnt_type[j] != mjJNT_HINGE)
      throw Error("task " + task.name + ": fixture_init joint '" + f.joint + "' is not a slide or hinge joint");
    if (m->jnt_limited[j] && (f.value < range[0] || f.value > range[1]))
      throw Error(strings::format("task %s: fixture_init %s = %g is outside the joint's range [%g, %g]",
                                  task.name.c_str(), f.joint.c_str(), f.value, range[0], range[1]));
  }
  apply_gravity_compensation();
  cameras_ = {world_.camera("agentview"), world_.camera("eye_in_hand")};
  if (render) renderer_ = std::make_unique<Renderer>(m, render_settings(cfg_));
  // Start in fixed initial state 0 so the env is usable right away.
  reset_to_state(init_state(0));
}

Env::~Env() = default;

int Env::horizon() const { return std::max(1, static_cast<int>(std::lround(task_->horizon * cfg_.horizon_scale))); }

void Env::apply_gravity_compensation() {
  // The z servo carries the gripper's weight; hold it with a constant force so the servo's
  // stiffness goes into tracking. Constant, so a restored state steps exactly as the original.
  const mjModel* m = world_.model();
  double mass = 0;
  for (int b = 0; b < m->nbody; ++b) {
    int p = b;
    while (p > 0 && p != gripper_body_) p = m->body_parentid[p];
    if (p == gripper_body_) mass += m->body_mass[b];
  }
  int dof = m->jnt_dofadr[arm_joints_[2]];
  world_.data()->qfrc_applied[dof] = -m->opt.gravity[2] * mass;
}

void Env::place_objects(uint64_t seed) {
  mjModel* m = world_.model();
  mjData* d = world_.data();
  Rng rng(seed);
  // Home pose: qpos0 (gripper at its home, drawers closed, knob off), fingers open, at rest.
  for (int i = 0; i < m->nq; ++i) d->qpos[i] = m->qpos0[i];
  for (int i = 0; i < m->nv; ++i) d->qvel[i] = 0, d->qacc_warmstart[i] = 0;
  for (int i = 0; i < m->na; ++i) d->act[i] = 0;
  for (int i = 0; i < m->nu; ++i) d->ctrl[i] = 0;  // targets at home, velocity targets zero
  d->time = 0;
  d->qpos[m->jnt_qposadr[finger_joints_[0]]] = kFingerOpen;
  d->qpos[m->jnt_qposadr[finger_joints_[1]]] = -kFingerOpen;
  d->ctrl[finger_actuators_[0]] = kFingerOpen;
  d->ctrl[finger_actuators_[1]] = -kFingerOpen;
  for (const auto& f : task_->fixture_init) d->qpos[m->jnt_qposadr[world_.joint(f.joint)]] = f.value;
  world_.forward();

  struct Placed {
    double x, y, r;
  };
  std::vector<Placed> placed;
  for (const auto& pl : task_->placements) {
    int b = world_.body(pl.object);
    int s = world_.site(pl.region);
    Box local = world_.local_collision_box(b);
    double r = std::hypot(std::max(std::abs(local.lo[0]), std::abs(local.hi[0])),
                          std::max(std::abs(local.lo[1]), std::abs(local.hi[1])));
    Vec3 c = world_.site_pos(s), size = world_.site_size(s);
    bool ok = false;
    for (int attempt = 0; attempt < 500 && !ok; ++attempt) {
      double x = rng.uniform(c[0] - size[0], c[0] + size[0]);
      double y = rng.uniform(c[1] - size[1], c[1] + size[1]);
      double yaw = rng.uniform(pl.yaw_lo, pl.yaw_hi);
      ok = std::all_of(placed.begin(), placed.end(),
                       [&](const Placed& p) { return std::hypot(p.x - x, p.y - y) > p.r + r + 0.01; });
      if (!ok) continue;
      // rest on the region's top face (bottom of the object at its local lo z)
      double z = c[2] + size[2] - local.lo[2] + 0.0005;
      world_.set_free_pose(b, {x, y, z}, {std::cos(yaw / 2), 0, 0, std::sin(yaw / 2)});
      placed.push_back({x, y, r});
    }
    if (!ok)
      throw Error("task " + task_->name + ": cannot place " + pl.object + " in region " + pl.region +
                  " without overlapping the objects placed before it");
  }
  world_.forward();
  settle();
}

void Env::settle() {
  Action zero{};
  zero[6] = -1;  // fingers open
  for (int i = 0; i < kSettleSteps; ++i) step(zero, nullptr);
  world_.data()->time = 0;
  world_.forward();
}

std::vector<double> Env::init_state(int i) {
  if (i < 0 || i >= cfg_.num_init_states)
    throw Error(strings::format("task %s: initial state %d does not exist (sim.num_init_states=%d)",
                                task_->name.c_str(), i, cfg_.num_init_states));
  auto key = std::make_tuple(suite_->name, task_->name, cfg_.init_seed, cfg_.substeps, i);
  {
    std::lock_guard<std::mutex> lock(g_init_mu);
    auto it = g_init_cache.find(key);
    if (it != g_init_cache.end()) return it->second;
  }
  // Computed with this env's physics, which is put back afterwards.
  std::vector<double> saved = world_.state();
  int saved_steps = steps_;
  place_objects(derive_seed(cfg_.init_seed, "init/" + suite_->name + "/" + task_->name + "/" + std::to_string(i)));
  std::vector<double> s = world_.state();
  world_.set_state(saved);
  steps_ = saved_steps;
  after_physics();
  std::lock_guard<std::mutex> lock(g_init_mu);
  g_init_cache.emplace(key, s);
  return s;
}

Observation Env::reset(int init_index) { return reset_to_state(init_state(init_index)); }

Observation Env::reset_sampled(uint64_t seed) {
  place_objects(derive_seed(seed, "sampled/" + suite_->name + "/" + task_->name));
  steps_ = 0;
  after_physics();
  return observe();
}

Observation Env::reset_to_state(const std::vector<double>& state) {
  world_.set_state(state);
  steps_ = 0;
  after_physics();
  return observe();
}

void Env::set_state(const std::vector<double>& s) {
  world_.set_state(s);
  after_physics();
}

void Env::after_physics() {
  // The burner glows while the knob is on (a visual cue for the cameras, as LIBERO's stove).
  if (knob_joint_ >= 0) {
    bool on = world_.joint_qpos(knob_joint_) >= kKnobOn;
    float* rgba = world_.model()->geom_rgba + 4 * burner_geom_;
    rgba[0] = on ? 0.95f : 0.38f;
    rgba[1] = on ? 0.25f : 0.38f;
    rgba[2] = on ? 0.08f : 0.40f;
  }
}

StepResult Env::step(const Action& action_in, Observation* obs) {
  mjModel* m = world_.model();
  mjData* d = world_.data();
  StepResult r;
  Action a;
  for (int i = 0; i < kActionDim; ++i) {
    double v = std::isfinite(action_in[i]) ? action_in[i] : 0.0;
    if (v < -1 || v > 1 || !std::isfinite(action_in[i])) r.clipped = true;
    a[i] = clampd(v, -1, 1);
  }
  // Current targets and actual joint values of the six Cartesian joints.
  double old_t[6], new_t[6], q[6];
  for (int i = 0; i < 6; ++i) {
    old_t[i] = d->ctrl[arm_actuators_[i]];
    q[i] = d->qpos[m->jnt_qposadr[arm_joints_[i]]];
  }
  // Position: delta in the world frame (the slides are world-aligned).
  for (int i = 0; i < 3; ++i)
    new_t[i] = clampd(old_t[i] + kMaxTranslation * a[i], q[i] - kLeadPosition, q[i] + kLeadPosition);
  // Rotation: world-frame axis-angle delta composed with the target rotation, as robosuite's OSC.
  Mat3 R = euler_zyx_to_mat(old_t[3], old_t[4], old_t[5]);
  Mat3 Rn = mat_mul(axis_angle_to_mat({kMaxRotation * a[3], kMaxRotation * a[4], kMaxRotation * a[5]}), R);
  Vec3 e = mat_to_euler_zyx(Rn, old_t[3]);
  for (int i = 0; i < 3; ++i) new_t[3 + i] = clampd(e[i], q[3 + i] - kLeadRotation, q[3 + i] + kLeadRotation);
  for (int i = 0; i < 6; ++i) {
    const double* range = m->actuator_ctrlrange + 2 * arm_actuators_[i];
    new_t[i] = clampd(new_t[i], range[0], range[1]);
  }
  // Gripper: -1 open ... +1 closed.
  double finger = kFingerOpen + (a[6] + 1) / 2 * (kFingerClosed - kFingerOpen);
  d->ctrl[finger_actuators_[0]] = finger;
  d->ctrl[finger_actuators_[1]] = -finger;
  // The targets move linearly over the substeps (smooth servo references); the velocity servos get
  // the target's velocity.
  const int n = cfg_.substeps;
  for (int i = 0; i < 6; ++i) d->ctrl[velocity_actuators_[i]] = (new_t[i] - old_t[i]) / kControlPeriod;
  for (int k = 1; k <= n; ++k) {
    double f = static_cast<double>(k) / n;
    for (int i = 0; i < 6; ++i) d->ctrl[arm_actuators_[i]] = old_t[i] + f * (new_t[i] - old_t[i]);
    mj_step(m, d);
  }
  world_.update_positions();
  after_physics();
  ++steps_;
  r.success = success();
  r.reward = r.success ? 1.0 : 0.0;
  if (obs) observe(*obs);
  return r;
}

bool Env::success() const { return evaluate_all(world_, task_->goal); }

void Env::fill_lowdim(Observation& obs) const {
  const mjModel* m = world_.model();
  const mjData* d = world_.data();
  const double* p = d->site_xpos + 3 * ee_site_;
  obs.ee_pos = {p[0], p[1], p[2]};
  double wxyz[4];
  mju_mat2Quat(wxyz, d->site_xmat + 9 * ee_site_);
  obs.ee_quat = {wxyz[1], wxyz[2], wxyz[3], wxyz[0]};
  Vec3 aa = quat_xyzw_to_axis_angle(obs.ee_quat);
  obs.ee_ori = {aa[0], aa[1], aa[2]};
  for (int i = 0; i < 3; ++i) obs.ee_states[i] = obs.ee_pos[i], obs.ee_states[3 + i] = obs.ee_ori[i];
  obs.gripper_states = {d->qpos[m->jnt_qposadr[finger_joints_[0]]], d->qpos[m->jnt_qposadr[finger_joints_[1]]]};
  obs.joint_states.resize(kJointStateDim);
  for (int i = 0; i < 6; ++i) obs.joint_states[i] = d->qpos[m->jnt_qposadr[arm_joints_[i]]];
  obs.object_states.resize(static_cast<size_t>(object_state_dim(*suite_)));
  size_t k = 0;
  for (int b : object_bodies_) {
    static_assert(kObjectPoseDim == 3 + 4, "an object's entry is its position and quaternion");
    for (int i = 0; i < 3; ++i) obs.object_states[k++] = b >= 0 ? d->xpos[3 * b + i] : 0.0;
    for (int i = 0; i < 4; ++i) obs.object_states[k++] = b >= 0 ? d->xquat[4 * b + i] : 0.0;
  }
  for (int j : fixture_joints_) obs.object_states[k++] = j >= 0 ? d->qpos[m->jnt_qposadr[j]] : 0.0;
}

Observation Env::observe() {
  Observation obs;
  observe(obs);
  return obs;
}

void Env::observe(Observation& obs) {
  if (renderer_) {
    observe(obs, *renderer_);
    return;
  }
  fill_lowdim(obs);
  obs.image_size = 0;
  obs.agentview.clear();
  obs.eye_in_hand.clear();
}

void Env::observe(Observation& obs, Renderer& renderer) {
  fill_lowdim(obs);
  const int s = renderer.image_size();
  obs.image_size = s;
  obs.agentview.resize(static_cast<size_t>(s * s * 3));
  obs.eye_in_hand.resize(static_cast<size_t>(s * s * 3));
  uint8_t* out[2] = {obs.agentview.data(), obs.eye_in_hand.data()};
  renderer.render(world_.model(), world_.data(), cameras_.data(), out, 2);
}

std::array<double, kRobotStateDim> Env::robot_state(const Observation& o) const {
  return {o.gripper_states[0], o.gripper_states[1], o.ee_pos[0],  o.ee_pos[1], o.ee_pos[2],
          o.ee_quat[0],        o.ee_quat[1],        o.ee_quat[2], o.ee_quat[3]};
}

Vec3 Env::target_position() const {
  const mjModel* m = world_.model();
  const mjData* d = world_.data();
  const double* home = m->body_pos + 3 * gripper_body_;
  return {home[0] + d->ctrl[arm_actuators_[0]], home[1] + d->ctrl[arm_actuators_[1]],
          home[2] + d->ctrl[arm_actuators_[2]]};
}

Vec3 Env::target_rotation() const {
  const mjData* d = world_.data();
  return {d->ctrl[arm_actuators_[3]], d->ctrl[arm_actuators_[4]], d->ctrl[arm_actuators_[5]]};
}

Vec3 Env::ee_offset() const {
  const double* p = world_.model()->site_pos + 3 * ee_site_;
  return {p[0], p[1], p[2]};
}

}  // namespace lotus::sim
