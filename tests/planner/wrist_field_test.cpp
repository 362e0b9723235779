// SPDX-License-Identifier: BSD-3-Clause
// planner.wrist_field (docs/results.md, "Why the iiwa runs stop short"):
// - wrist_capsule holds the iiwa's links 6 and 7, whose capsules keep one place in the flange's
//   frame at every configuration (forward kinematics at random joints);
// - wrist_obstacle is the configuration-space obstacle: the control point's surface distance to
//   it is the carried capsule's distance to the sphere, at random poses;
// - in a kinematic closed loop on config/iiwa_6dof.yaml with a sphere on the wrist's path that
//   the flange point passes clear of, the DMP's own wrist (the wrist at the desired pose) enters
//   the sphere without the key and keeps out of it with the key, the arm never closer than the
//   safety distance less 1 mm, and the motion arrives; the ticks allocate nothing.
#include <cmath>
#include <random>

#include "allocation_counter.hpp"
#include "dmpfield/config/planner_config.hpp"
#include "dmpfield/planner/cartesian_task.hpp"
#include "dmpfield/planner/planner.hpp"
#include "planner_support.hpp"
#include "test_support.hpp"

using namespace dmpfield;

namespace {

// config/iiwa_6dof.yaml, the DMP started at once at the start configuration (as dmp-scenarios).
PlannerConfig iiwa_config() {
  PlannerConfig config = load_planner_config(dmpfield::test::repo_path("config/iiwa_6dof.yaml"));
  config.planner.start = StartMode::kMeasured;
  return config;
}

void wrist_capsule_holds_the_links_rigid_with_the_flange(void**) {
  const PlannerConfig config = iiwa_config();
  const SerialChain& chain = *config.chain;
  const std::optional<LinkCapsule> wrist = wrist_capsule(chain);
  assert_true(wrist.has_value());
  assert_int_equal(wrist->frame, chain.tip_frame());
  ChainData data(chain);
  std::mt19937 random(5);
  std::vector<Eigen::Vector3d> first;  // the links' capsule ends in the tip frame at the first q
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q(chain.num_joints());
    for (int i = 0; i < q.size(); ++i) {
      q[i] = std::uniform_real_distribution<double>(chain.lower_limits()[i],
                                                    chain.upper_limits()[i])(random);
    }
    forward_kinematics(chain, data, q);
    const Eigen::Isometry3d tip_inverse = frame_pose(data, chain.tip_frame()).inverse();
    int k = 0;
    for (const char* link : {"iiwa_link_6", "iiwa_link_7"}) {
      const int frame = chain.frame_index(link);
      for (const LinkCapsule& c : chain.capsules()) {
        if (c.frame != frame) continue;
        assert_true(c.radius <= wrist->radius);
        for (const Eigen::Vector3d& end : {c.a, c.b}) {
          const Eigen::Vector3d in_tip = tip_inverse * (frame_pose(data, frame) * end);
          // On the wrist's segment, and in the same place at every configuration.
          ASSERT_BELOW((closest_point_on_segment(wrist->a, wrist->b, in_tip) - in_tip).norm(),
                       1e-9);
          if (trial == 0) first.push_back(in_tip);
          ASSERT_BELOW((in_tip - first[k]).norm(), 1e-9);
          ++k;
        }
      }
    }
    assert_int_equal(k, 4);
  }
  // Link 5 moves against the flange with joint 6: not part of the wrist.
  const int forearm = chain.frame_index("iiwa_link_5");
  Eigen::VectorXd q = Eigen::VectorXd::Zero(chain.num_joints());
  double spread = 0.0;
  Eigen::Vector3d at_zero = Eigen::Vector3d::Zero();
  for (double q6 : {0.0, 1.0}) {
    q[5] = q6;
    forward_kinematics(chain, data, q);
    for (const LinkCapsule& c : chain.capsules()) {
      if (c.frame != forearm) continue;
      const Eigen::Vector3d in_tip =
          frame_pose(data, chain.tip_frame()).inverse() * (frame_pose(data, forearm) * c.a);
      if (q6 == 0.0) at_zero = in_tip;
      spread = std::max(spread, (in_tip - at_zero).norm());
    }
  }
  ASSERT_BELOW(0.01, spread);
}

