// SPDX-License-Identifier: BSD-3-Clause
// Whole-arm avoidance in kinematic closed loops (no processes): 200 random static obstacles
// placed near random links of configurations the 6-DOF motion passes through; no link ever comes
// closer than the safety distance minus 5 mm, and every command is finite and within the limits.
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "dmpfield/config/planner_config.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/kinematics/link_capsule.hpp"
#include "dmpfield/planner/planner.hpp"
#include "planner_support.hpp"
#include "test_support.hpp"

using namespace dmpfield;
using dmpfield::test::repo_path;

namespace {

constexpr double kTolerance = 5e-3;  // m below the safety distance

// Clearance of a sphere (c, r) to the chain's capsules at q (the simulator's arm_clearance).
double clearance_at(const SerialChain& chain, ChainData& data, const Eigen::VectorXd& q,
                    const Eigen::Vector3d& c, double r) {
  forward_kinematics(chain, data, q);
  double clearance = INFINITY;
  for (const LinkCapsule& capsule : chain.capsules()) {
    const Eigen::Isometry3d& X = frame_pose(data, capsule.frame);
    clearance = std::min(
        clearance,
        capsule_sphere_contact(X * capsule.a, X * capsule.b, capsule.radius, c, r).distance);
  }
  return clearance;
}

}  // namespace

static void random_obstacles_near_the_links_keep_the_safety_distance(void**) {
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
  std::mt19937 random(9);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  int done = 0;
  int constrained = 0;
  double worst = INFINITY;
  for (int trial = 0; trial < 200; ++trial) {
    // Next to a point of a random link's axis at a random configuration of the motion, from 5 cm
    // inside its surface (in the link's way) to the influence distance outside, and at least the
    // safety distance + 5 mm from every link at the start.
    Eigen::Vector3d centre;
    double radius = 0.0;
    for (;;) {
      const Eigen::VectorXd& q = path[random() % path.size()];
      const LinkCapsule& capsule = chain.capsules()[moving[random() % moving.size()]];
      forward_kinematics(chain, data, q);
      const Eigen::Isometry3d& X = frame_pose(data, capsule.frame);
      const Eigen::Vector3d point = X * (capsule.a + unit(random) * (capsule.b - capsule.a));
      const Eigen::Vector3d direction =
          Eigen::Vector3d(normal(random), normal(random), normal(random)).normalized();
      radius = 0.02 + 0.06 * unit(random);
      const double gap = -0.05 + unit(random) * (settings.influence_distance + 0.05);
      centre = point + (capsule.radius + gap + radius) * direction;
      if (clearance_at(chain, data, probe.start_configuration(), centre, radius) >=
          settings.safety_distance + kTolerance) {
        break;
      }
    }
    PlannerConfig config = base;
    Obstacle obstacle = probe.obstacle_defaults();
    obstacle.position = centre;
    obstacle.velocity = Eigen::Vector3d::Zero();
    obstacle.radius = radius;
    config.obstacles = {obstacle};
    Planner planner = make_planner(config);
    Eigen::VectorXd q = planner.start_configuration();
    Eigen::VectorXd dq = Eigen::VectorXd::Zero(7);
    double min_clearance = INFINITY;
    bool overridden = false;
    for (int k = 0; k < 17000; ++k) {
      const PlannerOutput& out = planner.tick(q, dq);
      if (out.state == PlannerState::kFault) {
        std::fprintf(stderr, "trial %d: fault %s\n", trial, out.fault);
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
      min_clearance = std::min(min_clearance, clearance_at(chain, data, q, centre, radius));
      overridden = overridden || out.safety_override;
      if (out.state == PlannerState::kDone) {
        ++done;
        break;
      }
    }
    if (min_clearance < settings.safety_distance - kTolerance) {
      std::fprintf(stderr, "trial %d: obstacle r %.3f at [%.3f %.3f %.3f]: clearance %.4f m\n",
                   trial, radius, centre.x(), centre.y(), centre.z(), min_clearance);
      fail();
    }
    worst = std::min(worst, min_clearance);
    constrained += overridden ? 1 : 0;
  }
  std::fprintf(stderr,
               "200 obstacles: smallest link clearance %.4f m (safety distance %.3f m), %d runs "
               "constrained, %d reached the goal\n",
               worst, settings.safety_distance, constrained, done);
  assert_true(constrained > 100);  // the obstacles were in the way, not beside it
}

DMPFIELD_TEST_MAIN(cmocka_unit_test(random_obstacles_near_the_links_keep_the_safety_distance))
