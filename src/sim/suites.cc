// The registered suites: tabletop-goal (LIBERO-Goal's ten tasks in LIBERO-Goal's order),
// tabletop-object (LIBERO-Object's ten pick-and-place-in-basket tasks, distractors varying) and
// tabletop-kitchen (the paper's LIBERO-50: LIBERO-100's 50 kitchen tasks in ten scenes, in the
// order of the reference's LIBERO_KITCHEN_EXP25..50 benchmarks).
#include <algorithm>
#include <cctype>
#include <cmath>

#include "lotus/core/error.h"
#include "lotus/core/strings.h"
#include "lotus/sim/task.h"

namespace lotus::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string spaced(const std::string& name) {
  std::string s = name;
  for (char& c : s)
    if (c == '_') c = ' ';
  return s;
}

Predicate pred(PredicateKind k, std::string a, std::string b = "") { return Predicate{k, std::move(a), std::move(b)}; }

Subtask pick_place(std::string object, std::string target, double ox = 0, double oy = 0) {
  Subtask s;
  s.kind = Subtask::Kind::pick_place;
  s.object = std::move(object);
  s.target = std::move(target);
  s.offset_x = ox;
  s.offset_y = oy;
  return s;
}
Subtask open_drawer(std::string drawer) {
  Subtask s;
  s.kind = Subtask::Kind::open_drawer;
  s.object = std::move(drawer);
  return s;
}
Subtask push(std::string object, std::string region) {
  Subtask s;
  s.kind = Subtask::Kind::push;
  s.object = std::move(object);
  s.target = std::move(region);
  return s;
}
Subtask turn_knob(std::string knob, double amount) {
  Subtask s;
  s.kind = Subtask::Kind::turn_knob;
  s.object = std::move(knob);
  s.amount = amount;
  return s;
}
Subtask close_drawer(std::string drawer) {
  Subtask s;
  s.kind = Subtask::Kind::close_drawer;
  s.object = std::move(drawer);
  return s;
}
Subtask open_door(std::string door, double angle) {
  Subtask s;
  s.kind = Subtask::Kind::open_door;
  s.object = std::move(door);
  s.amount = angle;
  return s;
}
Subtask close_door(std::string door) {
  Subtask s;
  s.kind = Subtask::Kind::close_door;
  s.object = std::move(door);
  return s;
}
Subtask pick_place_front(std::string object, std::string target, double ox = 0, double oy = 0) {
  Subtask s = pick_place(std::move(object), std::move(target), ox, oy);
  s.from_front = true;
  return s;
}

