// SPDX-License-Identifier: BSD-3-Clause
// The whole-arm avoidance's geometry for every shape (issue 18): capsule_shape_contact against a
// brute-force sampler of the link's segment (capsule-capsule, capsule-plane, capsule-box) and of
// the link capsule's surface (capsule-box), its normal against finite differences of the
// distance; the table plane under the arm never crossed while random goals pull the flange down
// to it; the tick allocates nothing with 16 boxes around the links.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "allocation_counter.hpp"
#include "arm_shapes.hpp"
#include "dmpfield/config/planner_config.hpp"
#include "dmpfield/coupling/shapes.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/kinematics/link_capsule.hpp"
#include "dmpfield/planner/planner.hpp"
#include "planner_support.hpp"
#include "test_support.hpp"

using namespace dmpfield;
using dmpfield::test::allocations;
using dmpfield::test::repo_path;

namespace {

constexpr int kSegments = 400;    // random link segments per shape kind
constexpr int kSamples = 20000;   // sampler intervals along a segment
constexpr double kExact = 1e-6;   // m, the closed forms against the refined sampler
constexpr double kNormal = 1e-4;  // the normal against central differences (unit vectors)

struct Pair {
  Eigen::Vector3d a, b;
  double radius;  // the link capsule's
  Shape shape;
};

// A random solid of `kind` near the origin: a box (half-extents 2-15 cm, a third rounded by up to
// 3 cm), a capsule (half length 0-15 cm, radius 2-8 cm) or a plane (a random normal, a third
// offset by up to 5 cm); rotations uniform.
Shape random_shape(ShapeKind kind, std::mt19937& random) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  Shape shape;
  shape.kind = kind;
  shape.centre = Eigen::Vector3d(normal(random), normal(random), normal(random)) * 0.05;
  shape.rotation = test::random_rotation(random);
  switch (kind) {
    case ShapeKind::kBox:
      shape.half_extents = Eigen::Vector3d(0.02 + 0.13 * unit(random), 0.02 + 0.13 * unit(random),
                                           0.02 + 0.13 * unit(random));
      shape.radius = unit(random) < 1.0 / 3.0 ? 0.03 * unit(random) : 0.0;
      break;
    case ShapeKind::kCapsule:
      shape.half_length = unit(random) < 0.1 ? 0.0 : 0.15 * unit(random);
      shape.radius = 0.02 + 0.06 * unit(random);
      break;
    case ShapeKind::kPlane:
      shape.normal = Eigen::Vector3d(normal(random), normal(random), normal(random)).normalized();
      shape.radius = unit(random) < 1.0 / 3.0 ? 0.05 * unit(random) : 0.0;
      break;
    case ShapeKind::kSphere:
      shape.radius = 0.02 + 0.06 * unit(random);
      break;
  }
  return shape;
}

// A link segment (length 0-40 cm, a tenth of them a point, every tenth parallel to a box face or
// the plane) with its midpoint within about 25 cm of the solid's centre, radius 3-8 cm: many
// pairs apart, some touching or through the solid.
Pair random_pair(ShapeKind kind, std::mt19937& random) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  Pair pair;
  pair.shape = random_shape(kind, random);
  const Eigen::Vector3d middle =
      pair.shape.centre + Eigen::Vector3d(normal(random), normal(random), normal(random)) * 0.12;
  Eigen::Vector3d direction =
      Eigen::Vector3d(normal(random), normal(random), normal(random)).normalized();
  const double choice = unit(random);
  if (choice < 0.1 && kind == ShapeKind::kBox) {
    direction = pair.shape.rotation.col(random() % 3);  // along a face
  } else if (choice < 0.1 && kind == ShapeKind::kPlane) {
    direction = pair.shape.normal.unitOrthogonal();  // parallel to the plane
  }
  const double half = choice > 0.9 ? 0.0 : 0.2 * unit(random);
  pair.a = middle - half * direction;
  pair.b = middle + half * direction;
  pair.radius = 0.03 + 0.05 * unit(random);
  return pair;
}

