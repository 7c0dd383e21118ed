// Goal predicates, checked after every step as LIBERO does (its BDDL goal predicates On, In, Open,
// Close, TurnOn, evaluated by the environment's check_success), adapted to our fixtures. Arguments are names in the
// scene: object bodies, region sites, joints.
//
//   On(a, b)  b an object body: p(b).z <= p(a).z, contact(a, b), |p(a).xy - p(b).xy| < 0.03 m
//   On(a, r)  r a region site: d = R^T (p(a) - p(r)); size.z - 0.005 < d.z < size.z + 0.10,
//             |d.x| < size.x, |d.y| < size.y; and contact(a, parent body of r) unless r is a world site
//   In(a, r)  p(a) strictly inside the site's box (world half-extents |R| size), floor lowered 1 cm
//   Open(j) / Close(j)   drawer slide joint j: open when q >= 0.10 m (of 0.16), closed when q <= 0.005;
//                        door hinge joint j (the microwave): open when q >= 1.2 rad, closed when q <= 0.05
//   TurnOn(j) / TurnOff(j)  knob hinge j: on when q >= 0.5 rad, off when q < 0.1 rad
// p(.) is a body origin (bottom centre for our objects) or a site centre; contact(a, b) is any
// contact between the geoms of the two bodies' subtrees.
#pragma once

#include <string>
#include <vector>

namespace lotus::sim {

class World;

enum class PredicateKind { on, in, open, close, turn_on, turn_off };

struct Predicate {
  PredicateKind kind = PredicateKind::on;
  std::string a;            // object body, or the joint of open/close/turn_on/turn_off
  std::string b;            // on/in: the target (object body or region site); empty otherwise
  std::string str() const;  // "On(bowl, stove_cook_region)"
};

// Thresholds (documented above).
inline constexpr double kOnXyTolerance = 0.03;
inline constexpr double kDrawerOpen = 0.10;
inline constexpr double kDrawerClosed = 0.005;
inline constexpr double kDoorOpen = 1.2;  // LIBERO's microwave: open beyond 1.3 rad, closed within 0.005
inline constexpr double kDoorClosed = 0.05;
inline constexpr double kKnobOn = 0.5;
inline constexpr double kKnobOff = 0.1;

// Evaluates one predicate on the world's current state (positions and contacts of the last
// forward/step). Unknown names are a lotus::Error naming the scene.
bool evaluate(const World& world, const Predicate& p);
// All of them (an empty goal is false: a task must have a goal).
bool evaluate_all(const World& world, const std::vector<Predicate>& goal);

// Parses "On(a, b)" / "Open(j)" / "TurnOn(j)" (case-insensitive names); a lotus::Error names the text.
Predicate parse_predicate(const std::string& text);

}  // namespace lotus::sim
