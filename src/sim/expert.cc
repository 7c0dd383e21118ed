#include "lotus/sim/expert.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>

#include "lotus/core/rng.h"
#include "lotus/core/strings.h"
#include "rotation.h"

namespace lotus::sim {

const std::vector<std::string>& primitive_names() {
  static const std::vector<std::string> names = {"reach", "grasp", "lift", "carry",  "place",
                                                 "push",  "pull",  "turn", "retreat"};
  return names;
}

namespace {

constexpr double kGripOpen = -1.0, kGripClosed = 1.0;
constexpr double kTipBelowEe = 0.015;   // finger tips are 1.5 cm below the ee point
constexpr double kPalmAboveEe = 0.075;  // palm bottom is 7.5 cm above the ee point
constexpr double kMaxFingerOpening = 0.095;

// This demonstration's style.
struct Style {
  double speed;        // free moves: fraction of the largest step
  double fine_speed;   // descents onto objects and surfaces
  double noise;        // std of the translation action noise
  double hover;        // ee height above an object's top before descending
  double margin;       // clearance over obstacles while moving
  double release_gap;  // height of a held object's bottom over the surface when released
  double lift_extra;   // extra lift height
  int close_steps, open_steps;
  double via_prob;  // chance of a via point on free moves and carries
  double jitter;    // grasp point offsets (m)
};

Style draw_style(Rng& rng, double noise_scale) {
  Style s;
  s.speed = rng.uniform(0.25, 0.5);
  s.fine_speed = rng.uniform(0.12, 0.22);
  s.noise = rng.uniform(0.04, 0.12) * noise_scale;
  s.hover = rng.uniform(0.04, 0.08);
  s.margin = rng.uniform(0.04, 0.07);
  s.release_gap = rng.uniform(0.006, 0.018);
  s.lift_extra = rng.uniform(0.0, 0.04);
  s.close_steps = static_cast<int>(rng.randint(7, 12));
  s.open_steps = static_cast<int>(rng.randint(4, 8));
  s.via_prob = 0.5;
  s.jitter = rng.uniform(0.0, 0.004);
  return s;
}

struct Stage {
  enum class Type { move, gripper, push, call };
  Primitive prim = Primitive::reach;
  std::string name;
  Type type = Type::move;
  std::function<void(Stage&)> init;    // computes the goal when the stage starts
  std::function<void(Stage&)> update;  // Type::move: recomputes the goal before every step (a door's arc)
  std::function<bool()> until;         // Type::move: also done once this holds (a joint reached its goal)
  std::function<void()> call;          // Type::call: runs once, takes no step
  Vec3 goal{};                         // ee point goal
  double yaw = 0;                      // goal yaw of the gripper
  double grip = kGripOpen;
  double speed = 0.5;
  double rot_speed = 0;  // largest rotation step (fraction of 0.5 rad); 0 = max(speed, 0.3)
  double tol = 0.01;     // ee position tolerance (m)
  double noise = 1.0;    // factor on the style's action noise (small near contact)
  int max_steps = 60;
  int hold_steps = 0;  // Type::gripper
  // Type::push
  int push_body = -1, push_region = -1;
  double push_radius = 0, push_z = 0;
  bool started = false;
  int count = 0;
};

double yaw_of(const Quat& q) {
  return std::atan2(2 * (q[0] * q[3] + q[1] * q[2]), 1 - 2 * (q[2] * q[2] + q[3] * q[3]));
}

double nearest_equivalent(double yaw, double period, double reference) {
  double best = yaw, best_d = 1e9;
  for (int k = -8; k <= 8; ++k) {
    double c = yaw + k * period;
    if (std::abs(c - reference) < best_d) best_d = std::abs(c - reference), best = c;
  }
  return best;
}

}  // namespace

struct Expert::Impl {
  Env& env;
  World& w;
  Rng rng;
  Style style;
  Action clean{};  // the last action without its noise
  std::deque<Stage> stages;
  size_t next_subtask = 0;
  std::string subtask_label;
  int retries_left = 2;

  Impl(Env& e, uint64_t seed, double noise_scale) : env(e), w(e.world()), rng(seed) {
    style = draw_style(rng, noise_scale);
  }

  // ------------------------------------------------------------------ geometry helpers

  Vec3 ee() const {
    const double* p = w.data()->site_xpos + 3 * w.site("ee");
    return {p[0], p[1], p[2]};
  }

  // The table collides as a plane (geom "table_top").
  // Where the controller's target puts the ee point (the actual ee lags it under load).
  Vec3 target_ee() const {
    Vec3 t = env.target_position(), r = env.target_rotation(), off = env.ee_offset();
    Mat3 R = euler_zyx_to_mat(r[0], r[1], r[2]);
    return {t[0] + R[0] * off[0] + R[1] * off[1] + R[2] * off[2], t[1] + R[3] * off[0] + R[4] * off[1] + R[5] * off[2],
            t[2] + R[6] * off[0] + R[7] * off[1] + R[8] * off[2]};
  }

  double table_top() const { return w.data()->geom_xpos[3 * w.geom("table_top") + 2]; }

  bool ignored(int b, const std::vector<int>& ignore) const {
    const mjModel* m = w.model();
    for (int p = b; p > 0; p = m->body_parentid[p])
      for (int i : ignore)
        if (p == i) return true;
    return false;
  }

  // Highest obstacle top near the xy segment a-b (within `radius` + 2 cm), table top at least.
  double obstacle_top(const Vec3& a, const Vec3& b, double radius, std::vector<int> ignore) const {
    const mjModel* m = w.model();
    ignore.push_back(w.body("gripper"));
    ignore.push_back(w.body("table"));
    double top = table_top();
    for (int body = 1; body < m->nbody; ++body) {
      if (m->body_parentid[body] != 0 || ignored(body, ignore)) continue;
      Box box = w.collision_box(body);
      if (!(box.hi[2] > box.lo[2])) continue;
      double pad = radius + 0.02;
      for (int k = 0; k <= 24; ++k) {
        double f = k / 24.0, x = a[0] + f * (b[0] - a[0]), y = a[1] + f * (b[1] - a[1]);
        if (x > box.lo[0] - pad && x < box.hi[0] + pad && y > box.lo[1] - pad && y < box.hi[1] + pad) {
          top = std::max(top, box.hi[2]);
          break;
        }
      }
    }
    return top;
  }

