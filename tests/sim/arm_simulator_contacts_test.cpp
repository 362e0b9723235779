// SPDX-License-Identifier: BSD-3-Clause
// The ODE simulator core in-process (no LCM), its obstacles: the overlap rule, contacts that push
// the arm or only sense, obstacle motion and lifetime, permanent obstacles, contacts that never
// break the joint limits, obstacles beyond the simulator's bounds refused, and an ODE failure
// that ends the process. Part of test_sim_core (its main():
// arm_simulator_test.cpp).
#include <ode/ode.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/kinematics/link_capsule.hpp"
#include "sim/ode_support.hpp"
#include "sim/sim_fixtures.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::Obstacle;
using dmpfield::ObstacleUpdate;
using dmpfield::sim::ArmSimulator;
using dmpfield::test::default_parameters;
using dmpfield::test::idle;
using dmpfield::test::iiwa_model;
using dmpfield::test::run;
using dmpfield::test::sphere;
using dmpfield::test::start_q;

// The overlap rule: a live obstacle that would start inside the arm is refused, naming the link.
void obstacle_inside_the_arm_is_refused(void**) {
  ArmSimulator sim(iiwa_model(), default_parameters());
  const ObstacleUpdate update =
      sim.add_or_update_obstacle(1, sphere(dmpfield::test::link4_origin(), 0.1), 0.0, 0.0);
  assert_true(update == ObstacleUpdate::kOverlaps);
  const std::string reason = sim.refusal(update);
  assert_non_null(std::strstr(reason.c_str(), "overlaps iiwa_link_"));
  assert_int_equal(sim.state().num_obstacles, 0);
  // An update that would move a live obstacle into the arm is refused; the obstacle stays.
  const Eigen::Vector3d away = dmpfield::test::link4_origin() + Eigen::Vector3d(0.5, 0.0, 0.0);
  assert_true(sim.add_or_update_obstacle(1, sphere(away, 0.1), 0.0, 0.0) == ObstacleUpdate::kAdded);
  assert_true(sim.add_or_update_obstacle(1, sphere(dmpfield::test::link4_origin(), 0.1), 0.0,
                                         0.0) == ObstacleUpdate::kOverlaps);
  idle(sim, 10);
  assert_int_equal(sim.state().num_obstacles, 1);
  assert_int_equal(sim.state().contacts_total, 0);
}

// A sphere sweeping into link 4 at 1 m/s from 0.4 m away pushes it.
void obstacle_on_the_arm_pushes_it(void**) {
  ArmSimulator sim(iiwa_model(), default_parameters());
  Obstacle obstacle = sphere(dmpfield::test::link4_origin() + Eigen::Vector3d(0.4, 0.0, 0.0), 0.1);
  obstacle.velocity = Eigen::Vector3d(-1.0, 0.0, 0.0);
  assert_true(sim.add_or_update_obstacle(1, obstacle, 0.0, 0.0) == ObstacleUpdate::kAdded);
  while (sim.state().num_contacts == 0 && sim.state().sim_time < 0.5) idle(sim, 1);
  assert_true(sim.state().num_contacts > 0);
  // The sphere arriving on link 4's origin touches link 4 (body 4: moved by joint index 3), not
  // the base.
  assert_true((sim.state().contact_links & (1 << 4)) != 0);
  assert_int_equal(sim.state().contact_links & 1, 0);
  idle(sim, 200);
  assert_true(sim.state().contacts_total > 0);
  assert_int_equal(sim.state().num_obstacles, 1);
  ASSERT_BELOW(1e-3, (sim.state().q - start_q()).norm());
  assert_true(sim.state().q.allFinite());
  assert_true(sim.remove_obstacle(1));
  assert_false(sim.remove_obstacle(1));
  idle(sim, 1);
  assert_int_equal(sim.state().num_contacts, 0);
  assert_int_equal(sim.state().contact_links, 0);
  assert_int_equal(sim.state().num_obstacles, 0);
}

void sensing_only_contacts_do_not_push(void**) {
  dmpfield::sim::SimParameters parameters = default_parameters();
  parameters.collision_response = false;
  ArmSimulator sim(iiwa_model(), parameters);
  sim.add_permanent_obstacle(sphere(dmpfield::test::link4_origin(), 0.1));  // not refused
  idle(sim, 200);
  assert_true(sim.state().num_contacts > 0);
  assert_true(sim.state().contacts_total >= 200 * sim.state().num_contacts);
  ASSERT_BELOW((sim.state().q - start_q()).norm(), 1e-6);
}

