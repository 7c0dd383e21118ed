// One scene's MuJoCo model and data: name lookups, full-state save/restore, and the geometry
// queries that predicates, initial states and scripted experts need. Each World owns its own model
// copy, so per-task edits (objects taken out of play, the burner colour) stay local.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "lotus/sim/physics.h"
#include "lotus/sim/sim_config.h"

namespace lotus::sim {

using Vec3 = std::array<double, 3>;
using Quat = std::array<double, 4>;  // w, x, y, z (MuJoCo order)

// An axis-aligned box (world frame unless said otherwise).
struct Box {
  Vec3 lo{}, hi{};
  Vec3 center() const { return {(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2}; }
};

class World {
 public:
  // Loads scene asset `scene` (e.g. "tabletop/goal_scene.xml") with the physics settings of `cfg`
  // (timestep = 0.05 s / substeps) and the render settings written into the model.
  World(const std::string& scene, const SimConfig& cfg);

  mjModel* model() { return model_.get(); }
  const mjModel* model() const { return model_.get(); }
  mjData* data() { return data_.get(); }
  const mjData* data() const { return data_.get(); }
  const std::string& scene() const { return scene_; }

  // Ids by name; a lotus::Error names the scene, the kind and the closest existing name.
  int body(const std::string& name) const;
  int site(const std::string& name) const;
  int joint(const std::string& name) const;
  int geom(const std::string& name) const;
  int camera(const std::string& name) const;
  int actuator(const std::string& name) const;
  bool has_body(const std::string& name) const;
  bool has_site(const std::string& name) const;

  // Full simulator state: [time, qpos(nq), qvel(nv), act(na), mocap_pos(3*nmocap),
  // mocap_quat(4*nmocap), ctrl(nu), qacc_warmstart(nv)]. Restoring it reproduces the following
  // trajectory bit for bit (the solver's warm start is part of it).
  int state_size() const;
  std::vector<double> state() const;
  void get_state(double* out) const;
  // Sets the state and recomputes positions and contacts (mj_forward). Size must match.
  void set_state(const double* s, int n);
  void set_state(const std::vector<double>& s) { set_state(s.data(), static_cast<int>(s.size())); }
  // Full mj_forward (changes qacc_warmstart), and positions + contacts only (mj_fwdPosition:
  // leaves the solver's warm start alone, so stepping is unaffected by observing).
  void forward();
  void update_positions();

  // Poses (valid after forward/step).
  Vec3 body_pos(int b) const;
  Quat body_quat(int b) const;
  Vec3 site_pos(int s) const;
  const double* site_mat(int s) const;  // 3x3 row-major rotation
  Vec3 site_size(int s) const;
  double joint_qpos(int j) const;

  // True when a geom of the subtree of body a touches a geom of the subtree of body b.
  bool in_contact(int body_a, int body_b) const;
  // World-frame bounding box of the collision geoms of body b's subtree.
  Box collision_box(int b) const;
  // Bounding box in body b's own frame (object dimensions; origin at the bottom centre for objects).
  Box local_collision_box(int b) const;

  // Free-joint objects: sets pose (and zero velocity) of a body with a free joint.
  void set_free_pose(int b, const Vec3& pos, const Quat& quat);
  // Takes a free-joint body out of play: no contacts, not drawn, gravity cancelled, parked.
  void remove_from_play(int b);

 private:
  bool is_in_subtree(int body, int root) const;

  std::string scene_;
  ModelPtr model_;
  DataPtr data_;
};

}  // namespace lotus::sim
