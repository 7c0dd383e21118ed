#include "lotus/sim/predicates.h"

#include <cctype>
#include <cmath>

#include "lotus/core/strings.h"
#include "lotus/sim/world.h"

namespace lotus::sim {
namespace {

const char* kind_name(PredicateKind k) {
  switch (k) {
    case PredicateKind::on:
      return "On";
    case PredicateKind::in:
      return "In";
    case PredicateKind::open:
      return "Open";
    case PredicateKind::close:
      return "Close";
    case PredicateKind::turn_on:
      return "TurnOn";
    case PredicateKind::turn_off:
      return "TurnOff";
  }
  return "?";
}

// d = R^T (p - c) for a site with rotation R (row-major) and centre c.
Vec3 site_local(const World& w, int site, const Vec3& p) {
  Vec3 c = w.site_pos(site);
  const double* R = w.site_mat(site);
  double diff[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
  Vec3 d{};
  for (int i = 0; i < 3; ++i) d[i] = R[0 + i] * diff[0] + R[3 + i] * diff[1] + R[6 + i] * diff[2];
  return d;
}

bool on_object(const World& w, int a, int b) {
  Vec3 pa = w.body_pos(a), pb = w.body_pos(b);
  double dxy = std::hypot(pa[0] - pb[0], pa[1] - pb[1]);
  return pb[2] <= pa[2] && dxy < kOnXyTolerance && w.in_contact(a, b);
}

bool on_region(const World& w, int a, int r) {
  Vec3 d = site_local(w, r, w.body_pos(a));
  Vec3 size = w.site_size(r);
  bool inside = size[2] - 0.005 < d[2] && d[2] < size[2] + 0.10 && std::abs(d[0]) < size[0] && std::abs(d[1]) < size[1];
  if (!inside) return false;
  int parent = w.model()->site_bodyid[r];
  return parent == 0 || w.in_contact(a, parent);
}

bool in_region(const World& w, int a, int r) {
  Vec3 p = w.body_pos(a), c = w.site_pos(r), size = w.site_size(r);
  const double* R = w.site_mat(r);
  for (int i = 0; i < 3; ++i) {
    // world half-extent along axis i: |R| size
    double h = std::abs(R[3 * i + 0]) * size[0] + std::abs(R[3 * i + 1]) * size[1] + std::abs(R[3 * i + 2]) * size[2];
    double lo = c[i] - h - (i == 2 ? 0.01 : 0.0), hi = c[i] + h;
    if (!(lo < p[i] && p[i] < hi)) return false;
  }
  return true;
}

bool is_hinge(const World& w, int joint) { return w.model()->jnt_type[joint] == mjJNT_HINGE; }

}  // namespace

std::string Predicate::str() const {
  return std::string(kind_name(kind)) + "(" + a + (b.empty() ? "" : ", " + b) + ")";
}

bool evaluate(const World& w, const Predicate& p) {
  switch (p.kind) {
    case PredicateKind::on: {
      int a = w.body(p.a);
      if (w.has_body(p.b) && !w.has_site(p.b)) return on_object(w, a, w.body(p.b));
      return on_region(w, a, w.site(p.b));
    }
    case PredicateKind::in:
      return in_region(w, w.body(p.a), w.site(p.b));
    case PredicateKind::open: {
      const int j = w.joint(p.a);
      return w.joint_qpos(j) >= (is_hinge(w, j) ? kDoorOpen : kDrawerOpen);
    }
    case PredicateKind::close: {
      const int j = w.joint(p.a);
      return w.joint_qpos(j) <= (is_hinge(w, j) ? kDoorClosed : kDrawerClosed);
    }
    case PredicateKind::turn_on:
      return w.joint_qpos(w.joint(p.a)) >= kKnobOn;
    case PredicateKind::turn_off:
      return w.joint_qpos(w.joint(p.a)) < kKnobOff;
  }
  return false;
}

bool evaluate_all(const World& w, const std::vector<Predicate>& goal) {
  if (goal.empty()) return false;
  for (const auto& p : goal)
    if (!evaluate(w, p)) return false;
  return true;
}

Predicate parse_predicate(const std::string& text) {
  auto open = text.find('('), close = text.rfind(')');
  if (open == std::string::npos || close == std::string::npos || close < open)
    throw Error("predicate '" + text + "': expected Name(arg) or Name(arg, arg)");
  std::string name = strings::trim(text.substr(0, open));
  std::string lower;
  for (char c : name) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  std::vector<std::string> args;
  for (auto& s : strings::split(text.substr(open + 1, close - open - 1), ',')) args.push_back(strings::trim(s));
  Predicate p;
  size_t want = 1;
  if (lower == "on")
    p.kind = PredicateKind::on, want = 2;
  else if (lower == "in")
    p.kind = PredicateKind::in, want = 2;
  else if (lower == "open")
    p.kind = PredicateKind::open;
  else if (lower == "close")
    p.kind = PredicateKind::close;
  else if (lower == "turnon")
    p.kind = PredicateKind::turn_on;
  else if (lower == "turnoff")
    p.kind = PredicateKind::turn_off;
  else
    throw Error("predicate '" + text + "': unknown name '" + name + "' (On, In, Open, Close, TurnOn, TurnOff)");
  if (args.size() != want || args[0].empty() || (want == 2 && args[1].empty()))
    throw Error("predicate '" + text + "': " + name + " takes " + std::to_string(want) + " argument(s)");
  p.a = args[0];
  if (want == 2) p.b = args[1];
  return p;
}

}  // namespace lotus::sim