// A sphere of r = 0.05 m at z = 0.08 m moving at -1 m/s along x from x = 2 m touches the base's
// cylinder (r = 0.08 m) when its centre reaches x = 0.13 m, at t = 1.87 s.
void moving_obstacle_arrives_on_time(void**) {
  ArmSimulator sim(iiwa_model(), default_parameters());
  Obstacle obstacle = sphere(Eigen::Vector3d(2.0, 0.0, 0.08), 0.05);
  obstacle.velocity = Eigen::Vector3d(-1.0, 0.0, 0.0);
  sim.add_or_update_obstacle(9, obstacle, 0.0, 0.0);
  double first_contact = -1.0;
  while (sim.state().sim_time < 2.0 && first_contact < 0.0) {
    const double before = sim.state().sim_time;
    sim.step(before);
    if (sim.state().num_contacts > 0) first_contact = before;
  }
  ASSERT_NEAR(first_contact, 1.87, 2e-3);
  assert_int_equal(sim.state().contact_links, 1);  // the base only
}

void obstacle_lifetime_expires(void**) {
  ArmSimulator sim(iiwa_model(), default_parameters());
  const Obstacle obstacle = sphere(Eigen::Vector3d(1.0, 1.0, 1.0), 0.1);
  sim.add_or_update_obstacle(2, obstacle, 0.1, 0.0);
  sim.add_or_update_obstacle(3, sphere(Eigen::Vector3d(-1.0, 1.0, 1.0), 0.1), 0.0, 0.0);
  int expired = 0;
  double expired_at = -1.0;
  while (sim.state().sim_time < 0.3) {
    const double now = sim.state().sim_time;
    if (now < 0.05) sim.add_or_update_obstacle(2, obstacle, 0.1, now);  // refreshed until 0.05 s
    const int count = sim.step(now).obstacles_expired;
    if (count > 0 && expired_at < 0.0) expired_at = now;
    expired += count;
  }
  assert_int_equal(expired, 1);
  ASSERT_NEAR(expired_at, 0.05 + 0.1, 2e-3);
  assert_int_equal(sim.state().num_obstacles, 1);
  sim.remove_all_obstacles();
  assert_int_equal(sim.state().num_obstacles, 0);
}

// A permanent obstacle moves as o + v t (the tip clearance is measured from there) and stays when
// the live ones are removed.
void permanent_obstacles_move_and_stay(void**) {
  ArmSimulator sim(iiwa_model(), default_parameters());
  Obstacle moving = sphere(Eigen::Vector3d(1.0, -1.0, 0.5), 0.1);
  moving.velocity = Eigen::Vector3d(0.0, 0.5, 0.0);
  sim.add_permanent_obstacle(moving);
  sim.add_or_update_obstacle(4, sphere(Eigen::Vector3d(-5.0, 5.0, 5.0), 0.1), 0.0, 0.0);
  idle(sim, 100);
  dmpfield::ChainData data(iiwa_model().chain);
  dmpfield::forward_kinematics(iiwa_model().chain, data, sim.state().q);
  const Eigen::Vector3d p_tip =
      dmpfield::frame_pose(data, iiwa_model().chain.tip_frame()).translation();
  const Eigen::Vector3d o = moving.position + sim.state().sim_time * Eigen::Vector3d(0, 0.5, 0);
  ASSERT_NEAR(sim.state().tip_clearance, (p_tip - o).norm() - 0.1, 1e-9);
  assert_int_equal(sim.state().num_obstacles, 2);
  sim.remove_all_obstacles();
  assert_int_equal(sim.state().num_obstacles, 1);
  assert_false(sim.remove_obstacle(-1));
  idle(sim, 1);
  assert_int_equal(sim.state().num_obstacles, 1);
}

// Bounds of one stress run: the largest |qd_j| / velocity limit and the largest distance (rad) by
// which a joint passed a position limit, over every step; false when a state was not finite.
struct Excursion {
  double speed_ratio = 0.0;
  double overshoot = 0.0;
  bool finite = true;
};

void track(const ArmSimulator& sim, Excursion& e) {
  const dmpfield::SerialChain& chain = iiwa_model().chain;
  const dmpfield::sim::SimState& state = sim.state();
  e.finite = e.finite && state.q.allFinite() && state.qd.allFinite() && state.tau.allFinite();
  for (int j = 0; j < 7; ++j) {
    const dmpfield::JointLimits& limits = chain.limits(j);
    e.speed_ratio = std::max(e.speed_ratio, std::abs(state.qd(j)) / limits.velocity);
    e.overshoot = std::max({e.overshoot, state.q(j) - limits.upper, limits.lower - state.q(j)});
  }
}

