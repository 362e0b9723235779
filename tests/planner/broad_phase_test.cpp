// SPDX-License-Identifier: BSD-3-Clause
// The whole-arm avoidance's fast path (the broad phase, the active set's system kept from one
// iteration to the next) changes nothing but the cost: kinematic closed loops on the committed
// whole-arm configs, on random obstacle sets and on the benchmark's obstacles around the links,
// once on the fast path and once on the reference path (ArmAvoidance::set_reference: the code
// before both), give every tick the same command to 1e-12 and the same clearances; also with
// boxes, capsules and a plane (issue 18).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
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

constexpr double kTolerance = 1e-12;  // rad/s per joint, m for the clearances

struct Comparison {
  int ticks = 0;
  int constrained = 0;     // ticks with an active inequality
  long long exact = 0;     // exact distances of the fast path
  long long pairs = 0;     // capsule-obstacle pairs
  double max_error = 0.0;  // rad/s, largest command difference
};

// Both closed loops side by side (each with its own joints) for `seconds`; fails on the first
// tick whose state, command or clearances differ.
Comparison compare(const char* what, const PlannerConfig& config, double seconds) {
  Planner fast = make_planner(config);
  Planner reference = make_planner(config);
  reference.arm_avoidance().set_reference(true);
  const int n = fast.chain().num_joints();
  const int capsules = static_cast<int>(fast.chain().capsules().size());
  Eigen::VectorXd q_fast = fast.start_configuration(), q_reference = q_fast;
  Eigen::VectorXd dq_fast = Eigen::VectorXd::Zero(n), dq_reference = dq_fast;
  Comparison result;
  PlannerState last = PlannerState::kWaiting;
  const int ticks = static_cast<int>(seconds / fast.period());
  for (int k = 0; k < ticks; ++k) {
    const PlannerOutput& a = fast.tick(q_fast, dq_fast);
    const PlannerOutput& b = reference.tick(q_reference, dq_reference);
    if (a.state != b.state) {
      std::fprintf(stderr, "%s, tick %d: state %s against %s\n", what, k, to_string(a.state),
                   to_string(b.state));
      fail();
    }
    const double error = (a.joint_velocity - b.joint_velocity).cwiseAbs().maxCoeff();
    if (!(error <= kTolerance)) {
      std::fprintf(stderr, "%s, tick %d: commands differ by %.3g rad/s\n", what, k, error);
      fail();
    }
    assert_true(a.joint_velocity.allFinite());
    result.max_error = std::max(result.max_error, error);
    ASSERT_NEAR(a.arm_clearance, b.arm_clearance, kTolerance);
    assert_true(a.closest_link == b.closest_link);
    for (int f = 0; f < a.link_clearance.size(); ++f) {
      if (std::isinf(b.link_clearance[f])) {
        assert_true(a.link_clearance[f] == b.link_clearance[f]);
      } else {
        ASSERT_NEAR(a.link_clearance[f], b.link_clearance[f], kTolerance);
      }
    }
    assert_true(a.arm_constraints == b.arm_constraints);
    result.constrained += a.arm_constraints > 0 ? 1 : 0;
    result.exact += fast.arm_avoidance().num_exact();
    result.pairs += static_cast<long long>(capsules) * fast.obstacles().gathered();
    ++result.ticks;
    last = a.state;
    dq_fast = a.joint_velocity;
    dq_reference = b.joint_velocity;
    q_fast += dq_fast * fast.period();
    q_reference += dq_reference * reference.period();
    if (a.state == PlannerState::kDone || a.state == PlannerState::kFault) break;
  }
  std::fprintf(stderr,
               "%s: %d ticks (%s), %d constrained, %lld of %lld distances exact, largest "
               "command difference %.3g rad/s\n",
               what, result.ticks, to_string(last), result.constrained, result.exact, result.pairs,
               result.max_error);
  return result;
}

}  // namespace