  struct Grasp {
    double yaw;     // gripper yaw
    double height;  // ee height above the object's bottom
    double width;   // object width between the fingers
    double radius;  // footprint radius
    double top;     // object height
  };

  Grasp grasp_of(int body) const {
    Box lb = w.local_collision_box(body);
    double hx = std::max(std::abs(lb.lo[0]), std::abs(lb.hi[0]));
    double hy = std::max(std::abs(lb.lo[1]), std::abs(lb.hi[1]));
    double h = lb.hi[2] - lb.lo[2];
    double oyaw = yaw_of(w.body_quat(body));
    Grasp g;
    double current = env.target_rotation()[0];
    if (std::abs(hx - hy) < 0.004) {
      // square (or octagonal / cylindrical): any quarter turn puts the pads on flat faces
      g.yaw = nearest_equivalent(oyaw, kPi / 2, current);
      g.width = 2 * std::min(hx, hy);
    } else {
      // fingers close across the narrow side
      g.yaw = nearest_equivalent(hx > hy ? oyaw : oyaw + kPi / 2, kPi, current);
      g.width = 2 * std::min(hx, hy);
    }
    g.height = std::max({std::min(0.5 * h, h - 0.01), h - (kPalmAboveEe - 0.008), kTipBelowEe + 0.004});
    g.radius = std::hypot(hx, hy);
    g.top = h;
    return g;
  }

  // ------------------------------------------------------------------ stage builders

  Stage move(Primitive prim, std::string name, std::function<void(Stage&)> init, double grip, double speed,
             double tol = 0.01, int max_steps = 60) {
    Stage s;
    s.prim = prim;
    s.name = std::move(name);
    s.type = Stage::Type::move;
    s.init = std::move(init);
    s.grip = grip;
    s.speed = speed;
    s.tol = tol;
    s.max_steps = max_steps;
    return s;
  }

  // The closing move of a subtask: straight up by `up` from where the controller aims, gripper open,
  // at the yaw `yaw()` gives when the stage starts.
  Stage retreat_up(double up, std::function<double()> yaw) {
    return move(
        Primitive::retreat, "retreat",
        [this, up, yaw = std::move(yaw)](Stage& st) {
          Vec3 e = target_ee();
          st.goal = {e[0], e[1], e[2] + up};
          st.yaw = yaw();
        },
        kGripOpen, style.speed, 0.015, 30);
  }

  // A slow move near contact: little noise.
  Stage fine(Stage s) {
    s.noise = 0.25;
    return s;
  }

  Stage gripper(Primitive prim, std::string name, double grip, int steps) {
    Stage s;
    s.prim = prim;
    s.name = std::move(name);
    s.type = Stage::Type::gripper;
    s.grip = grip;
    s.hold_steps = steps;
    // hold the target where it is (moving it back to a lagging gripper would drag what is held)
    s.init = [this](Stage& st) {
      st.goal = target_ee();
      st.yaw = env.target_rotation()[0];
    };
    return s;
  }

  Stage call(std::string name, std::function<void()> f) {
    Stage s;
    s.type = Stage::Type::call;
    s.name = std::move(name);
    s.call = std::move(f);
    return s;
  }

  // Free-space travel to (xy, z) above things: rise if needed, an optional via point, then across.
  // `clear_z` is the lowest safe ee height along the way.
  void travel(std::vector<Stage>& out, Primitive prim, const std::string& what, double grip, const Vec3& to, double yaw,
              double clear_z) {
    auto shared_to = to;
    out.push_back(move(
        prim, what + " (rise)",
        [this, clear_z, yaw](Stage& st) {
          Vec3 p = ee();
          st.goal = {p[0], p[1], std::max(p[2], clear_z)};
          st.yaw = yaw;
        },
        grip, style.speed, 0.02));
    if (rng.bernoulli(style.via_prob)) {
      double side = rng.uniform(-0.04, 0.04), up = rng.uniform(0.0, 0.03);
      out.push_back(move(
          prim, what + " (via)",
          [this, shared_to, clear_z, side, up, yaw](Stage& st) {
            Vec3 p = ee();
            double dx = shared_to[0] - p[0], dy = shared_to[1] - p[1], n = std::hypot(dx, dy) + 1e-9;
            st.goal = {(p[0] + shared_to[0]) / 2 - side * dy / n, (p[1] + shared_to[1]) / 2 + side * dx / n,
                       std::max(clear_z, std::max(p[2], shared_to[2])) + up};
            st.yaw = yaw;
          },
          grip, style.speed, 0.03));
    }
    out.push_back(move(
        prim, what,
        [shared_to, yaw](Stage& st) {
          st.goal = shared_to;
          st.yaw = yaw;
        },
        grip, style.speed, 0.008));
  }

  // ------------------------------------------------------------------ subtasks

  // How the task's goal relates `object` to `target` (On unless an In predicate says otherwise).
  bool target_is_container(const std::string& object, const std::string& target) const {
    for (const auto& p : env.task().goal)
      if (p.kind == PredicateKind::in && p.a == object && p.b == target) return true;
    return false;
  }