// Obstacles the overlap rule would refuse (permanent ones are not subject to it) deep inside every
// link and on the flange, spheres sweeping through the arm at the bounds' 5 m/s, and a box, a
// capsule and a plane (below), with the arm holding and with it driven at full speed: whatever
// touches the arm, no joint passes a position limit (1e-3 rad) or its speed limit (0.1 %), and
// the state stays finite.
void contacts_never_break_the_joint_limits(void**) {
  const dmpfield::sim::ArmModel& model = iiwa_model();
  dmpfield::ChainData data(model.chain);
  dmpfield::forward_kinematics(model.chain, data, start_q());
  std::vector<Obstacle> cases;
  const Eigen::Vector3d flange = dmpfield::frame_pose(data, model.chain.tip_frame()).translation();
  cases.push_back(sphere(flange, 0.05));
  for (int b = 1; b < static_cast<int>(model.bodies.size()); ++b) {
    const Eigen::Isometry3d X_WL = dmpfield::frame_pose(data, model.bodies[b].frame);
    cases.push_back(sphere(X_WL * model.bodies[b].p_LCm, 0.1));
  }
  const std::vector<Eigen::Vector3d> directions = {Eigen::Vector3d(1.0, 0.0, 0.0),
                                                   Eigen::Vector3d(0.0, 1.0, 0.0),
                                                   Eigen::Vector3d(0.0, 0.6, -0.8)};
  const std::vector<Eigen::Vector3d> targets = {flange, dmpfield::test::link4_origin()};
  for (const Eigen::Vector3d& direction : directions) {
    for (const Eigen::Vector3d& target : targets) {
      Obstacle moving = sphere(target - 0.5 * direction, 0.1);  // there at t = 0.1 s
      moving.velocity = 5.0 * direction;
      cases.push_back(moving);
    }
  }
  // Shapes (issue 18): a box deep in link 4, a capsule sweeping across the flange at 5 m/s, a
  // plane rising through the arm from below the base at 1 m/s (the base may touch it).
  Obstacle deep_box = sphere(dmpfield::test::link4_origin(), 0.0);
  deep_box.shape = dmpfield::ShapeKind::kBox;
  deep_box.half_extents = Eigen::Vector3d(0.1, 0.05, 0.15);
  cases.push_back(deep_box);
  Obstacle sweeping = sphere(flange - Eigen::Vector3d(0.0, 0.5, 0.0), 0.03);
  sweeping.shape = dmpfield::ShapeKind::kCapsule;
  sweeping.half_length = 0.3;
  sweeping.velocity = Eigen::Vector3d(0.0, 5.0, 0.0);
  cases.push_back(sweeping);
  Obstacle rising = sphere(Eigen::Vector3d(0.0, 0.0, 0.1), 0.0);
  rising.shape = dmpfield::ShapeKind::kPlane;
  rising.normal = Eigen::Vector3d(0.0, 0.0, 1.0);
  rising.velocity = Eigen::Vector3d(0.0, 0.0, 1.0);
  cases.push_back(rising);
  Excursion all;
  for (const Obstacle& obstacle : cases) {
    for (const bool commanded : {false, true}) {
      ArmSimulator sim(model, default_parameters());
      sim.add_permanent_obstacle(obstacle);
      Eigen::VectorXd v = Eigen::VectorXd::Zero(7);
      if (commanded) v = model.chain.velocity_limits();  // full speed towards the upper limits
      Excursion e;
      for (int i = 0; i < 1500; ++i) {
        if (commanded) sim.command_velocities(v.data(), i, sim.state().sim_time);
        sim.step(sim.state().sim_time);
        track(sim, e);
      }
      assert_true(sim.state().contacts_total > 0);
      assert_true(sim.state().fault[0] == '\0');
      all.speed_ratio = std::max(all.speed_ratio, e.speed_ratio);
      all.overshoot = std::max(all.overshoot, e.overshoot);
      all.finite = all.finite && e.finite;
    }
  }
  std::printf(
      "contact stress: %zu obstacles x 2 runs: max |qd| / limit %.4f, max limit overshoot "
      "%.3g rad\n",
      cases.size(), all.speed_ratio, all.overshoot);
  assert_true(all.finite);
  ASSERT_BELOW(all.speed_ratio, 1.001);
  ASSERT_BELOW(all.overshoot, 1e-3);
}

// An input that made ODE fail (a sphere of radius 1e308: "assertion !bSafeNormalize4Fault" in
// dWorldStep) is refused at the simulator's own bounds, permanent or live; the arm steps on.
void obstacle_beyond_the_bounds_is_refused(void**) {
  ArmSimulator sim(iiwa_model(), default_parameters());
  bool thrown = false;
  try {
    sim.add_permanent_obstacle(sphere(dmpfield::test::link4_origin(), 1e308));
  } catch (const std::invalid_argument& e) {
    thrown = std::strstr(e.what(), "radius = 1e+308 m, expected <= 100 m") != nullptr;
    std::printf("refused: %s\n", e.what());
  }
  assert_true(thrown);
  Obstacle far = sphere(Eigen::Vector3d(2e4, 0.0, 0.0), 0.1);
  assert_true(sim.add_or_update_obstacle(1, far, 0.0, 0.0) == ObstacleUpdate::kInvalid);
  Obstacle fast = sphere(Eigen::Vector3d(1.0, 1.0, 1.0), 0.1);
  fast.velocity = Eigen::Vector3d(2e3, 0.0, 0.0);
  assert_true(sim.add_or_update_obstacle(2, fast, 0.0, 0.0) == ObstacleUpdate::kInvalid);
  assert_int_equal(sim.state().num_obstacles, 0);
  for (int i = 0; i < 100; ++i) assert_false(sim.step(sim.state().sim_time).fault);
  assert_true(sim.state().fault[0] == '\0');
  ASSERT_BELOW((sim.state().q - start_q()).norm(), 1e-3);
}