// Horizons: about 3x the scripted expert's mean episode length, rounded up to 50 steps, at least
// 150 (lengths printed by tests/sim/expert_test.cc); LIBERO evaluates every task for 600 steps
// (about 4-5x its human demonstrations). sim.horizon_scale scales them all.
Suite make_goal_suite() {
  Suite s;
  s.name = "tabletop-goal";
  s.description = "one kitchen layout, ten goals (after LIBERO-Goal): drawers, stove, rack, bowl, plate";
  const std::string scene = "tabletop/goal_scene.xml";
  s.objects = {"bowl", "plate", "cream_cheese", "wine_bottle"};
  s.fixture_joints = {"cabinet_top_drawer", "cabinet_middle_drawer", "cabinet_bottom_drawer", "stove_knob"};
  const std::vector<Placement> layout = {
      {"bowl", "bowl_init_region", 0, kPi / 4},
      {"plate", "plate_init_region", 0, kPi / 4},
      {"cream_cheese", "cream_cheese_init_region", -0.3, 0.3},
      {"wine_bottle", "wine_bottle_init_region", 0, kPi / 4},
  };
  struct Def {
    std::string name;
    int horizon;
    std::vector<Predicate> goal;
    std::vector<Subtask> plan;
  };
  const std::vector<Def> defs = {
      {"open_the_middle_drawer_of_the_cabinet",
       200,
       {pred(PredicateKind::open, "cabinet_middle_drawer")},
       {open_drawer("cabinet_middle_drawer")}},
      {"put_the_bowl_on_the_stove",
       250,
       {pred(PredicateKind::on, "bowl", "stove_cook_region")},
       {pick_place("bowl", "stove_cook_region")}},
      {"put_the_wine_bottle_on_top_of_the_cabinet",
       250,
       {pred(PredicateKind::on, "wine_bottle", "cabinet_top_side")},
       {pick_place("wine_bottle", "cabinet_top_side")}},
      // LIBERO checks only the In() here; opening the drawer is how to get there.
      {"open_the_top_drawer_and_put_the_bowl_inside",
       500,
       {pred(PredicateKind::in, "bowl", "cabinet_top_region")},
       {open_drawer("cabinet_top_drawer"), pick_place("bowl", "cabinet_top_region", 0.04, 0.0)}},
      {"put_the_bowl_on_top_of_the_cabinet",
       250,
       {pred(PredicateKind::on, "bowl", "cabinet_top_side")},
       {pick_place("bowl", "cabinet_top_side")}},
      {"push_the_plate_to_the_front_of_the_stove",
       250,
       {pred(PredicateKind::on, "plate", "stove_front_region")},
       {push("plate", "stove_front_region")}},
      {"put_the_cream_cheese_in_the_bowl",
       200,
       {pred(PredicateKind::on, "cream_cheese", "bowl")},
       {pick_place("cream_cheese", "bowl")}},
      {"turn_on_the_stove", 150, {pred(PredicateKind::turn_on, "stove_knob")}, {turn_knob("stove_knob", 1.0)}},
      {"put_the_bowl_on_the_plate", 200, {pred(PredicateKind::on, "bowl", "plate")}, {pick_place("bowl", "plate")}},
      {"put_the_wine_bottle_on_the_rack",
       300,
       {pred(PredicateKind::on, "wine_bottle", "wine_rack_top_region")},
       {pick_place("wine_bottle", "wine_rack_top_region")}},
  };
  for (size_t i = 0; i < defs.size(); ++i) {
    Task t;
    t.suite = s.name;
    t.name = defs[i].name;
    t.language = spaced(t.name);
    t.index = static_cast<int>(i);
    t.horizon = defs[i].horizon;
    t.scene = scene;
    t.objects = s.objects;
    t.placements = layout;
    t.goal = defs[i].goal;
    t.plan = defs[i].plan;
    s.tasks.push_back(std::move(t));
  }
  return s;
}

Suite make_object_suite() {
  Suite s;
  s.name = "tabletop-object";
  s.description = "pick a grocery item and place it in the basket; distractors change per task (after LIBERO-Object)";
  const std::string scene = "tabletop/object_scene.xml";
  s.objects = {"alphabet_soup", "cream_cheese", "salad_dressing", "bbq_sauce",         "ketchup",
               "tomato_sauce",  "butter",       "milk",           "chocolate_pudding", "orange_juice"};
  // Per task (LIBERO-Object order): the target and its five distractors.
  const std::vector<std::vector<std::string>> sets = {
      {"alphabet_soup", "cream_cheese", "tomato_sauce", "ketchup", "butter", "milk"},
      {"cream_cheese", "alphabet_soup", "butter", "orange_juice", "bbq_sauce", "salad_dressing"},
      {"salad_dressing", "bbq_sauce", "ketchup", "milk", "chocolate_pudding", "cream_cheese"},
      {"bbq_sauce", "salad_dressing", "alphabet_soup", "chocolate_pudding", "orange_juice", "tomato_sauce"},
      {"ketchup", "tomato_sauce", "milk", "butter", "salad_dressing", "alphabet_soup"},
      {"tomato_sauce", "ketchup", "orange_juice", "cream_cheese", "chocolate_pudding", "bbq_sauce"},
      {"butter", "chocolate_pudding", "alphabet_soup", "salad_dressing", "milk", "ketchup"},
      {"milk", "orange_juice", "cream_cheese", "bbq_sauce", "tomato_sauce", "butter"},
      {"chocolate_pudding", "butter", "salad_dressing", "tomato_sauce", "alphabet_soup", "orange_juice"},
      {"orange_juice", "milk", "bbq_sauce", "ketchup", "butter", "chocolate_pudding"},
  };
  for (size_t i = 0; i < sets.size(); ++i) {
    Task t;
    t.suite = s.name;
    const std::string& target = sets[i][0];
    t.name = "pick_up_the_" + target + "_and_place_it_in_the_basket";
    t.language = spaced(t.name);
    t.index = static_cast<int>(i);
    t.horizon = 200;
    t.scene = scene;
    t.objects = sets[i];
    t.placements.push_back({target, "target_object_region", -kPi, kPi});
    for (int k = 1; k < 6; ++k)
      t.placements.push_back(
          {sets[i][static_cast<size_t>(k)], "other_object_region_" + std::to_string(k - 1), -kPi, kPi});
    t.goal = {pred(PredicateKind::in, target, "basket_contain_region")};
    t.plan = {pick_place(target, "basket_contain_region")};
    s.tasks.push_back(std::move(t));
  }
  return s;
}