  void plan_pick_place(const Subtask& t) {
    std::vector<Stage> out;
    const int obj = w.body(t.object);
    const bool to_site = w.has_site(t.target);
    const bool container = to_site && target_is_container(t.object, t.target);
    auto g = std::make_shared<Grasp>(grasp_of(obj));
    if (g->width > kMaxFingerOpening)
      throw Error("expert: " + t.object + " is too wide for the gripper (" + strings::format("%.3f", g->width) + " m)");
    auto start_bottom = std::make_shared<double>(w.body_pos(obj)[2]);
    auto offset = std::make_shared<double>(g->height);  // ee height over the object's bottom once held
    double jx = rng.uniform(-style.jitter, style.jitter), jy = rng.uniform(-style.jitter, style.jitter);
    double gap = style.release_gap;
    double drop_jx = rng.uniform(-0.3, 0.3), drop_jy = rng.uniform(-0.3, 0.3);

    // reach: above the object
    {
      Vec3 p = w.body_pos(obj);
      Vec3 above{p[0] + jx, p[1] + jy, p[2] + g->top + kTipBelowEe + style.hover};
      double clear = obstacle_top(ee(), above, 0.03, {}) + style.margin + kTipBelowEe;
      travel(out, Primitive::reach, "reach " + t.object, kGripOpen, above, g->yaw, clear);
    }
    // grasp: descend and close
    out.push_back(fine(move(
        Primitive::grasp, "grasp " + t.object + " (descend)",
        [this, obj, g, jx, jy](Stage& st) {
          Vec3 p = w.body_pos(obj);
          st.goal = {p[0] + jx, p[1] + jy, p[2] + g->height};
          st.yaw = g->yaw;
        },
        kGripOpen, style.fine_speed, 0.004, 50)));
    out.push_back(gripper(Primitive::grasp, "grasp " + t.object + " (close)", kGripClosed, style.close_steps));
    // lift: high enough to clear everything between here and the destination
    out.push_back(move(
        Primitive::lift, "lift " + t.object,
        [this, obj, g, offset, t](Stage& st) {
          Vec3 e = ee(), p = w.body_pos(obj);
          *offset = e[2] - p[2];
          Vec3 dest = destination(t, g, false);
          double clear_bottom =
              std::max(obstacle_top(e, dest, g->radius, {obj}), destination_surface(t, g)) + style.margin;
          st.goal = {e[0], e[1], std::max(e[2] + 0.06 + style.lift_extra, clear_bottom + *offset)};
          st.yaw = g->yaw;
        },
        kGripClosed, style.speed, 0.01));
    // a failed grasp (the object stayed down) starts over, at most twice per subtask
    out.push_back(call("check grasp of " + t.object, [this, obj, start_bottom, t] {
      if (w.body_pos(obj)[2] > *start_bottom + 0.02 || retries_left <= 0) return;
      --retries_left;
      std::vector<Stage> again;
      again.push_back(gripper(Primitive::retreat, "retry: open", kGripOpen, style.open_steps));
      stages.clear();
      for (auto& s : again) stages.push_back(std::move(s));
      --next_subtask;  // plan this subtask again from the new state
    }));
    if (t.from_front) {
      plan_insert(out, t, g, offset, gap, drop_jx, drop_jy);
      for (auto& s : out) stages.push_back(std::move(s));
      return;
    }
    // carry: above the release point, at the lift height
    out.push_back(move(
        Primitive::carry, "carry " + t.object,
        [this, g, t, drop_jx, drop_jy](Stage& st) {
          Vec3 e = ee();
          Vec3 dest = destination(t, g, false, drop_jx, drop_jy);
          st.goal = {dest[0], dest[1], e[2]};
          st.yaw = g->yaw;
        },
        kGripClosed, style.speed, 0.008, 80));
    // place: lower until the object is just above the surface, then open
    out.push_back(fine(move(
        Primitive::place, "place " + t.object + " (lower)",
        [this, g, t, offset, gap, drop_jx, drop_jy](Stage& st) {
          Vec3 dest = destination(t, g, false, drop_jx, drop_jy);
          st.goal = {dest[0], dest[1], destination_surface(t, g) + gap + *offset};
          st.yaw = g->yaw;
        },
        kGripClosed, style.fine_speed, 0.006, 50)));
    out.push_back(gripper(Primitive::place, "place " + t.object + " (open)", kGripOpen, style.open_steps));
    // retreat: straight up
    double up = rng.uniform(0.06, 0.1);
    out.push_back(retreat_up(up, [g] { return g->yaw; }));
    (void)container;
    for (auto& s : out) stages.push_back(std::move(s));
  }

  // Where the fingers close on a drawer's handle: the site `<drawer>_handle_grasp` where the scene has
  // one (the kitchen cabinet's short handles, grasped at their tip so the palm clears the drawer
  // fronts above), else the handle's centre. -1 without a site.
  int grasp_site(const std::string& drawer) const {
    const std::string name = drawer + "_handle_grasp";
    return w.has_site(name) ? w.site(name) : -1;
  }

  // The front (+x) face of the fixture that holds region `site`: the largest x of its root body's
  // own geoms (its shell; a door that swings out is a child body and does not count).
  double fixture_front(const std::string& site) const {
    const mjModel* m = w.model();
    const mjData* d = w.data();
    int root = m->site_bodyid[w.site(site)];
    while (root > 0 && m->body_parentid[root] != 0) root = m->body_parentid[root];
    double front = w.site_pos(w.site(site))[0] + w.site_size(w.site(site))[0];
    for (int g = 0; g < m->ngeom; ++g) {
      if (m->geom_bodyid[g] != root || (m->geom_contype[g] == 0 && m->geom_conaffinity[g] == 0)) continue;
      const double* R = d->geom_xmat + 9 * g;
      const double* size = m->geom_size + 3 * g;
      double hx = m->geom_type[g] == mjGEOM_BOX
                      ? std::abs(R[0]) * size[0] + std::abs(R[1]) * size[1] + std::abs(R[2]) * size[2]
                      : m->geom_rbound[g];
      front = std::max(front, d->geom_xpos[3 * g] + hx);
    }
    return front;
  }

