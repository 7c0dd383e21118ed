// Predicates with hand-placed objects: each test places objects (or sets fixture joints) in the
// goal scene and checks the predicate both where it must hold and where it must not.
#include "lotus/sim/predicates.h"

#include <gtest/gtest.h>

#include "lotus/sim/env.h"

namespace lotus::sim {
namespace {

class PredicateTest : public testing::Test {
 protected:
  PredicateTest() : env_(get_task("tabletop-goal", "put_the_bowl_on_the_plate"), config(), false), w_(env_.world()) {}

  static SimConfig config() {
    SimConfig c;
    c.render = false;
    return c;
  }
  // Puts a free object at (x, y) with its bottom `lift` above z, at rest.
  void place(const std::string& body, double x, double y, double z, double lift = 0.0005) {
    w_.set_free_pose(w_.body(body), {x, y, z + lift}, {1, 0, 0, 0});
    w_.forward();
  }
  void set_joint(const std::string& joint, double q) {
    w_.data()->qpos[w_.model()->jnt_qposadr[w_.joint(joint)]] = q;
    w_.forward();
  }
  // Lets things come to rest (the gripper holds still, high above).
  void settle(int steps = 10) {
    Action hold{};
    hold[6] = -1;
    for (int i = 0; i < steps; ++i) env_.step(hold);
  }
  bool holds(const std::string& text) { return evaluate(w_, parse_predicate(text)); }