void wrist_obstacle_is_the_configuration_space_obstacle(void**) {
  std::mt19937 random(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto vector = [&] { return Eigen::Vector3d(unit(random), unit(random), unit(random)); };
  for (int trial = 0; trial < 200; ++trial) {
    Obstacle sphere;
    sphere.position = 0.5 * vector();
    sphere.velocity = Eigen::Vector3d::Zero();
    sphere.radius = 0.01 + 0.05 * (1.0 + unit(random));
    const Eigen::Vector3d a = 0.1 * vector();
    // Every 4th a point (a == b): the obstacle stays a sphere.
    const Eigen::Vector3d b = trial % 4 == 0 ? a : Eigen::Vector3d(a + 0.15 * vector());
    const double radius = 0.06;
    const Eigen::Matrix3d R =
        Eigen::Quaterniond(Eigen::Vector4d(unit(random), unit(random), unit(random), unit(random)))
            .normalized()
            .toRotationMatrix();
    Obstacle c;
    wrist_obstacle(sphere, a, b, radius, R, c);
    assert_true(c.is_valid());
    assert_true(c.shape == (trial % 4 == 0 ? ShapeKind::kSphere : ShapeKind::kCapsule));
    for (int point = 0; point < 5; ++point) {
      const Eigen::Vector3d p = 0.6 * vector();
      const double carried =
          capsule_sphere_contact(p + R * a, p + R * b, radius, sphere.position, sphere.radius)
              .distance;
      ASSERT_NEAR(surface_distance(c, p), carried, 1e-12);
    }
  }
}

// The sphere on the wrist's path: at DMP time 7 s of the run without obstacles, 9 cm behind the
// flange along its axis (inside the wrist), radius 4 cm.
struct WristRun {
  double desired_wrist_clearance = INFINITY;  // m, the wrist at the DMP's pose to the sphere
  double arm_clearance = INFINITY;            // m, the planner's measured links
  double flange_path_clearance = INFINITY;    // m, the DMP's control point to the sphere
  PlannerOutput last;
  long long allocations = 0;
};

constexpr double kRadius = 0.04;

WristRun run_with_sphere(bool wrist_field, const Eigen::Vector3d& centre,
                         const LinkCapsule& wrist) {
  PlannerConfig config = iiwa_config();
  config.planner.wrist_field = wrist_field;
  Obstacle sphere = config.planner.obstacle_defaults;
  sphere.field = FieldType::kModulation;
  sphere.position = centre;
  sphere.velocity = Eigen::Vector3d::Zero();
  sphere.radius = kRadius;
  sphere.semi_axes.resize(0);
  Planner planner(config.planner, learn_planner_dmp(config), *config.chain, {sphere});
  WristRun run;
  Eigen::VectorXd q = planner.start_configuration();
  Eigen::VectorXd dq = Eigen::VectorXd::Zero(7);
  const int ticks = static_cast<int>(60.0 / planner.period());
  for (int k = 0; k < ticks; ++k) {
    const long long before = dmpfield::test::allocations();
    const PlannerOutput& out = planner.tick(q, dq);
    if (k > 100) run.allocations += dmpfield::test::allocations() - before;
    dq = out.joint_velocity;
    q += dq * planner.period();
    if (out.state == PlannerState::kRunning || out.state == PlannerState::kDone ||
        out.state == PlannerState::kStalled) {
      const Eigen::Matrix3d R = out.desired_orientation.toRotationMatrix();
      const Eigen::Vector3d base = out.desired_position - R * config.planner.tool_offset;
      run.desired_wrist_clearance =
          std::min(run.desired_wrist_clearance,
                   capsule_sphere_contact(base + R * wrist.a, base + R * wrist.b, wrist.radius,
                                          centre, kRadius)
                       .distance);
      run.flange_path_clearance =
          std::min(run.flange_path_clearance, (out.desired_position - centre).norm() - kRadius);
      run.arm_clearance = std::min(run.arm_clearance, out.arm_clearance);
    }
    run.last = out;
    if (out.state == PlannerState::kDone || out.state == PlannerState::kFault) break;
  }
  return run;
}

void wrist_field_keeps_the_dmps_wrist_off_a_sphere(void**) {
  PlannerConfig config = iiwa_config();
  const LinkCapsule wrist = *wrist_capsule(*config.chain);
  // The run without obstacles, to DMP time 7 s: the flange's pose there.
  Planner free(config.planner, learn_planner_dmp(config), *config.chain, {});
  Eigen::VectorXd q = free.start_configuration();
  Eigen::VectorXd dq = Eigen::VectorXd::Zero(7);
  for (int k = 0; k < 200000; ++k) {
    const PlannerOutput& out = free.tick(q, dq);
    dq = out.joint_velocity;
    q += dq * free.period();
    if (out.state == PlannerState::kRunning && out.time >= 7.0) break;
  }
  const PlannerOutput& mid = free.output();
  assert_true(mid.state == PlannerState::kRunning);
  const Eigen::Matrix3d R = mid.desired_orientation.toRotationMatrix();
  const Eigen::Vector3d centre = mid.desired_position + R * Eigen::Vector3d(0.0, 0.0, -0.09);

  const WristRun off = run_with_sphere(false, centre, wrist);
  const WristRun on = run_with_sphere(true, centre, wrist);
  std::fprintf(stderr,
               "wrist field off: %s (%s), DMP's wrist %.3f m, flange %.3f m, arm %.3f m; on: %s, "
               "DMP's wrist %.3f m, flange %.3f m, arm %.3f m\n",
               to_string(off.last.state), off.last.fault, off.desired_wrist_clearance,
               off.flange_path_clearance, off.arm_clearance, to_string(on.last.state),
               on.desired_wrist_clearance, on.flange_path_clearance, on.arm_clearance);
  // The scenario: the flange point alone passes the sphere, its wrist would not.
  ASSERT_BELOW(0.0, off.flange_path_clearance);
  ASSERT_BELOW(off.desired_wrist_clearance, 0.0);
  // With the key: the DMP plans the wrist round it (less the field's saturation distance), the
  // arm keeps its safety distance and arrives.
  ASSERT_BELOW(-Obstacle().min_distance, on.desired_wrist_clearance);
  ASSERT_BELOW(config.planner.arm_avoidance.safety_distance - 1e-3, on.arm_clearance);
  assert_true(on.last.state == PlannerState::kDone);
  ASSERT_BELOW(on.last.goal_position_error, config.planner.goal_tolerance_position);
  assert_int_equal(on.allocations, 0);
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(cmocka_unit_test(wrist_capsule_holds_the_links_rigid_with_the_flange),
                   cmocka_unit_test(wrist_obstacle_is_the_configuration_space_obstacle),
                   cmocka_unit_test(wrist_field_keeps_the_dmps_wrist_off_a_sphere))
// clang-format on