static void the_committed_whole_arm_configs_give_the_same_commands(void**) {
  for (const char* name : {"config/iiwa_elbow_obstacle.yaml", "config/iiwa_link_in_the_way.yaml"}) {
    const PlannerConfig config = load_planner_config(repo_path(name));
    const Comparison run = compare(name, config, 25.0);
    ASSERT_BELOW(100.0, run.constrained);  // the avoidance acted
  }
}

// Random static obstacles (radius 2-8 cm) in a box around the arm's workspace, 16 and 64 of
// them (64: the ObstacleSet's capacity), 10 cm or more from the arm at the start, some in the
// links' way later, most out of reach.
static void random_obstacle_sets_give_the_same_commands(void**) {
  const PlannerConfig base = load_planner_config(repo_path("config/iiwa_6dof.yaml"));
  std::mt19937 random(22);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int constrained = 0;
  long long exact = 0, pairs = 0;
  for (int set = 0; set < 4; ++set) {
    const int count = set % 2 == 0 ? 16 : 64;
    Planner probe = make_planner(base);
    PlannerConfig config = base;
    config.obstacles.clear();
    const SerialChain& chain = probe.chain();
    ChainData data(chain);
    forward_kinematics(chain, data, probe.start_configuration());
    while (static_cast<int>(config.obstacles.size()) < count) {
      Obstacle obstacle = probe.obstacle_defaults();
      obstacle.position = Eigen::Vector3d(-0.8 + 1.6 * unit(random), -0.8 + 1.6 * unit(random),
                                          0.0 + 1.4 * unit(random));
      obstacle.velocity = Eigen::Vector3d::Zero();
      obstacle.radius = 0.02 + 0.06 * unit(random);
      obstacle.lambda = 0.0;  // the flange field off: the whole-arm avoidance alone acts
      // Clear of the arm at the start (else the approach cannot finish): 10 cm from every link.
      double clearance = INFINITY;
      for (const LinkCapsule& capsule : chain.capsules()) {
        const Eigen::Isometry3d& X = frame_pose(data, capsule.frame);
        clearance =
            std::min(clearance, capsule_sphere_contact(X * capsule.a, X * capsule.b, capsule.radius,
                                                       obstacle.position, obstacle.radius)
                                    .distance);
      }
      if (clearance > 0.1) config.obstacles.push_back(obstacle);
    }
    const std::string what =
        "random set " + std::to_string(set) + " (" + std::to_string(count) + " obstacles)";
    const Comparison run = compare(what.c_str(), config, 14.0);
    constrained += run.constrained;
    exact += run.exact;
    pairs += run.pairs;
  }
  ASSERT_BELOW(100.0, constrained);                       // the avoidance acted
  ASSERT_BELOW(static_cast<double>(exact), 0.5 * pairs);  // the broad phase skipped most
}

// dmp-bench's workload: 16 and 64 obstacles 5 cm from the links at the start (every fifth
// moving at 2 cm/s), where the active set fills up (as many inequalities as joints).
static void obstacles_around_the_links_give_the_same_commands(void**) {
  const PlannerConfig base = load_planner_config(repo_path("config/iiwa_6dof.yaml"));
  for (int count : {16, 64}) {
    Planner probe = make_planner(base);
    PlannerConfig config = base;
    config.obstacles =
        dmpfield::test::obstacles_near_the_arm(probe, probe.start_configuration(), count);
    for (int i = 0; i < count; i += 5) config.obstacles[i].velocity = Eigen::Vector3d(0, 0, 0.02);
    const std::string what = std::to_string(count) + " obstacles around the links";
    const Comparison run = compare(what.c_str(), config, 8.0);
    ASSERT_BELOW(1000.0, run.constrained);
  }
}