  // The rest of a from-the-front pick_place once the object is lifted: carry it to a point in front
  // of the compartment, lower it to the compartment's height outside, slide it in along -x, set it
  // down and let go, slide the open gripper back out, then rise.
  void plan_insert(std::vector<Stage>& out, const Subtask& t, const std::shared_ptr<Grasp>& g,
                   const std::shared_ptr<double>& offset, double gap, double drop_jx, double drop_jy) {
    // the palm is 0.14 m long: in front by its half length whatever the yaw, and the object's radius
    auto front_x = [this, t, g] { return fixture_front(t.target) + 0.07 + g->radius + 0.02; };
    auto dest = [this, t, g, drop_jx, drop_jy] { return destination(t, g, false, drop_jx, drop_jy); };
    const double clearance = rng.uniform(0.008, 0.014);
    auto inside_z = [this, t, g, gap, clearance, offset] {
      return destination_surface(t, g) + gap + clearance + *offset;
    };
    out.push_back(move(
        Primitive::carry, "carry " + t.object + " (to the front)",
        [this, g, front_x, dest](Stage& st) {
          Vec3 e = ee(), d = dest();
          st.goal = {front_x(), d[1], e[2]};
          st.yaw = g->yaw;
        },
        kGripClosed, style.speed, 0.008, 80));
    out.push_back(fine(move(
        Primitive::carry, "carry " + t.object + " (down in front)",
        [g, front_x, dest, inside_z](Stage& st) {
          st.goal = {front_x(), dest()[1], inside_z()};
          st.yaw = g->yaw;
        },
        kGripClosed, style.speed, 0.006, 60)));
    out.push_back(fine(move(
        Primitive::carry, "carry " + t.object + " (in)",
        [g, dest, inside_z](Stage& st) {
          Vec3 d = dest();
          st.goal = {d[0], d[1], inside_z()};
          st.yaw = g->yaw;
        },
        kGripClosed, style.fine_speed, 0.006, 80)));
    out.push_back(fine(move(
        Primitive::place, "place " + t.object + " (lower)",
        [this, t, g, dest, gap, offset](Stage& st) {
          Vec3 d = dest();
          st.goal = {d[0], d[1], destination_surface(t, g) + gap + *offset};
          st.yaw = g->yaw;
        },
        kGripClosed, style.fine_speed, 0.006, 40)));
    out.push_back(gripper(Primitive::place, "place " + t.object + " (open)", kGripOpen, style.open_steps));
    out.push_back(fine(move(
        Primitive::retreat, "retreat (out)",
        [this, g, front_x](Stage& st) {
          Vec3 e = target_ee();
          st.goal = {front_x(), e[1], e[2] + 0.004};
          st.yaw = g->yaw;
        },
        kGripOpen, style.fine_speed, 0.01, 80)));
    double up = rng.uniform(0.06, 0.1);
    out.push_back(retreat_up(up, [g] { return g->yaw; }));
  }

  // The release point (xy) of a pick_place; z is the support surface.
  Vec3 destination(const Subtask& t, const std::shared_ptr<Grasp>& g, bool, double jx = 0, double jy = 0) const {
    (void)g;
    if (w.has_site(t.target)) {
      int s = w.site(t.target);
      Vec3 c = w.site_pos(s), size = w.site_size(s);
      const double* R = w.site_mat(s);
      // offset and jitter (a fraction of the region) in the site frame
      double lx = t.offset_x + jx * std::min(size[0], 0.03), ly = t.offset_y + jy * std::min(size[1], 0.03);
      return {c[0] + R[0] * lx + R[1] * ly, c[1] + R[3] * lx + R[4] * ly, c[2]};
    }
    Vec3 p = w.body_pos(w.body(t.target));
    return {p[0], p[1], p[2]};
  }

  // Height of the surface the held object is released onto.
  double destination_surface(const Subtask& t, const std::shared_ptr<Grasp>&) const {
    if (w.has_site(t.target)) {
      int s = w.site(t.target);
      double cz = w.site_pos(s)[2], hz = w.site_size(s)[2];
      return target_is_container(t.object, t.target) ? cz - hz : cz + hz;
    }
    // onto an object: above its collision top (a bowl's rim; a plate's top)
    return w.collision_box(w.body(t.target)).hi[2];
  }

  // World direction in which a drawer's slide joint opens.
  Vec3 pull_axis(int drawer, int joint) const {
    const double* axis_local = w.model()->jnt_axis + 3 * joint;
    const double* R = w.data()->xmat + 9 * drawer;
    double ax[3];
    mju_rotVecMat(ax, axis_local, R);
    return {ax[0], ax[1], ax[2]};
  }

  // A drawer of the scene and what grasping its handle needs.
  struct DrawerParts {
    int drawer = -1, handle = -1, joint = -1;
    int root = -1;  // the fixture (the cabinet): the approach comes from the front, not over it
    double half_h = 0;
    std::function<Vec3()> handle_pos;  // where the fingers close on the handle
  };
  DrawerParts drawer_parts(const Subtask& t) const {
    DrawerParts p;
    p.drawer = w.body(t.object);
    p.handle = w.geom(t.object + "_handle");
    p.joint = w.model()->body_jntadr[p.drawer];
    if (p.joint < 0) throw Error("expert: drawer " + t.object + " has no joint");
    const mjModel* m = w.model();
    p.root = p.drawer;
    while (m->body_parentid[p.root] != 0) p.root = m->body_parentid[p.root];
    p.handle_pos = [this, handle = p.handle, grasp = grasp_site(t.object)] {
      const double* q = grasp >= 0 ? w.data()->site_xpos + 3 * grasp : w.data()->geom_xpos + 3 * handle;
      return Vec3{q[0], q[1], q[2]};
    };
    p.half_h = m->geom_size[3 * p.handle + 2];
    return p;
  }