// If ODE fails anyway (here its debug handler called as dWorldStep's assertions call it), the
// process ends at once with the fault line and kOdeFailureExitCode, without unwinding through
// ODE (a forked child, whose stderr is read here).
void ode_failure_ends_the_process(void**) {
  int err[2];
  assert_int_equal(pipe(err), 0);
  std::fflush(nullptr);
  const pid_t child = fork();
  assert_true(child >= 0);
  if (child == 0) {
    dup2(err[1], 2);
    close(err[0]);
    ArmSimulator sim(iiwa_model(), default_parameters());
    sim.step(0.0);
    dDebug(3, "forced by the test at step %d", 1);
    _exit(0);  // not reached
  }
  close(err[1]);
  std::string text;
  char buffer[512];
  for (ssize_t n; (n = read(err[0], buffer, sizeof(buffer))) > 0;) text.append(buffer, n);
  close(err[0]);
  int status = 0;
  assert_int_equal(waitpid(child, &status, 0), child);
  std::printf("child: %s", text.c_str());
  assert_true(WIFEXITED(status));
  assert_int_equal(WEXITSTATUS(status), ArmSimulator::kOdeFailureExitCode);
  assert_non_null(std::strstr(
      text.c_str(),
      "iiwa-sim: fatal: ODE internal error 3: forced by the test at step 1; the simulator exits"));
}

// Obstacles of every shape (issue 18).

using dmpfield::Shape;
using dmpfield::ShapeKind;

// Body b's (first) collision cylinder at start_q, world frame: centre, unit axis, half-length and
// radius (m).
struct LinkCylinder {
  Eigen::Vector3d centre;
  Eigen::Vector3d axis;
  double half_length = 0.0;
  double radius = 0.0;
};

LinkCylinder link_cylinder(int b) {
  const dmpfield::sim::ArmModel& model = iiwa_model();
  dmpfield::ChainData data(model.chain);
  dmpfield::forward_kinematics(model.chain, data, start_q());
  const dmpfield::sim::CollisionShape& shape = model.bodies[b].shapes.at(0);
  assert_true(shape.type == dmpfield::sim::ShapeType::kCylinder);
  const Eigen::Isometry3d X_WS = dmpfield::frame_pose(data, model.bodies[b].frame) * shape.X_LS;
  return {X_WS.translation(), X_WS.linear().col(2), 0.5 * shape.length, shape.radius};
}

// A rotation whose z axis is the unit vector u.
Eigen::Matrix3d frame_with_z(const Eigen::Vector3d& u) {
  Eigen::Matrix3d R;
  R.col(0) = u.unitOrthogonal();
  R.col(1) = u.cross(R.col(0));
  R.col(2) = u;
  return R;
}

Obstacle box(const Eigen::Vector3d& centre, const Eigen::Matrix3d& R, const Eigen::Vector3d& h) {
  Obstacle o = sphere(centre, 0.0);
  o.shape = ShapeKind::kBox;
  o.rotation = R;
  o.half_extents = h;
  return o;
}

Obstacle capsule(const Eigen::Vector3d& centre, const Eigen::Matrix3d& R, double half_length,
                 double radius) {
  Obstacle o = sphere(centre, radius);
  o.shape = ShapeKind::kCapsule;
  o.rotation = R;
  o.half_length = half_length;
  return o;
}

Obstacle plane(const Eigen::Vector3d& point, const Eigen::Vector3d& normal) {
  Obstacle o = sphere(point, 0.0);
  o.shape = ShapeKind::kPlane;
  o.normal = normal;
  return o;
}

// The contact links (SimState::contact_links) after 5 steps with `obstacle` held permanently,
// the contacts sensed only (the arm stays at start_q).
std::int32_t links_touched(const Obstacle& obstacle) {
  dmpfield::sim::SimParameters parameters = default_parameters();
  parameters.collision_response = false;
  ArmSimulator sim(iiwa_model(), parameters);
  sim.add_permanent_obstacle(obstacle);
  idle(sim, 5);
  assert_true(sim.state().fault[0] == '\0');
  assert_true((sim.state().num_contacts > 0) == (sim.state().contact_links != 0));
  return sim.state().contact_links;
}

// Where a stick from link b's cylinder's axis out across its surface to `reach` (along u,
// perpendicular to the axis) stays farthest from the other links' capsules (SerialChain::capsules,
// which hold their cylinders): the stick's start on the axis, u, and that clearance (m).
struct Stick {
  Eigen::Vector3d start;
  Eigen::Vector3d u;
  double clearance = -INFINITY;
};