// Issue 18: every shape. dmp-bench's 16 boxes around the links (every fifth moving), and random
// sets of 16 and 64 boxes (a tenth of them shelf boards), capsules and spheres mixed with the
// table plane under the arm (z = 0; the plane's broad phase is its signed distance), the flange
// field off.
static void shapes_give_the_same_commands(void**) {
  const PlannerConfig base = load_planner_config(repo_path("config/iiwa_6dof.yaml"));
  {
    Planner probe = make_planner(base);
    PlannerConfig config = base;
    config.obstacles = dmpfield::test::boxes_near_the_arm(probe, probe.start_configuration(), 16);
    for (int i = 0; i < 16; i += 5) config.obstacles[i].velocity = Eigen::Vector3d(0, 0, 0.02);
    const Comparison run = compare("16 boxes around the links", config, 8.0);
    ASSERT_BELOW(1000.0, run.constrained);
  }
  std::mt19937 random(23);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int constrained = 0;
  long long exact = 0, pairs = 0;
  for (int set = 0; set < 4; ++set) {
    const int count = set % 2 == 0 ? 16 : 64;
    Planner probe = make_planner(base);
    PlannerConfig config = base;
    config.obstacles.clear();
    const SerialChain& chain = probe.chain();
    ChainData data(chain);
    forward_kinematics(chain, data, probe.start_configuration());
    Obstacle table = probe.obstacle_defaults();
    table.shape = ShapeKind::kPlane;
    table.position = Eigen::Vector3d::Zero();
    table.velocity = Eigen::Vector3d::Zero();
    table.radius = 0.0;
    table.lambda = 0.0;
    config.obstacles.push_back(table);
    while (static_cast<int>(config.obstacles.size()) < count) {
      Obstacle obstacle = probe.obstacle_defaults();
      obstacle.position = Eigen::Vector3d(-0.8 + 1.6 * unit(random), -0.8 + 1.6 * unit(random),
                                          0.1 + 1.3 * unit(random));
      obstacle.velocity = Eigen::Vector3d::Zero();
      obstacle.lambda = 0.0;
      const double kind = unit(random);
      if (kind < 0.1) {
        // A shelf board: 60 x 40 cm, 2 cm thick (its bounding sphere is loose: the slab bound).
        obstacle.shape = ShapeKind::kBox;
        obstacle.radius = 0.0;
        obstacle.half_extents = Eigen::Vector3d(0.3, 0.2, 0.01);
        obstacle.rotation = dmpfield::test::random_rotation(random);
      } else if (kind < 0.4) {
        obstacle.shape = ShapeKind::kBox;
        obstacle.radius = unit(random) < 0.25 ? 0.01 : 0.0;
        obstacle.half_extents = Eigen::Vector3d(
            0.015 + 0.06 * unit(random), 0.015 + 0.06 * unit(random), 0.015 + 0.06 * unit(random));
        obstacle.rotation = dmpfield::test::random_rotation(random);
      } else if (kind < 0.8) {
        obstacle.shape = ShapeKind::kCapsule;
        obstacle.radius = 0.02 + 0.04 * unit(random);
        obstacle.half_length = 0.12 * unit(random);
        obstacle.rotation = dmpfield::test::random_rotation(random);
      } else {
        obstacle.radius = 0.02 + 0.06 * unit(random);
      }
      // 10 cm from every link at the start.
      if (dmpfield::test::shape_clearance(chain, data, obstacle) > 0.1) {
        config.obstacles.push_back(obstacle);
      }
    }
    const std::string what = "random shapes " + std::to_string(set) + " (table + " +
                             std::to_string(count - 1) + " solids)";
    const Comparison run = compare(what.c_str(), config, 14.0);
    constrained += run.constrained;
    exact += run.exact;
    pairs += run.pairs;
  }
  ASSERT_BELOW(100.0, constrained);                       // the avoidance acted
  ASSERT_BELOW(static_cast<double>(exact), 0.5 * pairs);  // the broad phase skipped most
}

DMPFIELD_TEST_MAIN(cmocka_unit_test(obstacles_around_the_links_give_the_same_commands),
                   cmocka_unit_test(shapes_give_the_same_commands),
                   cmocka_unit_test(the_committed_whole_arm_configs_give_the_same_commands),
                   cmocka_unit_test(random_obstacle_sets_give_the_same_commands))