  // Approach a drawer's handle from the front (against the pull direction, `front` m before it) at
  // its hover height (the handles of the other drawers stick out of the same face), descend and close.
  // `follow`: the last approach aims at where the handle is when it starts (a drawer something was
  // just dropped into may still move), not where it was when planned.
  void grasp_drawer_handle(std::vector<Stage>& out, const Subtask& t, const DrawerParts& p, double front, double yaw,
                           bool follow) {
    Vec3 h = p.handle_pos();
    Vec3 ax = pull_axis(p.drawer, p.joint);
    Vec3 above{h[0], h[1], h[2] + p.half_h + kTipBelowEe + style.hover};
    Vec3 before{above[0] + ax[0] * front, above[1] + ax[1] * front, above[2]};
    double clear = obstacle_top(ee(), before, 0.03, {p.root}) + style.margin + kTipBelowEe;
    travel(out, Primitive::reach, "reach " + t.object + " handle", kGripOpen, before, yaw, std::max(clear, above[2]));
    out.push_back(move(
        Primitive::reach, "reach " + t.object + " handle (in)",
        [this, above, yaw, follow, handle_pos = p.handle_pos, half_h = p.half_h](Stage& st) {
          if (follow) {
            Vec3 hp = handle_pos();
            st.goal = {hp[0], hp[1], hp[2] + half_h + kTipBelowEe + style.hover};
          } else {
            st.goal = above;
          }
          st.yaw = yaw;
        },
        kGripOpen, style.speed, 0.006));
    out.push_back(fine(move(
        Primitive::grasp, "grasp handle (descend)",
        [handle_pos = p.handle_pos, yaw](Stage& st) {
          Vec3 hp = handle_pos();
          st.goal = {hp[0], hp[1], hp[2] + 0.005};
          st.yaw = yaw;
        },
        kGripOpen, style.fine_speed, 0.004, 50)));
    out.push_back(gripper(Primitive::grasp, "grasp handle (close)", kGripClosed, style.close_steps));
  }

  // After letting go of a handle: back off along the pull direction by `back` (the fingers hang in
  // front of the drawer face).
  Stage back_off_drawer(const DrawerParts& p, double back) {
    return fine(move(
        Primitive::retreat, "back off",
        [this, drawer = p.drawer, joint = p.joint, back](Stage& st) {
          Vec3 ax = pull_axis(drawer, joint), e = target_ee();
          st.goal = {e[0] + ax[0] * back, e[1] + ax[1] * back, e[2] + ax[2] * back + 0.01};
          st.yaw = 0;
        },
        kGripOpen, style.fine_speed, 0.01, 30));
  }

  // A handle that slipped leaves the drawer short of its goal: when `done()` does not hold, rise by
  // `up` and plan the subtask again (twice at most).
  Stage retry_drawer_unless(const Subtask& t, std::function<bool()> done, double up) {
    return call("check drawer " + t.object, [this, done = std::move(done), up] {
      if (done() || retries_left <= 0) return;
      --retries_left;
      stages.clear();
      stages.push_back(move(
          Primitive::retreat, "retry: up",
          [this, up](Stage& st) {
            Vec3 e = ee();
            st.goal = {e[0], e[1], e[2] + up};
            st.yaw = 0;
          },
          kGripOpen, style.speed, 0.015, 30));
      --next_subtask;
    });
  }

  void plan_open_drawer(const Subtask& t) {
    std::vector<Stage> out;
    const DrawerParts p = drawer_parts(t);
    const int drawer = p.drawer, joint = p.joint;
    double yaw = 0;
    double pull = rng.uniform(0.14, 0.155);
    grasp_drawer_handle(out, t, p, rng.uniform(0.07, 0.1), yaw, /*follow=*/false);
    double pull_speed = rng.uniform(0.15, 0.25);
    out.push_back(fine(move(
        Primitive::pull, "pull " + t.object,
        [this, drawer, joint, pull, yaw](Stage& st) {
          Vec3 ax = pull_axis(drawer, joint);
          double q = w.joint_qpos(joint);
          Vec3 e = ee();
          double d = pull - q;
          st.goal = {e[0] + ax[0] * d, e[1] + ax[1] * d, e[2] + ax[2] * d};
          st.yaw = yaw;
        },
        kGripClosed, pull_speed, 0.008, 80)));
    out.push_back(gripper(Primitive::retreat, "release handle", kGripOpen, style.open_steps));
    double up = rng.uniform(0.06, 0.09);
    out.push_back(back_off_drawer(p, rng.uniform(0.03, 0.045)));
    out.push_back(retry_drawer_unless(
        t, [this, joint, pull] { return w.joint_qpos(joint) > pull - 0.02; }, up));
    out.push_back(retreat_up(up, [yaw] { return yaw; }));
    for (auto& s : out) stages.push_back(std::move(s));
  }

  // Grasp a drawer's handle from the front and push the drawer shut (its handle held, as a pull).
  void plan_close_drawer(const Subtask& t) {
    std::vector<Stage> out;
    const DrawerParts p = drawer_parts(t);
    const int drawer = p.drawer, joint = p.joint;
    const double yaw = 0;
    grasp_drawer_handle(out, t, p, rng.uniform(0.06, 0.09), yaw, /*follow=*/true);
    Stage shut = fine(move(
        Primitive::push, "push " + t.object + " shut",
        [this, drawer, joint, yaw](Stage& st) {
          Vec3 ax = pull_axis(drawer, joint), e = ee();
          double d = w.joint_qpos(joint) + 0.012;  // a little past shut: the joint's limit stops it
          st.goal = {e[0] - ax[0] * d, e[1] - ax[1] * d, e[2] - ax[2] * d};
          st.yaw = yaw;
        },
        kGripClosed, rng.uniform(0.15, 0.25), 0.006, 80));
    shut.until = [this, joint] { return w.joint_qpos(joint) <= 0.4 * kDrawerClosed; };
    out.push_back(std::move(shut));
    out.push_back(gripper(Primitive::retreat, "release handle", kGripOpen, style.open_steps));
    out.push_back(back_off_drawer(p, rng.uniform(0.03, 0.045)));
    double up = rng.uniform(0.06, 0.09);
    out.push_back(retry_drawer_unless(
        t, [this, joint] { return w.joint_qpos(joint) <= kDrawerClosed; }, up));
    out.push_back(retreat_up(up, [yaw] { return yaw; }));
    for (auto& s : out) stages.push_back(std::move(s));
  }