// tabletop-kitchen: the paper's LIBERO-50, LIBERO-100's 50 kitchen tasks (LIBERO-90's KITCHEN_SCENE1-10
// tasks and LIBERO-10's four kitchen tasks), each in a scene modelled on its LIBERO scene. Names are
// LIBERO's file names (scene prefix included: several scenes share an instruction); the instruction
// drops the prefix, as LIBERO's does. Task order: the reference's LIBERO_KITCHEN_EXP25..50, 25 base
// tasks, then five stages of five (LIBERO-100 indices in the comments).
Suite make_kitchen_suite() {
  Suite s;
  s.name = "tabletop-kitchen";
  s.description =
      "50 kitchen tasks in ten scenes (after LIBERO-50): drawers, stove, microwave, shelf, bowls, pots, mugs";
  s.objects = {"black_bowl",  "black_bowl_2", "black_bowl_3", "white_bowl", "plate",
               "wine_bottle", "ketchup",      "butter",       "butter_2",   "chocolate_pudding",
               "frying_pan",  "moka_pot",     "moka_pot_2",   "white_mug",  "yellow_white_mug"};
  s.fixture_joints = {"cabinet_top_drawer", "cabinet_middle_drawer", "cabinet_bottom_drawer", "stove_knob",
                      "microwave_door"};
  s.base_tasks = 25;
  s.tasks_per_stage = 5;

  struct Scene {
    std::vector<Placement> placements;  // every object of the scene, in play in every task
    std::vector<FixtureInit> fixtures;
  };
  auto at = [](const std::string& object, double yaw_lo, double yaw_hi) {
    return Placement{object, object + "_init_region", yaw_lo, yaw_hi};
  };
  const double q = kPi / 4, e = kPi / 6;
  const std::vector<Scene> scenes = {
      {},  // (scenes are numbered from 1, as LIBERO's)
      {{at("black_bowl", 0, q), at("plate", 0, q)}, {}},
      {{at("black_bowl", 0, q), at("black_bowl_2", 0, q), at("black_bowl_3", 0, q), at("plate", 0, q)}, {}},
      {{at("frying_pan", -e, e), at("moka_pot", -q, q)}, {}},
      {{at("black_bowl", 0, q), at("wine_bottle", 0, q)}, {{"cabinet_bottom_drawer", 0.19}}},
      {{at("black_bowl", 0, q), at("plate", 0, q), at("ketchup", -q, q)}, {{"cabinet_top_drawer", 0.15}}},
      {{at("white_mug", -q, q), at("yellow_white_mug", -q, q)}, {{"microwave_door", 1.5}}},
      {{at("white_bowl", 0, q), at("plate", 0, q)}, {}},
      {{at("moka_pot", -q, q), at("moka_pot_2", -q, q)}, {{"stove_knob", 1.0}}},
      {{at("frying_pan", -e, e), at("white_bowl", 0, q)}, {}},
      {{at("black_bowl", 0, q), at("butter", -e, e), at("butter_2", -e, e), at("chocolate_pudding", -e, e)},
       {{"cabinet_top_drawer", 0.15}}},
  };
  using K = PredicateKind;
  const std::string top = "cabinet_top_drawer", bottom = "cabinet_bottom_drawer";
  const std::string top_in = "cabinet_top_region", bottom_in = "cabinet_bottom_region";
  const std::string cabinet_top = "cabinet_top_side", cook = "stove_cook_region";
  struct Def {
    int scene;
    std::string name;  // after the scene prefix
    int horizon;
    std::vector<Predicate> goal;
    std::vector<Subtask> plan;
  };
  // Drawers that start open are out by 0.15 m (the top drawer: things go 5 cm in front of the region's
  // centre) or 0.19 m (the bottom drawer, under the other drawers' handles: 4 cm in front). The pots of "both moka
  // pots" go 4 cm either side.
  const std::vector<Def> defs = {
      // base stage: LIBERO-100 0, 1, 2, 6, 7, 11, 12, 13, 18, 19, 20, 22, 23, 24, 28, 29, 30, 33, 35, 36, 38, 40, 41,
      // 92, 93
      {10, "close_the_top_drawer_of_the_cabinet", 200, {pred(K::close, top)}, {close_drawer(top)}},
      {10,
       "close_the_top_drawer_of_the_cabinet_and_put_the_black_bowl_on_top_of_it",
       500,
       {pred(K::close, top), pred(K::on, "black_bowl", cabinet_top)},
       {close_drawer(top), pick_place("black_bowl", cabinet_top)}},
      {10,
       "put_the_black_bowl_in_the_top_drawer_of_the_cabinet",
       250,
       {pred(K::in, "black_bowl", top_in)},
       {pick_place("black_bowl", top_in, 0.05)}},
      {1, "open_the_bottom_drawer_of_the_cabinet", 200, {pred(K::open, bottom)}, {open_drawer(bottom)}},
      {1, "open_the_top_drawer_of_the_cabinet", 200, {pred(K::open, top)}, {open_drawer(top)}},
      {2, "open_the_top_drawer_of_the_cabinet", 200, {pred(K::open, top)}, {open_drawer(top)}},
      {2,
       "put_the_black_bowl_at_the_back_on_the_plate",
       200,
       {pred(K::on, "black_bowl_3", "plate")},
       {pick_place("black_bowl_3", "plate")}},
      {2,
       "put_the_black_bowl_at_the_front_on_the_plate",
       200,
       {pred(K::on, "black_bowl_2", "plate")},
       {pick_place("black_bowl_2", "plate")}},
      {3, "put_the_frying_pan_on_the_stove", 200, {pred(K::on, "frying_pan", cook)}, {pick_place("frying_pan", cook)}},
      {3, "put_the_moka_pot_on_the_stove", 250, {pred(K::on, "moka_pot", cook)}, {pick_place("moka_pot", cook)}},
      {3, "turn_on_the_stove", 200, {pred(K::turn_on, "stove_knob")}, {turn_knob("stove_knob", 1.0)}},
      {4, "close_the_bottom_drawer_of_the_cabinet", 250, {pred(K::close, bottom)}, {close_drawer(bottom)}},
      {4,
       "close_the_bottom_drawer_of_the_cabinet_and_open_the_top_drawer",
       450,
       {pred(K::close, bottom), pred(K::open, top)},
       {close_drawer(bottom), open_drawer(top)}},
      {4,
       "put_the_black_bowl_in_the_bottom_drawer_of_the_cabinet",
       350,
       {pred(K::in, "black_bowl", bottom_in)},
       {pick_place("black_bowl", bottom_in, 0.04)}},
      {5, "close_the_top_drawer_of_the_cabinet", 200, {pred(K::close, top)}, {close_drawer(top)}},
      {5,
       "put_the_black_bowl_in_the_top_drawer_of_the_cabinet",
       250,
       {pred(K::in, "black_bowl", top_in)},
       {pick_place("black_bowl", top_in, 0.05)}},
      {5,
       "put_the_black_bowl_on_the_plate",
       200,
       {pred(K::on, "black_bowl", "plate")},
       {pick_place("black_bowl", "plate")}},
      {6, "close_the_microwave", 200, {pred(K::close, "microwave_door")}, {close_door("microwave_door")}},
      {7, "open_the_microwave", 250, {pred(K::open, "microwave_door")}, {open_door("microwave_door", 1.5)}},
      {7,
       "put_the_white_bowl_on_the_plate",
       200,
       {pred(K::on, "white_bowl", "plate")},
       {pick_place("white_bowl", "plate")}},
      {8, "put_the_right_moka_pot_on_the_stove", 250, {pred(K::on, "moka_pot", cook)}, {pick_place("moka_pot", cook)}},
      {9,
       "put_the_frying_pan_on_the_cabinet_shelf",
       350,
       {pred(K::on, "frying_pan", "shelf_middle_side")},
       {pick_place_front("frying_pan", "shelf_middle_side", 0.02)}},
      {9,
       "put_the_frying_pan_on_top_of_the_cabinet",
       250,
       {pred(K::on, "frying_pan", "shelf_top_side")},
       {pick_place("frying_pan", "shelf_top_side")}},
      {3,
       "turn_on_the_stove_and_put_the_moka_pot_on_it",
       550,
       {pred(K::turn_on, "stove_knob"), pred(K::on, "moka_pot", cook)},
       {turn_knob("stove_knob", 1.0), pick_place("moka_pot", cook)}},
      {4,
       "put_the_black_bowl_in_the_bottom_drawer_of_the_cabinet_and_close_it",
       550,
       {pred(K::in, "black_bowl", bottom_in), pred(K::close, bottom)},
       {pick_place("black_bowl", bottom_in, 0.04), close_drawer(bottom)}},
      // stage 1: 3, 4, 5, 8, 9
      {10,
       "put_the_butter_at_the_back_in_the_top_drawer_of_the_cabinet_and_close_it",
       500,
       {pred(K::in, "butter", top_in), pred(K::close, top)},
       {pick_place("butter", top_in, 0.05), close_drawer(top)}},
      {10,
       "put_the_butter_at_the_front_in_the_top_drawer_of_the_cabinet_and_close_it",
       500,
       {pred(K::in, "butter_2", top_in), pred(K::close, top)},
       {pick_place("butter_2", top_in, 0.05), close_drawer(top)}},
      {10,
       "put_the_chocolate_pudding_in_the_top_drawer_of_the_cabinet_and_close_it",
       450,
       {pred(K::in, "chocolate_pudding", top_in), pred(K::close, top)},
       {pick_place("chocolate_pudding", top_in, 0.05), close_drawer(top)}},
      {1,
       "open_the_top_drawer_of_the_cabinet_and_put_the_bowl_in_it",
       500,
       {pred(K::in, "black_bowl", top_in)},
       {open_drawer(top), pick_place("black_bowl", top_in, 0.05)}},
      {1,
       "put_the_black_bowl_on_the_plate",
       200,
       {pred(K::on, "black_bowl", "plate")},
       {pick_place("black_bowl", "plate")}},
      // stage 2: 10, 14, 15, 16, 17
      {1,
       "put_the_black_bowl_on_top_of_the_cabinet",
       250,
       {pred(K::on, "black_bowl", cabinet_top)},
       {pick_place("black_bowl", cabinet_top)}},
      {2,
       "put_the_middle_black_bowl_on_the_plate",
       200,
       {pred(K::on, "black_bowl", "plate")},
       {pick_place("black_bowl", "plate")}},
      {2,
       "put_the_middle_black_bowl_on_top_of_the_cabinet",
       300,
       {pred(K::on, "black_bowl", cabinet_top)},
       {pick_place("black_bowl", cabinet_top)}},
      {2,
       "stack_the_black_bowl_at_the_front_on_the_black_bowl_in_the_middle",
       200,
       {pred(K::on, "black_bowl_2", "black_bowl")},
       {pick_place("black_bowl_2", "black_bowl")}},
      {2,
       "stack_the_middle_black_bowl_on_the_back_black_bowl",
       200,
       {pred(K::on, "black_bowl", "black_bowl_3")},
       {pick_place("black_bowl", "black_bowl_3")}},
      // stage 3: 21, 25, 26, 27, 31
      {3,
       "turn_on_the_stove_and_put_the_frying_pan_on_it",
       450,
       {pred(K::turn_on, "stove_knob"), pred(K::on, "frying_pan", cook)},
       {turn_knob("stove_knob", 1.0), pick_place("frying_pan", cook)}},
      {4,
       "put_the_black_bowl_on_top_of_the_cabinet",
       250,
       {pred(K::on, "black_bowl", cabinet_top)},
       {pick_place("black_bowl", cabinet_top)}},
      {4,
       "put_the_wine_bottle_in_the_bottom_drawer_of_the_cabinet",
       350,
       {pred(K::in, "wine_bottle", bottom_in)},
       {pick_place("wine_bottle", bottom_in, 0.04)}},
      {4,
       "put_the_wine_bottle_on_the_wine_rack",
       250,
       {pred(K::on, "wine_bottle", "wine_rack_top_region")},
       {pick_place("wine_bottle", "wine_rack_top_region")}},
      {5,
       "put_the_black_bowl_on_top_of_the_cabinet",
       250,
       {pred(K::on, "black_bowl", cabinet_top)},
       {pick_place("black_bowl", cabinet_top)}},
      // stage 4: 32, 34, 37, 39, 42
      {5,
       "put_the_ketchup_in_the_top_drawer_of_the_cabinet",
       350,
       {pred(K::in, "ketchup", top_in)},
       {pick_place("ketchup", top_in, 0.05)}},
      {6,
       "put_the_yellow_and_white_mug_to_the_front_of_the_white_mug",
       200,
       {pred(K::on, "yellow_white_mug", "white_mug_front_region")},
       {pick_place("yellow_white_mug", "white_mug_front_region")}},
      {7,
       "put_the_white_bowl_to_the_right_of_the_plate",
       200,
       {pred(K::on, "white_bowl", "plate_right_region")},
       {pick_place("white_bowl", "plate_right_region")}},
      {8, "turn_off_the_stove", 250, {pred(K::turn_off, "stove_knob")}, {turn_knob("stove_knob", -1.0)}},
      {9,
       "put_the_frying_pan_under_the_cabinet_shelf",
       350,
       {pred(K::in, "frying_pan", "shelf_bottom_region")},
       {pick_place_front("frying_pan", "shelf_bottom_region", 0.02)}},
      // stage 5: 43, 44, 45, 98, 99
      {9,
       "put_the_white_bowl_on_top_of_the_cabinet",
       300,
       {pred(K::on, "white_bowl", "shelf_top_side")},
       {pick_place("white_bowl", "shelf_top_side")}},
      {9, "turn_on_the_stove", 200, {pred(K::turn_on, "stove_knob")}, {turn_knob("stove_knob", 1.0)}},
      {9,
       "turn_on_the_stove_and_put_the_frying_pan_on_it",
       500,
       {pred(K::turn_on, "stove_knob"), pred(K::on, "frying_pan", cook)},
       {turn_knob("stove_knob", 1.0), pick_place("frying_pan", cook)}},
      // LIBERO checks the stove too, on from the start
      {8,
       "put_both_moka_pots_on_the_stove",
       500,
       {pred(K::on, "moka_pot", cook), pred(K::on, "moka_pot_2", cook), pred(K::turn_on, "stove_knob")},
       {pick_place("moka_pot_2", cook, 0, -0.04), pick_place("moka_pot", cook, 0, 0.04)}},
      {6,
       "put_the_yellow_and_white_mug_in_the_microwave_and_close_it",
       600,  // LIBERO's 600 steps, 2.4x the expert's mean (3x would be 800)
       {pred(K::in, "yellow_white_mug", "microwave_heating_region"), pred(K::close, "microwave_door")},
       {pick_place_front("yellow_white_mug", "microwave_heating_region"), close_door("microwave_door")}},
  };
  for (size_t i = 0; i < defs.size(); ++i) {
    const Def& d = defs[i];
    const Scene& scene = scenes[static_cast<size_t>(d.scene)];
    Task t;
    t.suite = s.name;
    t.name = "KITCHEN_SCENE" + std::to_string(d.scene) + "_" + d.name;
    t.language = spaced(d.name);
    t.index = static_cast<int>(i);
    t.horizon = d.horizon;
    t.scene = "tabletop/kitchen/scene" + std::to_string(d.scene) + ".xml";
    for (const auto& p : scene.placements) t.objects.push_back(p.object);
    t.placements = scene.placements;
    t.fixture_init = scene.fixtures;
    t.goal = d.goal;
    t.plan = d.plan;
    s.tasks.push_back(std::move(t));
  }
  return s;
}

