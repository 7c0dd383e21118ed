// The registered suites: tabletop-goal (LIBERO-Goal's ten tasks in LIBERO-Goal's order) and
// tabletop-object (LIBERO-Object's ten pick-and-place-in-basket tasks, distractors varying).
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

// Horizons: about 3x the scripted expert's mean episode length, rounded up to 50 steps, at least
// 150 (lengths printed by tests/sim/expert_test.cc); LIBERO evaluates every task for 600 steps
// (about 4-5x its human demonstrations). sim.horizon_scale scales them all.
Suite make_goal_suite() {
  Suite s;
  s.name = "tabletop-goal";
  s.description = "one kitchen layout, ten goals (after LIBERO-Goal): drawers, stove, rack, bowl, plate";
  s.scene = "tabletop/goal_scene.xml";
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
    t.scene = s.scene;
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
  s.scene = "tabletop/object_scene.xml";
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
    t.scene = s.scene;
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

const std::vector<Suite>& registry() {
  static const std::vector<Suite> suites = {make_goal_suite(), make_object_suite()};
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
