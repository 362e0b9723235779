// SPDX-License-Identifier: BSD-3-Clause
// The arm's detour (planner.arm_detour; EQUATIONS.md, "The arm's detour"):
// - the clearance bound the edges are certified with, |d(q) - d(q')| <= sum_j R_j |q_j - q'_j|,
//   holds for random configurations and joint changes of the iiwa against random spheres;
// - config/iiwa_detour.yaml in a kinematic closed loop: without the detour the planner ends
//   stalled, the arm held (the reason says so); with it, done at the goal pose, no link ever
//   inside a sphere, within the joint and velocity limits, never a NaN;
// - the path ArmDetour plans from that held arm: it starts at the held q, ends at the goal pose
//   (forward kinematics), keeps the joint limit margin, and dense samples of every edge (1000 per
//   edge) keep the certified floor; planned twice, the same path;
// - no tick allocates (the request, the stall, the blends), nor does taking the path;
// - a goal pose held only inside a sphere: no detour, with the reason, and the planner's stall
//   reason names it; a result for another request is ignored and a path that does not start at
//   the request's q is refused.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

#include "allocation_counter.hpp"
#include "dmpfield/config/planner_config.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/planner/arm_detour.hpp"
#include "dmpfield/planner/planner.hpp"
#include "planner_support.hpp"
#include "test_support.hpp"

using namespace dmpfield;

namespace {

PlannerConfig detour_config(bool enabled) {
  PlannerConfig c = load_planner_config(dmpfield::test::repo_path("config/iiwa_detour.yaml"));
  c.planner.arm_detour.enabled = enabled;
  // The arm starts at the DMP's start pose (as in dmp-scenarios): no approach.
  c.planner.start = StartMode::kMeasured;
  return c;
}

struct DetourRun {
  PlannerOutput last;
  Eigen::VectorXd q;
  Eigen::VectorXd held_q;  // the arm when the planner first asked for a detour (empty: never)
  double min_arm_clearance = INFINITY;
  double max_velocity_ratio = 0.0;
  double min_limit_margin = INFINITY;
  bool finite = true;
  bool detoured = false;
  std::string stall_reason;
  std::size_t tick_allocations = 0;  // made inside Planner::tick, over the whole run
};

// The arm as a perfect velocity source for `seconds`, the detour planned between ticks.
DetourRun run_loop(Planner& planner, double seconds, bool plan) {
  DetourRun run;
  const SerialChain& chain = planner.chain();
  Eigen::VectorXd q = planner.start_configuration();
  Eigen::VectorXd dq = Eigen::VectorXd::Zero(chain.num_joints());
  const int ticks = static_cast<int>(seconds / planner.period());
  for (int k = 0; k < ticks; ++k) {
    const std::size_t before = dmpfield::test::allocations();
    const PlannerOutput& out = planner.tick(q, dq);
    run.tick_allocations += dmpfield::test::allocations() - before;
    if (out.state == PlannerState::kStalled) run.stall_reason = out.fault;
    if (planner.detour_request() != nullptr && run.held_q.size() == 0) run.held_q = q;
    if (plan) planner.plan_detour_now();
    run.detoured = run.detoured || out.detour;
    dq = out.joint_velocity;
    run.finite = run.finite && dq.allFinite();
    q += dq * planner.period();
    run.min_arm_clearance = std::min(run.min_arm_clearance, out.arm_clearance);
    for (int i = 0; i < chain.num_joints(); ++i) {
      run.max_velocity_ratio =
          std::max(run.max_velocity_ratio, std::fabs(dq[i]) / chain.velocity_limits()[i]);
      run.min_limit_margin = std::min(
          {run.min_limit_margin, q[i] - chain.lower_limits()[i], chain.upper_limits()[i] - q[i]});
    }
    run.last = out;
    if (out.state == PlannerState::kDone || out.state == PlannerState::kFault) break;
  }
  run.q = q;
  return run;
}

// The planner's pending request once the loop (no detour planned) has held the arm for 2.5 tau.
DetourRequest held_request(Planner& planner) {
  run_loop(planner, 2.5 * planner.tau(), false);
  const DetourRequest* pending = planner.detour_request();
  assert_non_null(pending);
  return *pending;
}

void clearance_bound_holds(void**) {
  const PlannerConfig config = detour_config(true);
  const SerialChain& chain = *config.chain;
  const PlannerSettings& s = config.planner;
  ArmDetour detour(chain, s.arm_detour, s.arm_avoidance.safety_distance, s.tool_offset,
                   s.joint_limit_margin);
  for (int j = 0; j < chain.num_joints(); ++j) assert_true(detour.reach()[j] > 0.0);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int checked = 0;
  double tightest = 0.0;  // the largest |d - d'| / bound seen
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<Obstacle> spheres(1);
    spheres[0].position = Eigen::Vector3d(unit(random) - 0.5, unit(random) - 0.5, unit(random));
    spheres[0].radius = 0.02 + 0.08 * unit(random);
    Eigen::VectorXd q(chain.num_joints());
    Eigen::VectorXd q2(chain.num_joints());
    const double size = trial % 2 == 0 ? 0.01 : 0.3;
    for (int i = 0; i < q.size(); ++i) {
      q[i] = chain.lower_limits()[i] +
             unit(random) * (chain.upper_limits()[i] - chain.lower_limits()[i]);
      q2[i] = q[i] + size * (2.0 * unit(random) - 1.0);
    }
    const double d = detour.clearance(q, spheres);
    const double d2 = detour.clearance(q2, spheres);
    const double bound = detour.reach().dot((q2 - q).cwiseAbs());
    ASSERT_BELOW(std::fabs(d2 - d), bound + 1e-12);
    tightest = std::max(tightest, std::fabs(d2 - d) / bound);
    ++checked;
  }
  assert_int_equal(checked, 2000);
  std::printf("largest |d(q') - d(q)| / bound over 2000 pairs: %.4f\n", tightest);
  // The bound is not vacuous: some changes come within a factor 3 of it.
  assert_true(tightest > 1.0 / 3.0);
}