  // Travel to above a part (`part()`: its centre; `half_h` its half height) at hover height, descend
  // until the ee point is `dz` above its centre, and close the gripper; `yaw` is read when each stage starts.
  void grasp_from_above(std::vector<Stage>& out, const std::string& reach_name, const std::string& grasp_name,
                        std::function<Vec3()> part, double half_h, double dz, std::shared_ptr<double> yaw) {
    Vec3 c = part();
    Vec3 above{c[0], c[1], c[2] + half_h + kTipBelowEe + style.hover};
    double clear = obstacle_top(ee(), above, 0.03, {}) + style.margin + kTipBelowEe;
    travel(out, Primitive::reach, reach_name, kGripOpen, above, *yaw, clear);
    out.push_back(fine(move(
        Primitive::grasp, grasp_name + " (descend)",
        [part = std::move(part), yaw, dz](Stage& st) {
          Vec3 p = part();
          st.goal = {p[0], p[1], p[2] + dz};
          st.yaw = *yaw;
        },
        kGripOpen, style.fine_speed, 0.004, 50)));
    out.push_back(gripper(Primitive::grasp, grasp_name + " (close)", kGripClosed, style.close_steps));
  }

  // Grasp a hinged door's handle from above and swing the door about its hinge to `goal` radians:
  // each step the target is the handle's place a little further along its arc, the gripper turning
  // with the door.
  void plan_swing_door(const Subtask& t, bool open) {
    std::vector<Stage> out;
    const int door = w.body(t.object);
    const int joint = w.model()->body_jntadr[door];
    const int handle = w.geom(t.object + "_handle");
    if (joint < 0 || w.model()->jnt_type[joint] != mjJNT_HINGE)
      throw Error("expert: door " + t.object + " has no hinge joint");
    const mjModel* m = w.model();
    const double lo = m->jnt_range[2 * joint], hi = m->jnt_range[2 * joint + 1];
    const double goal = open ? std::min(t.amount, hi) : lo;
    auto handle_pos = [this, handle] {
      const double* p = w.data()->geom_xpos + 3 * handle;
      return Vec3{p[0], p[1], p[2]};
    };
    // the fingers close across the handle's thin (local y) side: the gripper's yaw is the handle's x axis
    auto handle_yaw = [this, handle] {
      const double* R = w.data()->geom_xmat + 9 * handle;
      return std::atan2(R[3], R[0]);
    };
    const double half_h = m->geom_size[3 * handle + 2];
    auto yaw = std::make_shared<double>(nearest_equivalent(handle_yaw(), kPi, env.target_rotation()[0]));
    grasp_from_above(out, "reach " + t.object + " handle", "grasp door handle", handle_pos, half_h, 0.005, yaw);
    const double step = rng.uniform(0.08, 0.12);  // radians the target leads the door
    const double beyond = open ? 0.0 : -0.04;     // shut: a little past closed (the limit stops it)
    Stage swing = fine(move(
        open ? Primitive::pull : Primitive::push, (open ? "swing open " : "swing shut ") + t.object, [](Stage&) {},
        kGripClosed, rng.uniform(0.2, 0.3), 0.01, 160));
    swing.update = [this, joint, goal, beyond, step, handle_yaw](Stage& st) {
      const mjData* d = w.data();
      const double q = w.joint_qpos(joint);
      const double dq = std::max(-step, std::min(step, goal + beyond - q));
      const double* pivot = d->xanchor + 3 * joint;
      const double* a = d->xaxis + 3 * joint;
      Vec3 e = ee();
      double v[3] = {e[0] - pivot[0], e[1] - pivot[1], e[2] - pivot[2]};
      double axv[3] = {a[1] * v[2] - a[2] * v[1], a[2] * v[0] - a[0] * v[2], a[0] * v[1] - a[1] * v[0]};
      double av = a[0] * v[0] + a[1] * v[1] + a[2] * v[2], c = std::cos(dq), sn = std::sin(dq);
      for (int i = 0; i < 3; ++i) st.goal[i] = pivot[i] + v[i] * c + axv[i] * sn + a[i] * av * (1 - c);
      st.yaw = nearest_equivalent(handle_yaw(), kPi, env.target_rotation()[0]) + a[2] * dq;
    };
    swing.until = [this, joint, goal, open] {
      const double q = w.joint_qpos(joint);
      return open ? q >= goal - 0.03 : q <= 0.4 * kDoorClosed;
    };
    out.push_back(std::move(swing));
    out.push_back(gripper(Primitive::retreat, "release door handle", kGripOpen, style.open_steps));
    double up = rng.uniform(0.06, 0.1);
    // A handle that slipped leaves the door short of its goal: rise, then swing again (twice at most).
    out.push_back(call("check door " + t.object, [this, joint, goal, open, up] {
      const double q = w.joint_qpos(joint);
      if ((open ? q >= kDoorOpen + 0.1 || q >= goal - 0.05 : q <= kDoorClosed) || retries_left <= 0) return;
      --retries_left;
      stages.clear();
      stages.push_back(retreat_up(up, [this] { return env.target_rotation()[0]; }));
      --next_subtask;
    }));
    out.push_back(retreat_up(up, [this] { return env.target_rotation()[0]; }));
    for (auto& s : out) stages.push_back(std::move(s));
  }