// The brute-force distance: the signed distance of kSamples + 1 evenly spaced points of the
// segment, less the link's radius; its smallest sample then refined on the two intervals beside
// it by ternary search (the distance is convex along the segment, so the minimum of the sampled
// polygon's bracket holds the segment's). *t: where.
double sampled_distance(const Pair& p, double* t_best) {
  const auto f = [&p](double t) {
    return surface_distance(p.shape, p.a + t * (p.b - p.a)).distance - p.radius;
  };
  int best = 0;
  double best_value = f(0.0);
  for (int i = 1; i <= kSamples; ++i) {
    const double value = f(static_cast<double>(i) / kSamples);
    if (value < best_value) {
      best_value = value;
      best = i;
    }
  }
  double lo = std::max(0, best - 1) / static_cast<double>(kSamples);
  double hi = std::min(kSamples, best + 1) / static_cast<double>(kSamples);
  for (int k = 0; k < 200 && hi - lo > 1e-14; ++k) {
    const double m1 = lo + (hi - lo) / 3.0;
    const double m2 = hi - (hi - lo) / 3.0;
    if (f(m1) <= f(m2)) {
      hi = m2;
    } else {
      lo = m1;
    }
  }
  const double refined = f(0.5 * (lo + hi));
  *t_best = refined < best_value ? 0.5 * (lo + hi) : best / static_cast<double>(kSamples);
  return std::min(refined, best_value);
}

// The gradient of the distance with respect to moving the segment (both ends) in the world:
// central differences, step 1e-7 m.
Eigen::Vector3d distance_gradient(const Pair& p) {
  constexpr double h = 1e-7;
  Eigen::Vector3d g;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(i);
    g[i] = (capsule_shape_contact(p.a + e, p.b + e, p.radius, p.shape).distance -
            capsule_shape_contact(p.a - e, p.b - e, p.radius, p.shape).distance) /
           (2.0 * h);
  }
  return g;
}

// Where the gradient is defined and the finite differences see it: the segment stays off the
// core's medial set (a capsule's axis, a box's core inside) by 1 mm.
bool smooth(const Pair& p, double distance) {
  const double core = distance + p.radius + p.shape.radius;  // the segment to the core
  switch (p.shape.kind) {
    case ShapeKind::kBox:
    case ShapeKind::kCapsule:
      return core > 1e-3;
    default:
      return true;
  }
}

// Every pair of `kind`: the distance within kExact of the sampler, the reported point on the
// segment at that distance, the normal the shape's there and the gradient of the distance.
void compare_with_sampler(ShapeKind kind, unsigned seed) {
  std::mt19937 random(seed);
  int through = 0, checked_normals = 0;
  double worst = 0.0, worst_normal = 0.0;
  for (int trial = 0; trial < kSegments; ++trial) {
    const Pair p = random_pair(kind, random);
    assert_true(p.shape.is_valid());
    const CapsuleSphereContact contact = capsule_shape_contact(p.a, p.b, p.radius, p.shape);
    double t = 0.0;
    const double sampled = sampled_distance(p, &t);
    const double error = std::fabs(contact.distance - sampled);
    worst = std::max(worst, error);
    if (!(error <= kExact)) {
      std::fprintf(stderr, "%s %d: distance %.9f, sampler %.9f (t %.6f)\n", to_string(kind), trial,
                   contact.distance, sampled, t);
      fail();
    }
    through += contact.distance + p.radius < 0.0 ? 1 : 0;
    // The box's closed form (outside it) and segment_distance's endpoints and edges agree.
    ASSERT_NEAR(contact.distance, segment_distance(p.shape, p.a, p.b).distance - p.radius, 1e-12);
    // The point is the segment's (on the line a-b, between a and b) and the distance is reached
    // there; the normal is the shape's at that point.
    const Eigen::Vector3d d = p.b - p.a;
    const double s = d.squaredNorm() > 0.0 ? (contact.point - p.a).dot(d) / d.squaredNorm() : 0.0;
    ASSERT_BELOW(-1e-12, s);
    ASSERT_BELOW(s, 1.0 + 1e-12);
    ASSERT_NEAR((p.a + s * d - contact.point).norm(), 0.0, 1e-9);
    const SurfaceDistance at = surface_distance(p.shape, contact.point);
    ASSERT_NEAR(at.distance - p.radius, contact.distance, 1e-9);
    ASSERT_NEAR(contact.normal.norm(), 1.0, 1e-12);
    if (smooth(p, contact.distance)) {
      const Eigen::Vector3d g = distance_gradient(p);
      const double normal_error = (g - contact.normal).norm();
      worst_normal = std::max(worst_normal, normal_error);
      if (!(normal_error <= kNormal)) {
        std::fprintf(stderr, "%s %d: normal [%.6f %.6f %.6f], gradient [%.6f %.6f %.6f]\n",
                     to_string(kind), trial, contact.normal.x(), contact.normal.y(),
                     contact.normal.z(), g.x(), g.y(), g.z());
        fail();
      }
      ++checked_normals;
    }
  }
  std::fprintf(
      stderr,
      "%s: %d segments (%d with the axis inside the solid), distance within %.2g m of the sampler, "
      "%d normals within %.2g of the distance's gradient\n",
      to_string(kind), kSegments, through, worst, checked_normals, worst_normal);
  ASSERT_BELOW(10.0, through);                     // some through the solid
  ASSERT_BELOW(0.5 * kSegments, checked_normals);  // most with a normal to check
}

}  // namespace