void held_arm_stalls_without_the_detour(void**) {
  const PlannerConfig config = detour_config(false);
  Planner planner(config.planner, learn_planner_dmp(config), *config.chain, config.obstacles);
  const DetourRun run = run_loop(planner, 2.5 * planner.tau(), false);
  assert_int_equal(static_cast<int>(run.last.state), static_cast<int>(PlannerState::kStalled));
  assert_non_null(std::strstr(run.stall_reason.c_str(), "the arm held"));
  assert_null(std::strstr(run.stall_reason.c_str(), "detour"));
  ASSERT_BELOW(0.1, run.last.goal_position_error);
  // The links start 5 mm from a sphere (inside the safety distance, pushed out from there) and
  // never touch it; held, a link sits at the safety distance.
  assert_true(run.min_arm_clearance > 0.0);
  ASSERT_NEAR(run.last.arm_clearance, config.planner.arm_avoidance.safety_distance, 1e-3);
}

void held_arm_arrives_with_the_detour(void**) {
  const PlannerConfig config = detour_config(true);
  Planner planner(config.planner, learn_planner_dmp(config), *config.chain, config.obstacles);
  const DetourRun run = run_loop(planner, 2.5 * planner.tau(), true);
  assert_true(run.detoured);
  assert_non_null(std::strstr(run.stall_reason.c_str(), "planning a detour"));
  assert_int_equal(static_cast<int>(run.last.state), static_cast<int>(PlannerState::kDone));
  ASSERT_BELOW(run.last.goal_position_error, config.planner.goal_tolerance_position);
  ASSERT_BELOW(run.last.goal_orientation_error, config.planner.goal_tolerance_orientation);
  // Never a contact (the links start 5 mm from a sphere), and clear at the end.
  assert_true(run.min_arm_clearance > 0.0);
  ASSERT_BELOW(config.planner.arm_avoidance.safety_distance - 1e-3, run.last.arm_clearance);
  ASSERT_BELOW(run.max_velocity_ratio, config.planner.velocity_limit_fraction + 1e-9);
  assert_true(run.min_limit_margin > 0.0);
  assert_true(run.finite);
  // The request, the stall and the path's blends are ticks like any other: no allocation.
  ASSERT_NEAR(static_cast<double>(run.tick_allocations), 0.0, 0.0);
}