Stick free_stick(int b, double reach) {
  const dmpfield::sim::ArmModel& model = iiwa_model();
  dmpfield::ChainData data(model.chain);
  dmpfield::forward_kinematics(model.chain, data, start_q());
  const LinkCylinder link = link_cylinder(b);
  const Eigen::Vector3d p1 = link.axis.unitOrthogonal();
  const Eigen::Vector3d p2 = link.axis.cross(p1);
  Stick best;
  for (const double along : {0.0, -0.4, 0.4, -0.7, 0.7}) {
    const Eigen::Vector3d start = link.centre + along * link.half_length * link.axis;
    for (int k = 0; k < 72; ++k) {
      const double angle = k * 3.14159265358979323846 / 36.0;
      const Eigen::Vector3d u = std::cos(angle) * p1 + std::sin(angle) * p2;
      Shape stick;
      stick.kind = ShapeKind::kCapsule;
      stick.centre = start + 0.5 * reach * u;
      stick.rotation = frame_with_z(u);
      stick.half_length = 0.5 * reach;
      stick.radius = 0.01;
      double clearance = INFINITY;
      for (const dmpfield::LinkCapsule& c : model.chain.capsules()) {
        if (c.frame == model.bodies[b].frame) continue;
        const Eigen::Isometry3d& X_WL = dmpfield::frame_pose(data, c.frame);
        clearance = std::min(
            clearance,
            dmpfield::capsule_shape_contact(X_WL * c.a, X_WL * c.b, c.radius, stick).distance);
      }
      if (clearance > best.clearance) best = {start, u, clearance};
    }
  }
  return best;
}

// A thin box and a thin capsule from the axis of each link 1-7's cylinder out across its surface
// (where they stay farthest from the other links), and a plane cutting off the extreme link along
// a direction touch that link and no other (where the stick clears the other links'
// capsules: all links but the short links 6 and 7); the same shapes away from the arm touch
// nothing.
void shapes_across_a_link_touch_that_link_only(void**) {
  const int bodies = static_cast<int>(iiwa_model().bodies.size());
  int alone = 0;  // links touched alone
  for (int b = 1; b < bodies; ++b) {
    const LinkCylinder link = link_cylinder(b);
    const double reach = link.radius + 0.03;  // 3 cm out of the cylinder
    const Stick stick = free_stick(b, reach);
    const double clearance = stick.clearance;
    const Eigen::Matrix3d R = frame_with_z(stick.u);
    const Eigen::Vector3d centre = stick.start + 0.5 * reach * stick.u;
    const std::int32_t by_box =
        links_touched(box(centre, R, Eigen::Vector3d(0.01, 0.01, 0.5 * reach)));
    const std::int32_t by_capsule = links_touched(capsule(centre, R, 0.5 * reach, 0.01));
    std::printf("link %d: %.3f m from the others' capsules; box touches 0x%x, capsule 0x%x\n", b,
                clearance, by_box, by_capsule);
    if (clearance > 0.0) {
      assert_int_equal(by_box, 1 << b);
      assert_int_equal(by_capsule, 1 << b);
      ++alone;
    } else {  // a link no stick reaches apart from its neighbours: touched, at least
      assert_true((by_box & (1 << b)) != 0);
      assert_true((by_capsule & (1 << b)) != 0);
    }
  }
  // All but links 6 and 7 (8.1 and 4.5 cm long, within their neighbours' capsules).
  assert_true(alone >= 5);
  // The plane that cuts off the extreme link along some direction d (of the 26 of the cube's
  // faces, edges and corners: the one whose farthest link leads the next by most; a cylinder's
  // farthest point along d is c . d + h |a . d| + r sqrt(1 - (a . d)^2)): the solid beyond
  // d . x = that link's extreme less half the lead (at most 5 mm), outward normal -d.
  int cut_link = 0;
  double cut = 0.0;
  double best_lead = -INFINITY;
  Eigen::Vector3d cut_direction = Eigen::Vector3d::UnitZ();
  for (int i = 0; i < 27; ++i) {
    const Eigen::Vector3d d0(i % 3 - 1.0, (i / 3) % 3 - 1.0, i / 9 - 1.0);
    if (d0.norm() == 0.0) continue;
    const Eigen::Vector3d d = d0.normalized();
    int first = 0;
    double extreme = -INFINITY;
    double second = -INFINITY;
    for (int b = 1; b < bodies; ++b) {
      const LinkCylinder link = link_cylinder(b);
      const double ad = link.axis.dot(d);
      const double far = link.centre.dot(d) + link.half_length * std::abs(ad) +
                         link.radius * std::sqrt(std::max(0.0, 1.0 - ad * ad));
      if (far > extreme) {
        second = extreme;
        extreme = far;
        first = b;
      } else {
        second = std::max(second, far);
      }
    }
    // The base's cylinder (from z = 0 to 0.1575 m, r = 0.08 m) must stay out of the solid too.
    const double base = std::max(0.0, 0.1575 * d.z()) + 0.08 * std::hypot(d.x(), d.y());
    second = std::max(second, base);
    if (extreme - second > best_lead) {
      best_lead = extreme - second;
      cut_link = first;
      cut_direction = d;
      cut = extreme - std::min(0.5 * best_lead, 5e-3);
    }
  }
  std::printf("plane: cuts link %d along (%.2f, %.2f, %.2f), lead %.3f m\n", cut_link,
              cut_direction.x(), cut_direction.y(), cut_direction.z(), best_lead);
  ASSERT_BELOW(2e-3, best_lead);
  assert_int_equal(links_touched(plane(cut * cut_direction, -cut_direction)), 1 << cut_link);
  // Away from the arm.
  const Eigen::Matrix3d tilted =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 1.0, 0.0).normalized()).toRotationMatrix();
  assert_int_equal(
      links_touched(box(Eigen::Vector3d(1.0, 1.0, 1.0), tilted, Eigen::Vector3d(0.2, 0.1, 0.3))),
      0);
  assert_int_equal(links_touched(capsule(Eigen::Vector3d(-1.0, 1.0, 0.5), tilted, 0.3, 0.1)), 0);
  assert_int_equal(links_touched(plane((cut + best_lead + 0.05) * cut_direction, -cut_direction)),
                   0);
  assert_int_equal(links_touched(plane(Eigen::Vector3d(0.0, 0.0, -0.5), Eigen::Vector3d::UnitZ())),
                   0);
}