static void capsule_capsule_matches_the_sampler(void**) {
  compare_with_sampler(ShapeKind::kCapsule, 181);
}

static void capsule_plane_matches_the_sampler(void**) {
  compare_with_sampler(ShapeKind::kPlane, 182);
}

static void capsule_box_matches_the_sampler(void**) { compare_with_sampler(ShapeKind::kBox, 183); }

// Capsule-box against the link capsule's surface: outside the box, the smallest signed distance
// of the surface's points is the capsule's distance, never below the reported one and above it
// by at most the samples' spacing (the signed distance is 1-Lipschitz). The surface: 200
// intervals along the axis times 180 around it on the cylinder, 90 x 180 on each end's
// hemisphere.
static void capsule_box_matches_the_capsule_surface(void**) {
  std::mt19937 random(184);
  constexpr int kAlong = 200, kAround = 180, kPolar = 90;
  int checked = 0;
  double worst_below = 0.0, worst_above = 0.0;
  for (int trial = 0; trial < 60; ++trial) {
    const Pair p = random_pair(ShapeKind::kBox, random);
    const CapsuleSphereContact contact = capsule_shape_contact(p.a, p.b, p.radius, p.shape);
    if (!(contact.distance > 0.0)) continue;  // the surface's distance is the capsule's outside
    const Eigen::Vector3d d = p.b - p.a;
    const Eigen::Vector3d axis =
        d.norm() > 0.0 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d u = axis.unitOrthogonal();
    const Eigen::Vector3d v = axis.cross(u);
    const auto sdf = [&p](const Eigen::Vector3d& x) {
      return surface_distance(p.shape, x).distance;
    };
    double smallest = INFINITY;
    for (int j = 0; j < kAround; ++j) {
      const double phi = 2.0 * M_PI * j / kAround;
      const Eigen::Vector3d radial = std::cos(phi) * u + std::sin(phi) * v;
      for (int i = 0; i <= kAlong; ++i) {
        smallest = std::min(smallest,
                            sdf(p.a + (static_cast<double>(i) / kAlong) * d + p.radius * radial));
      }
      // The hemispheres: polar angle from the axis outward at each end.
      for (int i = 0; i <= kPolar; ++i) {
        const double theta = 0.5 * M_PI * i / kPolar;
        const Eigen::Vector3d out = std::cos(theta) * axis + std::sin(theta) * radial;
        smallest = std::min(smallest, sdf(p.b + p.radius * out));
        const Eigen::Vector3d back = -std::cos(theta) * axis + std::sin(theta) * radial;
        smallest = std::min(smallest, sdf(p.a + p.radius * back));
      }
    }
    // Neighbouring samples are at most this far apart on the surface (m).
    const double spacing = std::hypot(d.norm() / kAlong, 2.0 * M_PI * p.radius / kAround) +
                           0.5 * M_PI * p.radius / kPolar;
    const double below = contact.distance - smallest;
    const double above = smallest - contact.distance;
    worst_below = std::max(worst_below, below);
    worst_above = std::max(worst_above, above);
    if (!(below <= 1e-9) || !(above <= spacing)) {
      std::fprintf(stderr, "box %d: distance %.6f, surface samples %.6f (spacing %.4f)\n", trial,
                   contact.distance, smallest, spacing);
      fail();
    }
    ++checked;
  }
  std::fprintf(stderr,
               "capsule surface: %d pairs, samples never nearer than the distance by more than "
               "%.2g m, at most %.2g m further\n",
               checked, worst_below, worst_above);
  ASSERT_BELOW(20.0, checked);
}