  void plan_push(const Subtask& t) {
    std::vector<Stage> out;
    const int obj = w.body(t.object);
    const int region = w.site(t.target);
    Box lb = w.local_collision_box(obj);
    double radius = std::max({std::abs(lb.lo[0]), lb.hi[0], std::abs(lb.lo[1]), lb.hi[1]});
    double push_z = table_top() + kTipBelowEe + rng.uniform(0.003, 0.006);
    double yaw = 0;
    auto pre_push = [this, obj, region, radius](double standoff) {
      Vec3 p = w.body_pos(obj), c = w.site_pos(region);
      double dx = c[0] - p[0], dy = c[1] - p[1], n = std::hypot(dx, dy) + 1e-9;
      return Vec3{p[0] - dx / n * (radius + 0.01 + standoff), p[1] - dy / n * (radius + 0.01 + standoff), p[2]};
    };
    double standoff = rng.uniform(0.015, 0.03);
    {
      Vec3 pp = pre_push(standoff);
      Vec3 above{pp[0], pp[1], push_z + style.hover + 0.03};
      double clear = obstacle_top(ee(), above, 0.03, {}) + style.margin + kTipBelowEe;
      travel(out, Primitive::reach, "reach behind " + t.object, kGripClosed, above, yaw, clear);
    }
    out.push_back(fine(move(
        Primitive::reach, "lower behind " + t.object,
        [pre_push, standoff, push_z, yaw](Stage& st) {
          Vec3 pp = pre_push(standoff);
          st.goal = {pp[0], pp[1], push_z};
          st.yaw = yaw;
        },
        kGripClosed, style.fine_speed, 0.006, 50)));
    Stage p;
    p.prim = Primitive::push;
    p.name = "push " + t.object;
    p.type = Stage::Type::push;
    p.push_body = obj;
    p.push_region = region;
    p.push_radius = radius;
    p.push_z = push_z;
    p.yaw = yaw;
    p.grip = kGripClosed;
    p.speed = rng.uniform(0.15, 0.25);
    p.max_steps = 150;
    p.init = [](Stage&) {};
    out.push_back(std::move(p));
    double up = rng.uniform(0.06, 0.1);
    out.push_back(retreat_up(up, [yaw] { return yaw; }));
    for (auto& s : out) stages.push_back(std::move(s));
  }

  void plan_turn_knob(const Subtask& t) {
    std::vector<Stage> out;
    const int knob = w.body(t.object);
    const int joint = w.model()->body_jntadr[knob];
    const int bar = w.geom(t.object + "_bar");
    auto bar_pos = [this, bar] {
      const double* p = w.data()->geom_xpos + 3 * bar;
      return Vec3{p[0], p[1], p[2]};
    };
    const double half_h = w.model()->geom_size[3 * bar + 2];
    auto yaw = std::make_shared<double>(nearest_equivalent(w.joint_qpos(joint), kPi, env.target_rotation()[0]));
    grasp_from_above(out, "reach " + t.object, "grasp knob", bar_pos, half_h, 0.006, yaw);
    double amount = t.amount * rng.uniform(0.95, 1.05);
    // A slow, steady turn (about 0.03 rad per step: about 20 steps for the stove) so that turning is a
    // motion of its own in the demonstrations, long enough for skill discovery to see it.
    double turn_speed = rng.uniform(0.05, 0.07);
    Stage turn = fine(move(
        Primitive::turn, "turn " + t.object,
        [this, yaw, amount](Stage& st) {
          st.goal = ee();
          st.yaw = *yaw + amount;
        },
        kGripClosed, turn_speed, 0.01, 80));
    turn.rot_speed = turn_speed;
    out.push_back(std::move(turn));
    out.push_back(gripper(Primitive::retreat, "release knob", kGripOpen, style.open_steps));
    double up = rng.uniform(0.06, 0.1);
    out.push_back(retreat_up(up, [yaw, amount] { return *yaw + amount; }));
    for (auto& s : out) stages.push_back(std::move(s));
  }

  bool plan_next_subtask() {
    const auto& plan = env.task().plan;
    if (next_subtask >= plan.size()) return false;
    const Subtask& t = plan[next_subtask++];
    subtask_label = t.object + (t.target.empty() ? "" : " -> " + t.target);
    switch (t.kind) {
      case Subtask::Kind::pick_place:
        plan_pick_place(t);
        break;
      case Subtask::Kind::open_drawer:
        plan_open_drawer(t);
        break;
      case Subtask::Kind::push:
        plan_push(t);
        break;
      case Subtask::Kind::turn_knob:
        plan_turn_knob(t);
        break;
      case Subtask::Kind::close_drawer:
        plan_close_drawer(t);
        break;
      case Subtask::Kind::open_door:
        plan_swing_door(t, true);
        break;
      case Subtask::Kind::close_door:
        plan_swing_door(t, false);
        break;
    }
    return true;
  }

  // ------------------------------------------------------------------ control

  // Action that moves the controller target toward (goal ee point, goal yaw).
  // Also sets `clean`: the same action without the noise.
  Action track(const Vec3& goal_ee, double goal_yaw, double grip, double speed, bool noisy, double noise_factor = 1.0,
               double rotation_speed = 0) {
    Action a{};
    Vec3 tp = env.target_position(), tr = env.target_rotation();
    // gripper origin for an ee goal with the gripper upright (pitch = roll = 0)
    Vec3 off = env.ee_offset();
    Mat3 Rg = euler_zyx_to_mat(goal_yaw, 0, 0);
    Vec3 goal_origin{goal_ee[0] - (Rg[0] * off[0] + Rg[1] * off[1] + Rg[2] * off[2]),
                     goal_ee[1] - (Rg[3] * off[0] + Rg[4] * off[1] + Rg[5] * off[2]),
                     goal_ee[2] - (Rg[6] * off[0] + Rg[7] * off[1] + Rg[8] * off[2])};
    double err[3], mx = 0;
    for (int i = 0; i < 3; ++i)
      err[i] = (goal_origin[i] - tp[i]) / kMaxTranslation, mx = std::max(mx, std::abs(err[i]));
    double scale = mx > speed ? speed / mx : 1.0;
    Vec3 e = ee();
    double dist = std::sqrt((goal_ee[0] - e[0]) * (goal_ee[0] - e[0]) + (goal_ee[1] - e[1]) * (goal_ee[1] - e[1]) +
                            (goal_ee[2] - e[2]) * (goal_ee[2] - e[2]));
    double sigma = noisy ? style.noise * noise_factor * std::min(1.0, dist / 0.05) : 0.0;
    for (int i = 0; i < 3; ++i) {
      clean[i] = err[i] * scale;
      a[i] = clean[i] + (sigma > 0 ? rng.normal(0, sigma) : 0.0);
    }
    Mat3 Rt = euler_zyx_to_mat(tr[0], tr[1], tr[2]);
    Vec3 w_err = mat_to_axis_angle(mat_mul(Rg, mat_transpose(Rt)));
    double rot_speed = rotation_speed > 0 ? rotation_speed : std::max(speed, 0.3);
    for (int i = 0; i < 3; ++i) a[3 + i] = std::max(-rot_speed, std::min(rot_speed, w_err[i] / kMaxRotation));
    a[6] = grip;
    for (int i = 3; i < kActionDim; ++i) clean[i] = a[i];
    for (int i = 0; i < kActionDim; ++i) {
      a[i] = std::max(-1.0, std::min(1.0, a[i]));
      clean[i] = std::max(-1.0, std::min(1.0, clean[i]));
    }
    return a;
  }