void planned_path_is_certified(void**) {
  const PlannerConfig config = detour_config(true);
  Planner planner(config.planner, learn_planner_dmp(config), *config.chain, config.obstacles);
  const DetourRun held = run_loop(planner, 2.5 * planner.tau(), false);
  assert_int_equal(static_cast<int>(held.held_q.size()), 7);
  const DetourRequest* request = planner.detour_request();
  assert_non_null(request);
  const SerialChain& chain = planner.chain();
  const PlannerSettings& s = config.planner;
  ArmDetour detour(chain, s.arm_detour, s.arm_avoidance.safety_distance, s.tool_offset,
                   s.joint_limit_margin);
  const std::size_t planning = dmpfield::test::allocations();
  const DetourResult result = detour.plan(*request);
  assert_true(dmpfield::test::allocations() > planning);  // the counter counts: planning allocates
  assert_true(result.found);
  assert_true(result.path.size() >= 2);
  ASSERT_NEAR((result.path.front() - request->q).norm(), 0.0, 0.0);
  // The end at the goal pose.
  ChainData data(chain);
  forward_kinematics(chain, data, result.path.back());
  const Eigen::Isometry3d& X = frame_pose(data, chain.tip_frame());
  ASSERT_BELOW((X.translation() - request->goal.translation()).norm(), 1e-6);
  ASSERT_BELOW(Eigen::AngleAxisd(X.linear().transpose() * request->goal.linear()).angle(), 1e-5);
  // Dense samples of every edge keep the floor, d_s + clearance, every edge that starts from a
  // configuration keeping it; the held arm's way out keeps the held arm's clearance less 2 mm
  // (the clearance grows on the way out).
  const double d_s = s.arm_avoidance.safety_distance;
  const double floor = d_s + s.arm_detour.clearance;
  const double start = detour.clearance(request->q, request->obstacles);
  std::vector<Obstacle> obstacles = request->obstacles;
  double lowest = INFINITY;
  for (std::size_t k = 1; k < result.path.size(); ++k) {
    for (int i = 0; i <= 1000; ++i) {
      const Eigen::VectorXd q =
          result.path[k - 1] + (i / 1000.0) * (result.path[k] - result.path[k - 1]);
      const double d = detour.clearance(q, obstacles);
      lowest = std::min(lowest, d);
      ASSERT_BELOW(std::min(floor, start - 0.002) - 1e-12, d);
      if (k > 1 && detour.clearance(result.path[k - 1], obstacles) >= floor) {
        ASSERT_BELOW(floor - 1e-12, d);
      }
    }
    for (int j = 0; j < 7; ++j) {
      assert_true(result.path[k][j] >= chain.lower_limits()[j] + s.joint_limit_margin - 1e-12);
      assert_true(result.path[k][j] <= chain.upper_limits()[j] - s.joint_limit_margin + 1e-12);
    }
  }
  assert_true(lowest > 0.0);
  // Deterministic: the same request, the same path.
  const DetourResult again = detour.plan(*request);
  assert_int_equal(static_cast<int>(again.path.size()), static_cast<int>(result.path.size()));
  for (std::size_t k = 0; k < result.path.size(); ++k) {
    ASSERT_NEAR((again.path[k] - result.path[k]).norm(), 0.0, 0.0);
  }
  // A result for another request is ignored, a path from elsewhere refused.
  DetourResult stale = result;
  stale.id = request->id + 1;
  assert_int_equal(static_cast<int>(planner.deliver_detour(stale)), static_cast<int>(Status::kOk));
  assert_non_null(planner.detour_request());
  DetourResult moved = result;
  moved.path.front()[0] += 0.1;
  assert_int_equal(static_cast<int>(planner.deliver_detour(moved)),
                   static_cast<int>(Status::kInvalidArgument));
  assert_non_null(planner.detour_request());
  const std::size_t before = dmpfield::test::allocations();
  assert_int_equal(static_cast<int>(planner.deliver_detour(result)), static_cast<int>(Status::kOk));
  ASSERT_NEAR(static_cast<double>(dmpfield::test::allocations() - before), 0.0, 0.0);
  assert_null(planner.detour_request());
  assert_true(planner.output().state == PlannerState::kRunning);
}

// Where iiwa-sim's arm was held (tools/launch config/iiwa_detour.yaml --lockstep, the planner's
// request at 10.4 s): the detour is found from there too.
void detour_from_the_simulated_arm(void**) {
  const PlannerConfig config = detour_config(true);
  Planner planner(config.planner, learn_planner_dmp(config), *config.chain, config.obstacles);
  DetourRequest request = held_request(planner);
  request.q = (Eigen::VectorXd(7) << -1.0465233337474795, -0.99366982279119964, 0.24349901406894681,
               -1.9808294346671345, 0.86891384724886045, -0.85546758062567885, 0.59121657136169325)
                  .finished();
  const PlannerSettings& s = config.planner;
  ArmDetour detour(planner.chain(), s.arm_detour, s.arm_avoidance.safety_distance, s.tool_offset,
                   s.joint_limit_margin);
  const DetourResult result = detour.plan(request);
  assert_true(result.found);
}

void goal_pose_inside_a_sphere_has_no_detour(void**) {
  const PlannerConfig config = detour_config(true);
  Planner planner(config.planner, learn_planner_dmp(config), *config.chain, config.obstacles);
  DetourRequest request = held_request(planner);
  const DetourRequest* pending = planner.detour_request();
  // A sphere round link 6 at the goal pose: the wrist is rigid with the flange, so every
  // configuration of the goal pose has it inside.
  Obstacle wrist = request.obstacles.front();
  wrist.position = request.goal * Eigen::Vector3d(0.0, 0.0, -0.08);
  wrist.radius = 0.05;
  request.obstacles.push_back(wrist);
  const PlannerSettings& s = config.planner;
  ArmDetour detour(planner.chain(), s.arm_detour, s.arm_avoidance.safety_distance, s.tool_offset,
                   s.joint_limit_margin);
  const DetourResult result = detour.plan(request);
  assert_false(result.found);
  assert_int_equal(result.goal_configurations, 0);
  assert_non_null(std::strstr(result.reason.c_str(), "no configuration of the goal pose"));
  DetourResult none = result;
  none.id = pending->id;
  assert_int_equal(static_cast<int>(planner.deliver_detour(none)), static_cast<int>(Status::kOk));
  assert_null(planner.detour_request());
  assert_non_null(std::strstr(planner.output().fault, "none found, no configuration"));
}

}  // namespace

DMPFIELD_TEST_MAIN(cmocka_unit_test(clearance_bound_holds),
                   cmocka_unit_test(held_arm_stalls_without_the_detour),
                   cmocka_unit_test(held_arm_arrives_with_the_detour),
                   cmocka_unit_test(planned_path_is_certified),
                   cmocka_unit_test(detour_from_the_simulated_arm),
                   cmocka_unit_test(goal_pose_inside_a_sphere_has_no_detour))