// The table (the plane z = 0 the arm stands on, a permanent obstacle with its flange field off)
// under random goals that pull the flange to it: in 10 s no capsule of links 1-7 crosses it and
// none comes closer than the safety distance less 1 mm (nor does the planner's arm_clearance,
// which leaves out the base on its table); every command finite; both paths (broad phase,
// reference) the same.
static void the_table_is_never_crossed(void**) {
  PlannerConfig config = load_planner_config(repo_path("config/iiwa_6dof.yaml"));
  const double d_s = config.planner.arm_avoidance.safety_distance;
  Obstacle table = config.planner.obstacle_defaults;
  table.shape = ShapeKind::kPlane;
  table.position = Eigen::Vector3d::Zero();
  table.velocity = Eigen::Vector3d::Zero();
  table.normal = Eigen::Vector3d::UnitZ();
  table.radius = 0.0;
  table.field = FieldType::kDynamic;
  table.lambda = 0.0;  // the flange field off: the whole-arm avoidance alone keeps the links up
  config.obstacles = {table};
  Planner fast = make_planner(config);
  Planner reference = make_planner(config);
  reference.arm_avoidance().set_reference(true);
  const SerialChain& chain = fast.chain();
  ChainData data(chain);
  std::mt19937 random(1818);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::VectorXd q = fast.start_configuration(), q_reference = q;
  Eigen::VectorXd dq = Eigen::VectorXd::Zero(7), dq_reference = dq;
  double lowest = INFINITY, reported = INFINITY;
  int lowest_frame = -1, constrained = 0, goals = 0;
  const int ticks = static_cast<int>(10.0 / fast.period());
  for (int k = 0; k < ticks; ++k) {
    // A new goal every second from 0.5 s on: in front of the arm, 0 to 15 cm above the table
    // (the flange cannot get there with the links d_s above it).
    if (k % 1000 == 500) {
      const double angle = -1.2 + 2.4 * unit(random);
      const double reach = 0.4 + 0.3 * unit(random);
      const Eigen::Vector3d goal(reach * std::cos(angle), reach * std::sin(angle),
                                 0.15 * unit(random));
      assert_true(fast.set_goal(goal, std::nullopt) == Status::kOk);
      assert_true(reference.set_goal(goal, std::nullopt) == Status::kOk);
      ++goals;
    }
    const PlannerOutput& out = fast.tick(q, dq);
    const PlannerOutput& ref = reference.tick(q_reference, dq_reference);
    if (out.state == PlannerState::kFault) {
      std::fprintf(stderr, "tick %d: fault %s\n", k, out.fault);
      fail();
    }
    assert_true(out.joint_velocity.allFinite());
    ASSERT_NEAR((out.joint_velocity - ref.joint_velocity).cwiseAbs().maxCoeff(), 0.0, 1e-12);
    assert_true(out.arm_constraints == ref.arm_constraints);
    constrained += out.arm_constraints > 0 ? 1 : 0;
    // The reported clearance leaves out the base, which stands on the table.
    reported = std::min(reported, out.arm_clearance);
    dq = out.joint_velocity;
    dq_reference = ref.joint_velocity;
    q += dq * fast.period();
    q_reference += dq_reference * reference.period();
    forward_kinematics(chain, data, q);
    int frame = -1;
    const double d = test::shape_clearance(chain, data, table, &frame);
    if (d < lowest) {
      lowest = d;
      lowest_frame = frame;
    }
  }
  std::fprintf(stderr,
               "table: %d goals in 10 s, %d ticks constrained, lowest link %.4f m above the "
               "table (frame %d; safety distance %.3f m)\n",
               goals, constrained, lowest, lowest_frame, d_s);
  ASSERT_BELOW(0.0, lowest);
  ASSERT_BELOW(d_s - 1e-3, lowest);
  ASSERT_BELOW(d_s - 1e-3, reported);
  ASSERT_BELOW(100.0, constrained);  // the goals pulled the arm down to the table
}