const std::vector<Suite>& registry() {
  static const std::vector<Suite> suites = {make_goal_suite(), make_object_suite(), make_kitchen_suite()};
  return suites;
}

}  // namespace

const Task& Suite::task(const std::string& key) const {
  for (const auto& t : tasks)
    if (t.name == key) return t;
  if (!key.empty() && std::all_of(key.begin(), key.end(), [](unsigned char c) { return std::isdigit(c); })) {
    size_t i = std::stoul(key);
    if (i < tasks.size()) return tasks[i];
    throw Error("suite " + name + " has " + std::to_string(tasks.size()) + " tasks; there is no task index " + key);
  }
  std::string hint = strings::closest(key, task_names());
  throw Error("suite " + name + " has no task '" + key + "'" +
              (hint.empty() ? std::string() : " (did you mean '" + hint + "'?)"));
}

std::vector<std::string> Suite::task_names() const {
  std::vector<std::string> names;
  for (const auto& t : tasks) names.push_back(t.name);
  return names;
}

std::vector<std::string> suite_names() {
  std::vector<std::string> names;
  for (const auto& s : registry()) names.push_back(s.name);
  return names;
}

const Suite& get_suite(const std::string& name) {
  for (const auto& s : registry())
    if (s.name == name) return s;
  std::string hint = strings::closest(name, suite_names());
  throw Error("unknown suite '" + name + "'" + (hint.empty() ? "" : " (did you mean '" + hint + "'?)") +
              "; suites: " + strings::join(suite_names(), ", "));
}

const Task& get_task(const std::string& suite, const std::string& task) { return get_suite(suite).task(task); }

int object_state_dim(const Suite& suite) {
  return static_cast<int>(kObjectPoseDim * suite.objects.size() + suite.fixture_joints.size());
}

}  // namespace lotus::sim