// The table under the arm, a fixture: the plane z = 0 under the base, and raised through the base
// (z = 0.05 m, the base's cylinder reaches 0.1575 m), gives no contact in the home pose: the base
// stands on it. A sphere there does touch the base (moving_obstacle_arrives_on_time), and a
// fixture box through link 4 counts like an obstacle.
void the_table_under_the_arm_touches_nothing(void**) {
  for (const double height : {0.0, 0.05}) {
    dmpfield::sim::SimParameters parameters = default_parameters();
    Shape table;
    table.kind = ShapeKind::kPlane;
    table.centre = Eigen::Vector3d(0.0, 0.0, height);
    table.normal = Eigen::Vector3d::UnitZ();
    parameters.fixtures = {table};
    ArmSimulator sim(iiwa_model(), parameters);
    idle(sim, 200);
    assert_int_equal(sim.state().contacts_total, 0);
    assert_int_equal(sim.state().num_obstacles, 0);  // a fixture is not an obstacle
    assert_true(sim.state().arm_clearance == INFINITY);
    ASSERT_BELOW((sim.state().q - start_q()).norm(), 1e-3);
    assert_int_equal(dGeomGetClass(sim.fixture_geom(0)), dPlaneClass);
  }
  dmpfield::sim::SimParameters parameters = default_parameters();
  parameters.collision_response = false;
  const LinkCylinder link = link_cylinder(4);
  Shape through;
  through.kind = ShapeKind::kBox;
  through.centre = link.centre;
  through.rotation = frame_with_z(link.axis.unitOrthogonal());
  through.half_extents = Eigen::Vector3d(0.01, 0.01, link.radius + 0.03);
  parameters.fixtures = {through};
  ArmSimulator sim(iiwa_model(), parameters);
  idle(sim, 10);
  assert_int_equal(sim.state().contact_links, 1 << 4);
  assert_true(sim.state().contacts_total >= 10);
}