// A solid moving into the arm at rest (the motion done): a box, a capsule and a wall (plane)
// approach the elbow's link at 10 cm/s from 12 cm for 1.2 s (to touching it, did it not move);
// the velocity term n^T v_o makes the links give way, never closer than the safety distance
// less 1 mm (the planner's arm_clearance at every tick, and the joints after each step against
// the solid where it is then). Without n^T v_o the escalation alone would let the links in by
// speed / escalation_gain = 2 mm.
static void a_moving_solid_pushes_the_arm_away(void**) {
  const PlannerConfig config = load_planner_config(repo_path("config/iiwa_6dof.yaml"));
  const double d_s = config.planner.arm_avoidance.safety_distance;
  for (const ShapeKind kind : {ShapeKind::kBox, ShapeKind::kCapsule, ShapeKind::kPlane}) {
    Planner planner = make_planner(config);
    const SerialChain& chain = planner.chain();
    ChainData data(chain);
    Eigen::VectorXd q = planner.start_configuration();
    Eigen::VectorXd dq = Eigen::VectorXd::Zero(7);
    for (int k = 0; k < 20000 && planner.output().state != PlannerState::kDone; ++k) {
      dq = planner.tick(q, dq).joint_velocity;
      q += dq * planner.period();
    }
    assert_true(planner.output().state == PlannerState::kDone);
    // The elbow's link (moved by joint 4): a point of its axis and a direction away from it.
    forward_kinematics(chain, data, q);
    const LinkCapsule* elbow = nullptr;
    for (const LinkCapsule& capsule : chain.capsules()) {
      if (capsule.frame == chain.joint_frame(3)) elbow = &capsule;
    }
    assert_true(elbow != nullptr);
    const Eigen::Isometry3d& X = frame_pose(data, elbow->frame);
    const Eigen::Vector3d a = X * elbow->a;
    const Eigen::Vector3d b = X * elbow->b;
    const Eigen::Vector3d axis = (b - a).normalized();
    Eigen::Vector3d direction = axis.cross(Eigen::Vector3d::UnitZ());
    if (direction.norm() < 0.1) direction = axis.unitOrthogonal();
    direction.normalize();
    Obstacle solid = planner.obstacle_defaults();
    solid.shape = kind;
    solid.lambda = 0.0;  // the flange field off: the arm at rest, the avoidance alone
    solid.velocity = -0.1 * direction;
    solid.radius = 0.0;
    if (kind == ShapeKind::kBox) {
      solid.half_extents = Eigen::Vector3d(0.04, 0.05, 0.06);
      solid.rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
    } else if (kind == ShapeKind::kCapsule) {
      solid.radius = 0.03;
      solid.half_length = 0.1;
      solid.rotation = Eigen::AngleAxisd(0.9, Eigen::Vector3d(3, 1, 2).normalized()).matrix();
    } else {
      solid.normal = -direction;  // the solid behind the plane, away from the arm
    }
    const Eigen::Vector3d middle = 0.5 * (a + b);
    solid.position = middle + (elbow->radius + 0.2) * direction;
    test::place_at_gap(solid, a, b, elbow->radius, direction, 0.12);
    assert_true(planner.obstacles().update(1, solid, 0.0, planner.clock()) ==
                ObstacleUpdate::kAdded);
    double lowest = INFINITY;
    double moved = 0.0;
    const Eigen::VectorXd rest = q;
    for (int k = 0; k < 1200; ++k) {
      const PlannerOutput& out = planner.tick(q, dq);
      if (out.state == PlannerState::kFault) {
        std::fprintf(stderr, "%s: fault %s\n", to_string(kind), out.fault);
        fail();
      }
      assert_true(out.joint_velocity.allFinite());
      lowest = std::min(lowest, out.arm_clearance);
      dq = out.joint_velocity;
      q += dq * planner.period();
      moved = std::max(moved, (q - rest).cwiseAbs().maxCoeff());
      // And the joints after the step against the solid where it is then (slot 0: the only one).
      lowest = std::min(lowest, test::shape_clearance_at(
                                    chain, data, q, planner.obstacles().at(0, planner.clock())));
    }
    std::fprintf(stderr,
                 "moving %s: 12 cm toward the elbow, lowest link clearance %.4f m (safety "
                 "distance %.3f m), joints moved up to %.3f rad\n",
                 to_string(kind), lowest, d_s, moved);
    ASSERT_BELOW(d_s - 1e-3, lowest);
    ASSERT_BELOW(0.01, moved);  // the arm gave way
  }
}