  Env env_;
  World& w_;
};

TEST_F(PredicateTest, OnObjectNeedsContactAndCentring) {
  place("plate", 0.15, -0.10, 0.8);
  place("bowl", 0.15, -0.10, 0.816);
  settle();
  EXPECT_TRUE(holds("On(bowl, plate)"));
  EXPECT_FALSE(holds("On(plate, bowl)"));  // the plate is below the bowl
  // 4 cm off centre: still touching the plate, but not "on" it (tolerance 3 cm)
  place("bowl", 0.19, -0.10, 0.816);
  settle();
  EXPECT_TRUE(w_.in_contact(w_.body("bowl"), w_.body("plate")));
  EXPECT_FALSE(holds("On(bowl, plate)"));
  // centred but 5 mm above, not touching
  place("bowl", 0.15, -0.10, 0.816, 0.005);
  EXPECT_FALSE(holds("On(bowl, plate)"));
  // beside the plate on the table
  place("bowl", 0.15, 0.10, 0.8);
  settle();
  EXPECT_FALSE(holds("On(bowl, plate)"));
}

TEST_F(PredicateTest, OnRegionNeedsTheRegionsBodyContact) {
  Vec3 c = w_.site_pos(w_.site("stove_cook_region"));
  Vec3 size = w_.site_size(w_.site("stove_cook_region"));
  place("bowl", c[0], c[1], c[2] + size[2]);
  settle();
  EXPECT_TRUE(holds("On(bowl, stove_cook_region)"));
  // above the burner, inside the band, but in the air: no contact with the stove
  place("bowl", c[0], c[1], c[2] + size[2], 0.03);
  EXPECT_FALSE(holds("On(bowl, stove_cook_region)"));
  // on the table next to the stove
  place("bowl", 0.10, 0.0, 0.8);
  settle();
  EXPECT_FALSE(holds("On(bowl, stove_cook_region)"));
}

TEST_F(PredicateTest, OnTableRegion) {
  Vec3 c = w_.site_pos(w_.site("stove_front_region"));
  place("plate", c[0], c[1], 0.8);
  settle();
  EXPECT_TRUE(holds("On(plate, stove_front_region)"));
  place("plate", c[0] + 0.12, c[1], 0.8);  // beyond the region's half size (0.05)
  settle();
  EXPECT_FALSE(holds("On(plate, stove_front_region)"));
}

TEST_F(PredicateTest, InDrawerRegion) {
  set_joint("cabinet_top_drawer", 0.15);
  Vec3 c = w_.site_pos(w_.site("cabinet_top_region"));
  Vec3 size = w_.site_size(w_.site("cabinet_top_region"));
  place("bowl", c[0] + 0.04, c[1], c[2] - size[2]);
  settle();
  EXPECT_TRUE(holds("In(bowl, cabinet_top_region)"));
  EXPECT_FALSE(holds("In(bowl, cabinet_middle_region)"));
  place("bowl", 0.10, 0.0, 0.8);  // on the table
  settle();
  EXPECT_FALSE(holds("In(bowl, cabinet_top_region)"));
}

TEST_F(PredicateTest, DrawerOpenAndClosed) {
  set_joint("cabinet_middle_drawer", 0.0);
  EXPECT_TRUE(holds("Close(cabinet_middle_drawer)"));
  EXPECT_FALSE(holds("Open(cabinet_middle_drawer)"));
  set_joint("cabinet_middle_drawer", 0.05);  // part way: neither
  EXPECT_FALSE(holds("Close(cabinet_middle_drawer)"));
  EXPECT_FALSE(holds("Open(cabinet_middle_drawer)"));
  set_joint("cabinet_middle_drawer", 0.15);
  EXPECT_TRUE(holds("Open(cabinet_middle_drawer)"));
  EXPECT_FALSE(holds("Close(cabinet_middle_drawer)"));
  EXPECT_TRUE(holds("Close(cabinet_top_drawer)"));  // the others stay shut
}

TEST_F(PredicateTest, StoveOnAndOff) {
  set_joint("stove_knob", 0.0);
  EXPECT_TRUE(holds("TurnOff(stove_knob)"));
  EXPECT_FALSE(holds("TurnOn(stove_knob)"));
  set_joint("stove_knob", 0.3);
  EXPECT_FALSE(holds("TurnOff(stove_knob)"));
  EXPECT_FALSE(holds("TurnOn(stove_knob)"));
  set_joint("stove_knob", 0.9);
  EXPECT_TRUE(holds("TurnOn(stove_knob)"));
  EXPECT_FALSE(holds("TurnOff(stove_knob)"));
}

TEST_F(PredicateTest, BurnerGlowsWhenOn) {
  const int burner = w_.geom("stove_burner");
  std::vector<double> s = env_.state();
  const mjModel* m = w_.model();
  s[1 + m->jnt_qposadr[w_.joint("stove_knob")]] = 1.0;  // state = [time, qpos, ...]
  env_.set_state(s);
  EXPECT_GT(m->geom_rgba[4 * burner], 0.9f);
  s[1 + m->jnt_qposadr[w_.joint("stove_knob")]] = 0.0;
  env_.set_state(s);
  EXPECT_LT(m->geom_rgba[4 * burner], 0.5f);
}

TEST_F(PredicateTest, ConjunctionAndEmptyGoal) {
  set_joint("stove_knob", 0.9);
  set_joint("cabinet_middle_drawer", 0.15);
  EXPECT_TRUE(
      evaluate_all(w_, {parse_predicate("TurnOn(stove_knob)"), parse_predicate("Open(cabinet_middle_drawer)")}));
  EXPECT_FALSE(
      evaluate_all(w_, {parse_predicate("TurnOn(stove_knob)"), parse_predicate("Close(cabinet_middle_drawer)")}));
  EXPECT_FALSE(evaluate_all(w_, {}));
}

TEST_F(PredicateTest, UnknownNamesNameTheSceneAndSuggest) {
  try {
    holds("On(bowll, plate)");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    std::string msg = e.what();
    EXPECT_NE(msg.find("goal_scene.xml"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'bowl'"), std::string::npos) << msg;
  }
}

TEST(PredicateParse, RoundTripAndErrors) {
  Predicate p = parse_predicate("on( bowl , plate )");
  EXPECT_EQ(p.kind, PredicateKind::on);
  EXPECT_EQ(p.str(), "On(bowl, plate)");
  EXPECT_EQ(parse_predicate("TurnOn(stove_knob)").str(), "TurnOn(stove_knob)");
  EXPECT_EQ(parse_predicate("turnoff(k)").kind, PredicateKind::turn_off);
  EXPECT_THROW(parse_predicate("Under(a, b)"), Error);
  EXPECT_THROW(parse_predicate("On(a)"), Error);
  EXPECT_THROW(parse_predicate("Open(a, b)"), Error);
  EXPECT_THROW(parse_predicate("Open"), Error);
}

}  // namespace
}  // namespace lotus::sim