// A box and a plane moving at constant velocity: after 1 s ODE's geoms are at start + v (the box
// with its rotation and the size of half_extents + radius, the plane's d = n . (point + v) +
// radius); a box resized is resized; a box's id updated to a sphere, then to a capsule, replaces
// the slot's geom.
void moving_shapes_move_and_change(void**) {
  ArmSimulator sim(iiwa_model(), default_parameters());
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.0, 1.0, 1.0).normalized()).toRotationMatrix();
  Obstacle moving = box(Eigen::Vector3d(1.0, 1.0, 1.0), R, Eigen::Vector3d(0.1, 0.2, 0.05));
  moving.radius = 0.02;
  moving.velocity = Eigen::Vector3d(0.2, -0.1, 0.05);
  assert_true(sim.add_or_update_obstacle(5, moving, 0.0, 0.0) == ObstacleUpdate::kAdded);
  Obstacle wall = plane(Eigen::Vector3d(-1.5, 0.0, 0.0), Eigen::Vector3d(1.0, 0.0, 0.0));
  wall.velocity = Eigen::Vector3d(0.3, 0.5, 0.0);
  wall.radius = 0.1;
  assert_true(sim.add_or_update_obstacle(6, wall, 0.0, 0.0) == ObstacleUpdate::kAdded);
  while (sim.state().sim_time < 1.0 + 1e-9) sim.step(sim.state().sim_time);
  // The last step placed them at now = 1 s.
  const double t = sim.state().sim_time - sim.dt();
  ASSERT_NEAR(t, 1.0, 1e-9);
  const dGeomID geom = sim.obstacle_geom(0);
  assert_non_null(geom);
  assert_int_equal(dGeomGetClass(geom), dConvexClass);  // a box (ode_support.hpp)
  const Eigen::Vector3d expected = moving.position + t * moving.velocity;
  ASSERT_BELOW((dmpfield::sim::to_eigen(dGeomGetPosition(geom)) - expected).norm(), 1e-12);
  const dReal* r = dGeomGetRotation(geom);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) ASSERT_NEAR(r[i * 4 + j], R(i, j), 1e-12);
  }
  // Its size: the bounding box of the box of half-extents + radius, |R| (0.12, 0.22, 0.07).
  const auto expect_bounds = [](dGeomID g, const Eigen::Vector3d& centre,
                                const Eigen::Vector3d& half) {
    dReal aabb[6];
    dGeomGetAABB(g, aabb);
    for (int k = 0; k < 3; ++k) {
      ASSERT_NEAR(aabb[2 * k], centre[k] - half[k], 1e-9);
      ASSERT_NEAR(aabb[2 * k + 1], centre[k] + half[k], 1e-9);
    }
  };
  expect_bounds(geom, expected, R.cwiseAbs() * Eigen::Vector3d(0.12, 0.22, 0.07));
  const dGeomID wall_geom = sim.obstacle_geom(1);
  assert_int_equal(dGeomGetClass(wall_geom), dPlaneClass);
  dVector4 params;
  dGeomPlaneGetParams(wall_geom, params);
  ASSERT_NEAR(params[0], 1.0, 1e-12);
  ASSERT_NEAR(params[3], -1.5 + 0.3 * t + 0.1, 1e-12);
  assert_int_equal(sim.state().contacts_total, 0);
  // Resized in place: the new half-extents.
  moving.half_extents = Eigen::Vector3d(0.3, 0.05, 0.1);
  moving.radius = 0.0;
  moving.velocity.setZero();
  assert_true(sim.add_or_update_obstacle(5, moving, 0.0, t) == ObstacleUpdate::kUpdated);
  idle(sim, 1);
  assert_true(sim.obstacle_geom(0) == geom);
  expect_bounds(geom, moving.position, R.cwiseAbs() * Eigen::Vector3d(0.3, 0.05, 0.1));
  // id 5 becomes a sphere, then a capsule, in the same slot: one geom enabled at a time.
  const Obstacle ball = sphere(Eigen::Vector3d(-1.0, -1.0, 1.0), 0.1);
  assert_true(sim.add_or_update_obstacle(5, ball, 0.0, t) == ObstacleUpdate::kUpdated);
  idle(sim, 1);
  const dGeomID ball_geom = sim.obstacle_geom(0);
  assert_int_equal(dGeomGetClass(ball_geom), dSphereClass);
  ASSERT_NEAR(dGeomSphereGetRadius(ball_geom), 0.1, 1e-12);
  assert_int_equal(dGeomIsEnabled(geom), 0);
  const Obstacle rod = capsule(Eigen::Vector3d(-1.0, -1.0, 1.0), R, 0.25, 0.05);
  assert_true(sim.add_or_update_obstacle(5, rod, 0.0, t) == ObstacleUpdate::kUpdated);
  idle(sim, 1);
  const dGeomID rod_geom = sim.obstacle_geom(0);
  assert_int_equal(dGeomGetClass(rod_geom), dCapsuleClass);
  dReal radius = 0.0;
  dReal length = 0.0;
  dGeomCapsuleGetParams(rod_geom, &radius, &length);
  ASSERT_NEAR(radius, 0.05, 1e-12);
  ASSERT_NEAR(length, 0.5, 1e-12);
  // Its axis is the obstacle's local z: the bounding box of the segment +- 0.25 R z, dilated.
  expect_bounds(rod_geom, rod.position.head<3>(),
                (0.25 * R.col(2).cwiseAbs().array() + 0.05).matrix());
  assert_int_equal(dGeomIsEnabled(ball_geom), 0);
  assert_true(sim.remove_obstacle(5));
  idle(sim, 1);
  assert_null(sim.obstacle_geom(0));
  assert_int_equal(dGeomIsEnabled(rod_geom), 0);
}