// The tick with 16 boxes around the links, some moving into the arm, live ones refreshed and
// expiring, and the table plane under the arm: no allocation.
static void tick_with_16_boxes_allocates_nothing(void**) {
  PlannerConfig config = load_planner_config(repo_path("config/iiwa_6dof.yaml"));
  Obstacle table = config.planner.obstacle_defaults;
  table.shape = ShapeKind::kPlane;
  table.position = Eigen::Vector3d::Zero();
  table.velocity = Eigen::Vector3d::Zero();
  table.lambda = 0.0;
  config.obstacles = {table};
  Planner planner = make_planner(config);
  Eigen::VectorXd q = planner.start_configuration();
  Eigen::VectorXd dq = Eigen::VectorXd::Zero(7);
  const std::vector<Obstacle> boxes = test::boxes_near_the_arm(planner, q, 16);
  int overrides = 0;
  const std::size_t before = allocations();
  for (int k = 0; k < 15000; ++k) {
    if (k % 1000 == 500) {
      for (int i = 0; i < 16; ++i) {
        Obstacle box = boxes[i];
        box.velocity = (i % 2 ? -0.02 : 0.02) * Eigen::Vector3d::UnitY();
        planner.obstacles().update(i, box, 0.8, planner.clock());
      }
    }
    const PlannerOutput& out = planner.tick(q, dq);
    overrides += out.safety_override ? 1 : 0;
    dq = out.joint_velocity;
    q += dq * planner.period();
  }
  ASSERT_NEAR(static_cast<double>(allocations() - before), 0.0, 0.0);
  assert_true(overrides > 100);  // the constraints were active
  if (planner.output().state == PlannerState::kFault) {
    std::fprintf(stderr, "fault: %s\n", planner.output().fault);
    fail();
  }
}

DMPFIELD_TEST_MAIN(cmocka_unit_test(capsule_capsule_matches_the_sampler),
                   cmocka_unit_test(capsule_plane_matches_the_sampler),
                   cmocka_unit_test(capsule_box_matches_the_sampler),
                   cmocka_unit_test(capsule_box_matches_the_capsule_surface),
                   cmocka_unit_test(the_table_is_never_crossed),
                   cmocka_unit_test(a_moving_solid_pushes_the_arm_away),
                   cmocka_unit_test(tick_with_16_boxes_allocates_nothing))