  bool move_done(const Stage& s) {
    Vec3 e = ee();
    double d = std::sqrt((s.goal[0] - e[0]) * (s.goal[0] - e[0]) + (s.goal[1] - e[1]) * (s.goal[1] - e[1]) +
                         (s.goal[2] - e[2]) * (s.goal[2] - e[2]));
    double yaw_err = std::abs(wrap_angle(s.yaw - env.target_rotation()[0]));
    double actual_yaw = env.world().joint_qpos(env.world().joint("gripper_yaw"));
    return d < s.tol && yaw_err < 0.03 && std::abs(wrap_angle(s.yaw - actual_yaw)) < 0.06;
  }

  bool next(ExpertAction* out) {
    for (int guard = 0; guard < 1000; ++guard) {
      if (stages.empty() && !plan_next_subtask()) return false;
      if (stages.empty()) continue;
      Stage& s = stages.front();
      if (s.type == Stage::Type::call) {
        auto f = s.call;
        stages.pop_front();
        f();
        continue;
      }
      if (!s.started) {
        s.init(s);
        s.started = true;
      }
      bool done = false;
      switch (s.type) {
        case Stage::Type::move:
          done = s.count >= s.max_steps || (s.until ? s.until() : move_done(s));
          break;
        case Stage::Type::gripper:
          done = s.count >= s.hold_steps;
          break;
        case Stage::Type::push:
          done = s.count >= s.max_steps || push_done(s);
          break;
        case Stage::Type::call:
          break;
      }
      if (done) {
        stages.pop_front();
        continue;
      }
      ++s.count;
      out->primitive = s.prim;
      if (s.type == Stage::Type::push) {
        out->action = push_action(s);
      } else {
        if (s.update) s.update(s);
        bool noisy = s.type == Stage::Type::move;
        out->action = track(s.goal, s.yaw, s.grip, s.speed, noisy, s.noise, s.rot_speed);
      }
      out->clean = clean;
      return true;
    }
    throw Error("expert: no progress in its plan for task " + env.task().name);
  }

  bool push_done(const Stage& s) const {
    Vec3 p = w.body_pos(s.push_body), c = w.site_pos(s.push_region), size = w.site_size(s.push_region);
    return std::abs(p[0] - c[0]) < 0.4 * size[0] && std::abs(p[1] - c[1]) < 0.4 * size[1];
  }

  Action push_action(Stage& s) {
    Vec3 p = w.body_pos(s.push_body), c = w.site_pos(s.push_region);
    double dx = c[0] - p[0], dy = c[1] - p[1], n = std::hypot(dx, dy) + 1e-9;
    dx /= n, dy /= n;
    // the pusher sits on the far side of the object, on the line through its centre, pressing in
    double back = s.push_radius + 0.01 - 0.015;
    Vec3 goal{p[0] - dx * back, p[1] - dy * back, s.push_z};
    return track(goal, s.yaw, s.grip, s.speed, false, 1.0, s.rot_speed);
  }

  std::string describe() const {
    if (stages.empty()) return subtask_label + ": (between subtasks)";
    return subtask_label + ": " + stages.front().name;
  }
};

Expert::Expert(Env& env, uint64_t seed, double noise_scale) : impl_(std::make_unique<Impl>(env, seed, noise_scale)) {}
Expert::~Expert() = default;
bool Expert::next(ExpertAction* out) { return impl_->next(out); }
std::string Expert::describe() const { return impl_->describe(); }

ExpertEpisode run_expert(Env& env, uint64_t seed, double noise_scale, int max_steps, bool record_observations,
                         ExpertLabel label, int success_hold) {
  if (success_hold < 0) throw Error("run_expert: success_hold must be 0 or more");
  ExpertEpisode ep;
  Expert expert(env, seed, noise_scale);
  Observation obs;
  if (record_observations) env.observe(obs);
  ExpertAction a;
  bool planning = true;  // the expert's plan has steps left
  int hold = -1;         // LIBERO's task_completion_hold_count: -1 = not solved, then counts down
  for (int t = 0; t < max_steps; ++t) {
    if (planning && !expert.next(&a)) {
      if (hold < 0) break;  // the plan is over and the goal does not hold: a failed episode
      planning = false;
    }
    if (!planning) {
      // Holding still once the plan is over: no motion, the last gripper command.
      const double grip = a.clean[kActionDim - 1];
      a.action.fill(0.0);
      a.action[kActionDim - 1] = grip;
      a.clean = a.action;
    }
    if (record_observations) ep.observations.push_back(obs);
    ep.states.push_back(env.state());
    ep.actions.push_back(label == ExpertLabel::clean ? a.clean : a.action);
    ep.primitives.push_back(static_cast<int32_t>(a.primitive));
    StepResult r = env.step(a.action, record_observations ? &obs : nullptr);
    ep.solved.push_back(r.success ? 1 : 0);
    ep.success = r.success;
    if (hold == 0) break;  // one step after the goal held success_hold more steps
    if (!r.success)
      hold = -1;
    else if (hold > 0)
      --hold;
    else
      hold = success_hold;
    // 0 ends at the first success (LIBERO's count with 0 would still record one more step).
    if (r.success && success_hold == 0) break;
  }
  return ep;
}

}  // namespace lotus::sim
