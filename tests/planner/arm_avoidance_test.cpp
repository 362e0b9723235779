// SPDX-License-Identifier: BSD-3-Clause
// Whole-arm avoidance in kinematic closed loops (no processes): 200 random static obstacles
// placed near random links of configurations the 6-DOF motion passes through; no link ever comes
// closer than the safety distance minus 5 mm, and every command is finite and within the limits.
// The same with 200 random boxes and 200 random capsules (issue 18), within 1 mm.
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "arm_shapes.hpp"
#include "dmpfield/config/planner_config.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/kinematics/link_capsule.hpp"
#include "dmpfield/planner/planner.hpp"
#include "planner_support.hpp"
#include "test_support.hpp"

using namespace dmpfield;
using dmpfield::test::repo_path;

namespace {

const char* plural(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::kSphere:
      return "spheres";
    case ShapeKind::kBox:
      return "boxes";
    case ShapeKind::kCapsule:
      return "capsules";
    case ShapeKind::kPlane:
      return "planes";
  }
  return "?";
}

// 200 random obstacles of `kind` (a sphere of radius 2-8 cm; a box of half-extents 2-8 cm; a
// capsule of radius 2-5 cm and half length 3-12 cm; boxes and capsules rotated at random), each
// next to a point of a random link's axis at a random configuration of the motion, its surface
// from 5 cm inside the link's (in the link's way) to the influence distance outside, and at least
// the safety distance + tolerance from every link at the start; one closed loop each. Fails when
// a link comes closer than the safety distance less `tolerance` (m), or when fewer than
// `min_constrained` runs needed the avoidance (the obstacles beside the path, not in its way).
void random_solids_keep_the_safety_distance(ShapeKind kind, double tolerance, unsigned seed,
                                            int min_constrained) {
  const PlannerConfig base = load_planner_config(repo_path("config/iiwa_6dof.yaml"));
  const ArmAvoidanceSettings& settings = base.planner.arm_avoidance;
  assert_true(settings.enabled);
  // The configurations of the unobstructed motion, one every 0.1 s of the DMP.
  std::vector<Eigen::VectorXd> path;
  {
    Planner planner = make_planner(base);
    Eigen::VectorXd q = planner.start_configuration();
    for (int k = 0; k < 12000; ++k) {
      const PlannerOutput& out = planner.tick(q, Eigen::VectorXd::Zero(7));
      q += out.joint_velocity * planner.period();
      if (out.state == PlannerState::kRunning && k % 100 == 0) path.push_back(q);
    }
  }
  assert_true(path.size() > 50);
  Planner probe = make_planner(base);
  const SerialChain& chain = probe.chain();
  ChainData data(chain);
  std::vector<int> moving;  // capsules of links that a joint moves
  for (int i = 0; i < static_cast<int>(chain.capsules().size()); ++i) {
    if (chain.capsules()[i].frame >= chain.joint_frame(0)) moving.push_back(i);
  }
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  int done = 0;
  int constrained = 0;
  double worst = INFINITY;
  for (int trial = 0; trial < 200; ++trial) {
    Obstacle obstacle = probe.obstacle_defaults();
    obstacle.velocity = Eigen::Vector3d::Zero();
    obstacle.shape = kind;
    for (;;) {
      const Eigen::VectorXd& q = path[random() % path.size()];
      const LinkCapsule& capsule = chain.capsules()[moving[random() % moving.size()]];
      forward_kinematics(chain, data, q);
      const Eigen::Isometry3d& X = frame_pose(data, capsule.frame);
      const Eigen::Vector3d a = X * capsule.a;
      const Eigen::Vector3d b = X * capsule.b;
      const Eigen::Vector3d point = a + unit(random) * (b - a);
      const Eigen::Vector3d direction =
          Eigen::Vector3d(normal(random), normal(random), normal(random)).normalized();
      double extent = 0.0;  // the solid's reach from its centre along -direction, about
      // (the sphere's draws in the order of the test before shapes: radius, then gap)
      switch (kind) {
        case ShapeKind::kSphere:
          obstacle.radius = 0.02 + 0.06 * unit(random);
          extent = obstacle.radius;
          break;
        case ShapeKind::kBox:
          obstacle.radius = 0.0;
          obstacle.half_extents = Eigen::Vector3d(
              0.02 + 0.06 * unit(random), 0.02 + 0.06 * unit(random), 0.02 + 0.06 * unit(random));
          obstacle.rotation = test::random_rotation(random);
          extent = obstacle.half_extents.norm();
          break;
        case ShapeKind::kCapsule:
          obstacle.radius = 0.02 + 0.03 * unit(random);
          obstacle.half_length = 0.03 + 0.09 * unit(random);
          obstacle.rotation = test::random_rotation(random);
          extent = obstacle.radius + obstacle.half_length;
          break;
        case ShapeKind::kPlane:
          fail();
      }
      const double gap = -0.05 + unit(random) * (settings.influence_distance + 0.05);
      obstacle.position = point + (capsule.radius + gap + extent) * direction;
      // A sphere's gap is exact by construction; move the others to theirs (the link's axis
      // stays outside the solid's core: gap > -5 cm > -the link's radius).
      if (kind != ShapeKind::kSphere) {
        test::place_at_gap(obstacle, a, b, capsule.radius, direction, gap);
      }
      if (test::shape_clearance_at(chain, data, probe.start_configuration(), obstacle) >=
          settings.safety_distance + tolerance) {
        break;
      }
    }
    PlannerConfig config = base;
    config.obstacles = {obstacle};
    Planner planner = make_planner(config);
    Eigen::VectorXd q = planner.start_configuration();
    Eigen::VectorXd dq = Eigen::VectorXd::Zero(7);
    double min_clearance = INFINITY;
    bool overridden = false;
    for (int k = 0; k < 17000; ++k) {
      const PlannerOutput& out = planner.tick(q, dq);
      if (out.state == PlannerState::kFault) {
        std::fprintf(stderr, "%s trial %d: fault %s\n", to_string(kind), trial, out.fault);
        fail();
      }
      dq = out.joint_velocity;
      assert_true(dq.allFinite());
      for (int i = 0; i < 7; ++i) {
        ASSERT_BELOW(std::fabs(dq[i]), chain.velocity_limits()[i]);
      }
      q += dq * planner.period();
      for (int i = 0; i < 7; ++i) {
        ASSERT_BELOW(chain.lower_limits()[i], q[i]);
        ASSERT_BELOW(q[i], chain.upper_limits()[i]);
      }
      min_clearance = std::min(min_clearance, test::shape_clearance_at(chain, data, q, obstacle));
      overridden = overridden || out.safety_override;
      if (out.state == PlannerState::kDone) {
        ++done;
        break;
      }
    }
    if (min_clearance < settings.safety_distance - tolerance) {
      const Eigen::Vector3d c = obstacle.position.head<3>();
      std::fprintf(stderr, "%s trial %d: r %.3f at [%.3f %.3f %.3f]: clearance %.4f m\n",
                   to_string(kind), trial, obstacle.radius, c.x(), c.y(), c.z(), min_clearance);
      fail();
    }
    worst = std::min(worst, min_clearance);
    constrained += overridden ? 1 : 0;
  }
  std::fprintf(stderr,
               "200 %s: smallest link clearance %.4f m (safety distance %.3f m), %d runs "
               "constrained, %d reached the goal\n",
               plural(kind), worst, settings.safety_distance, constrained, done);
  ASSERT_BELOW(min_constrained, constrained);  // the obstacles were in the way, not beside it
}

}  // namespace

static void random_obstacles_near_the_links_keep_the_safety_distance(void**) {
  random_solids_keep_the_safety_distance(ShapeKind::kSphere, 5e-3, 9, 100);
}

// Boxes and capsules at the same gaps are in fewer links' way than spheres (92 and 101 of 200
// runs constrained with these seeds, against 110 for the spheres): at least 80 of them.

static void random_boxes_near_the_links_keep_the_safety_distance(void**) {
  random_solids_keep_the_safety_distance(ShapeKind::kBox, 1e-3, 18, 80);
}

static void random_capsules_near_the_links_keep_the_safety_distance(void**) {
  random_solids_keep_the_safety_distance(ShapeKind::kCapsule, 1e-3, 19, 80);
}

DMPFIELD_TEST_MAIN(cmocka_unit_test(random_obstacles_near_the_links_keep_the_safety_distance),
                   cmocka_unit_test(random_boxes_near_the_links_keep_the_safety_distance),
                   cmocka_unit_test(random_capsules_near_the_links_keep_the_safety_distance))