// A box through link 4 is refused by the overlap rule (live), a box standing on the base's plane
// is not (the base may touch a non-sphere); the clearances measure the shapes.
void shapes_follow_the_overlap_rule_and_the_clearances(void**) {
  ArmSimulator sim(iiwa_model(), default_parameters());
  const LinkCylinder link = link_cylinder(4);
  const Eigen::Matrix3d R = frame_with_z(link.axis.unitOrthogonal());
  const ObstacleUpdate update = sim.add_or_update_obstacle(
      1, box(link.centre, R, Eigen::Vector3d(0.01, 0.01, 0.2)), 0.0, 0.0);
  assert_true(update == ObstacleUpdate::kOverlaps);
  assert_non_null(std::strstr(sim.refusal(update).c_str(), "iiwa_link_4"));
  // A floor slab 2 cm into the base's cylinder, but below link 1 (from z = 0.1575 m).
  const Obstacle slab = box(Eigen::Vector3d(0.0, 0.0, -0.08), Eigen::Matrix3d::Identity(),
                            Eigen::Vector3d(0.5, 0.5, 0.1));
  assert_true(sim.add_or_update_obstacle(2, slab, 0.0, 0.0) == ObstacleUpdate::kAdded);
  idle(sim, 10);
  assert_int_equal(sim.state().contacts_total, 0);
  // Its clearance: to the moving links' capsules only, positive; the tip's is its height less
  // 0.02 m.
  assert_true(sim.state().arm_clearance > 0.0);
  dmpfield::ChainData data(iiwa_model().chain);
  dmpfield::forward_kinematics(iiwa_model().chain, data, sim.state().q);
  const Eigen::Vector3d p_tip =
      dmpfield::frame_pose(data, iiwa_model().chain.tip_frame()).translation();
  ASSERT_NEAR(sim.state().tip_clearance, p_tip.z() - 0.02, 1e-9);
}

// Shapes beyond the simulator's bounds (a box's half-extent, a capsule's half-length of 1 km, a
// plane through a point 20 km away), and invalid ones (a plane's normal of length 2, a capsule of
// radius 0) are refused, permanent (std::invalid_argument) or live (kInvalid), and as fixtures by
// the constructor: no geom is ever given them, and the arm steps on.
void shapes_beyond_the_bounds_are_refused(void**) {
  ArmSimulator sim(iiwa_model(), default_parameters());
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d far(1.0, 1.0, 1.0);
  std::vector<std::pair<Obstacle, const char*>> cases = {
      {box(far, I, Eigen::Vector3d(0.1, 1e3, 0.1)),
       "half_extents = [0.1, 1000, 0.1] m, expected each <= 100 m"},
      {capsule(far, I, 1e3, 0.1), "half_length = 1000 m, expected <= 100 m"},
      {plane(Eigen::Vector3d(0.0, 0.0, -2e4), Eigen::Vector3d::UnitZ()),
       "the plane's point at 20000 m from the base, expected <= 10000 m"},
      {plane(Eigen::Vector3d(0.0, 0.0, -0.5), Eigen::Vector3d(0.0, 0.0, 2.0)), "plane"},
      {capsule(far, I, 0.1, 0.0), "capsule"},
  };
  int id = 1;
  for (const auto& [obstacle, expected] : cases) {
    bool thrown = false;
    try {
      sim.add_permanent_obstacle(obstacle);
    } catch (const std::invalid_argument& e) {
      std::printf("refused: %s\n", e.what());
      thrown = std::strstr(e.what(), expected) != nullptr;
    }
    assert_true(thrown);
    assert_true(sim.add_or_update_obstacle(id++, obstacle, 0.0, 0.0) == ObstacleUpdate::kInvalid);
    dmpfield::sim::SimParameters parameters = default_parameters();
    parameters.fixtures = {dmpfield::obstacle_shape(obstacle)};
    thrown = false;
    try {
      ArmSimulator with_fixture(iiwa_model(), parameters);
    } catch (const std::invalid_argument& e) {
      thrown = std::strstr(e.what(), "fixtures[0]") != nullptr;
    }
    assert_true(thrown);
  }
  assert_int_equal(sim.state().num_obstacles, 0);
  for (int i = 0; i < 100; ++i) assert_false(sim.step(sim.state().sim_time).fault);
  for (int slot = 0; slot < dmpfield::ObstacleSet::kCapacity; ++slot) {
    assert_null(sim.obstacle_geom(slot));
  }
  ASSERT_BELOW((sim.state().q - start_q()).norm(), 1e-3);
}

}  // namespace

// clang-format off
DMPFIELD_TEST_CASES(
    sim_contact_cases,
    cmocka_unit_test(obstacle_inside_the_arm_is_refused),
    cmocka_unit_test(obstacle_on_the_arm_pushes_it),
    cmocka_unit_test(sensing_only_contacts_do_not_push),
    cmocka_unit_test(moving_obstacle_arrives_on_time),
    cmocka_unit_test(obstacle_lifetime_expires),
    cmocka_unit_test(permanent_obstacles_move_and_stay),
    cmocka_unit_test(contacts_never_break_the_joint_limits),
    cmocka_unit_test(obstacle_beyond_the_bounds_is_refused),
    cmocka_unit_test(ode_failure_ends_the_process),
    cmocka_unit_test(shapes_across_a_link_touch_that_link_only),
    cmocka_unit_test(the_table_under_the_arm_touches_nothing),
    cmocka_unit_test(moving_shapes_move_and_change),
    cmocka_unit_test(shapes_follow_the_overlap_rule_and_the_clearances),
    cmocka_unit_test(shapes_beyond_the_bounds_are_refused))
// clang-format on
