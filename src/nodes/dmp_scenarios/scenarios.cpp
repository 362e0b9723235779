// SPDX-License-Identifier: BSD-3-Clause
#include "dmp_scenarios/scenarios.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <Eigen/SVD>

#include "dmpfield/config/planner_config.hpp"
#include "dmpfield/coupling/progress.hpp"
#include "dmpfield/demo/generators.hpp"
#include "dmpfield/dmp/discrete_dmp.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/kinematics/inverse_kinematics.hpp"
#include "dmpfield/kinematics/jacobian.hpp"
#include "dmpfield/kinematics/link_capsule.hpp"

namespace dmpfield::scenarios {
namespace {

constexpr double kPi = 3.14159265358979323846;
// The offline families: a min_accel demonstration (at rest at both ends) of T = 1 s sampled at
// 1 ms, rolled out for 2 tau in steps of 1 ms.
constexpr double kDuration = 1.0;
constexpr double kDt = 1e-3;
constexpr int kTraceEvery = 10;

// splitmix64: the one generator, the same numbers on every platform (std:: distributions are not).
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53;
  }
  int integer(int lo, int hi) {  // in [lo, hi]
    return lo + static_cast<int>(next() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  Eigen::Vector3d direction() {  // uniform on the unit sphere
    const double z = uniform(-1.0, 1.0);
    const double phi = uniform(0.0, 2.0 * kPi);
    const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
    return {s * std::cos(phi), s * std::sin(phi), z};
  }

 private:
  std::uint64_t state_;
};

std::uint64_t mix(std::uint64_t h, double value) {
  std::uint64_t bits = 0;
  static_assert(sizeof(bits) == sizeof(value));
  std::memcpy(&bits, &value, sizeof(bits));
  h ^= bits + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
  return h;
}

Obstacle sphere(const Eigen::VectorXd& centre, double radius) {
  Obstacle o;
  o.position = centre;
  o.velocity = FieldVector::Zero(centre.size());
  o.radius = radius;
  return o;
}

struct Scenario {
  std::vector<Obstacle> obstacles;  // geometry only: the method and its gains are set per run
};

// One offline family's motion: the demonstration and the DMP learned from it.
struct Motion {
  Eigen::VectorXd start, goal;
  Trajectory demo;
  std::unique_ptr<DiscreteDmp> dmp;
  double demo_length = 0.0;
};

Motion make_motion(const Eigen::VectorXd& start, const Eigen::VectorXd& goal) {
  Motion m;
  m.start = start;
  m.goal = goal;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(start.size());
  m.demo = min_accel_trajectory(start, goal, zero, zero, kDuration, kDt);
  DmpParameters p;  // the library's defaults, with the gate after tau (see to_table)
  p.forcing_gate = ForcingGate::kAfterTau;
  m.dmp = std::make_unique<DiscreteDmp>(p, m.demo);
  for (int j = 1; j < m.demo.size(); ++j) {
    m.demo_length += (m.demo.y.row(j) - m.demo.y.row(j - 1)).norm();
  }
  return m;
}

// The demonstration's position at fraction u of its time (the cubic 3u^2 - 2u^3 of the path).
Eigen::VectorXd along(const Motion& m, double u) {
  const double s = 3.0 * u * u - 2.0 * u * u * u;
  return m.start + s * (m.goal - m.start);
}

// Scenarios of the offline families. The path runs along +x from start to goal.
Scenario generate(Family family, const Motion& m, Random& r, long long index) {
  Scenario s;
  const int d = static_cast<int>(m.start.size());
  const double length = (m.goal - m.start).norm();
  const Eigen::VectorXd axis = (m.goal - m.start) / length;
  auto lateral = [&](double lo, double hi) {  // a point near the path
    Eigen::VectorXd c = m.start + r.uniform(0.15, 0.85) * length * axis;
    for (int k = 1; k < d; ++k) c[k] += r.uniform(lo, hi);
    return c;
  };
  switch (family) {
    case Family::kOne:
      if (index == 0) {  // the exact head-on case of issue 17: r 0.3 at the middle of the path
        s.obstacles.push_back(sphere(0.5 * (m.start + m.goal), 0.3));
      } else {
        const double radius = r.uniform(0.1, 0.5);
        s.obstacles.push_back(sphere(lateral(-radius, radius), radius));
      }
      break;
    case Family::kMulti: {
      const int n = r.integer(2, 5);
      for (int i = 0; i < n; ++i) {
        const double radius = r.uniform(0.1, 0.4);
        s.obstacles.push_back(sphere(lateral(-0.8, 0.8), radius));
      }
      break;
    }
    case Family::k3d: {
      const int n = r.integer(1, 5);
      for (int i = 0; i < n; ++i) {
        const double radius = r.uniform(0.1, 0.5);
        s.obstacles.push_back(sphere(lateral(-0.6, 0.6), radius));
      }
      break;
    }
    case Family::kMoving: {
      // Crosses the path at the demonstration's position at time u T, when the motion is there,
      // at 0.1..1 times the mean speed |g - y0| / T, within 30 degrees of perpendicular.
      const int n = r.integer(1, 3);
      const double mean_speed = length / kDuration;
      for (int i = 0; i < n; ++i) {
        const double u = r.uniform(0.25, 0.75);
        const double radius = r.uniform(0.1, 0.4);
        const double speed = r.uniform(0.1, 1.0) * mean_speed;
        const double angle =
            (r.uniform(0.0, 1.0) < 0.5 ? 0.5 : -0.5) * kPi + r.uniform(-kPi / 6.0, kPi / 6.0);
        Eigen::VectorXd v = Eigen::VectorXd::Zero(d);
        v[0] = speed * std::cos(angle);
        v[1] = speed * std::sin(angle);
        Obstacle o = sphere(along(m, u) - u * kDuration * v, radius);
        o.velocity = v;
        s.obstacles.push_back(o);
      }
      break;
    }
    case Family::kTrap: {
      // A U of overlapping spheres opening toward the start: the bottom, a half circle of radius
      // w around c on the far side, and two arms of depth a toward the start.
      const double w = r.uniform(0.5, 0.9);
      const double radius = r.uniform(0.15, 0.25);
      const double arm = r.uniform(0.0, 0.8);
      Eigen::VectorXd c = m.start + r.uniform(0.45, 0.6) * length * axis;
      c[1] += r.uniform(-0.2, 0.2);
      const double spacing = 1.5 * radius;  // < 2 r: no gap between neighbours
      const int bottom = static_cast<int>(std::ceil(kPi * w / spacing));
      for (int i = 0; i <= bottom; ++i) {
        const double phi = -0.5 * kPi + kPi * i / bottom;
        Eigen::VectorXd p = c;
        p[0] += w * std::cos(phi);
        p[1] += w * std::sin(phi);
        s.obstacles.push_back(sphere(p, radius));
      }
      const int arms = static_cast<int>(std::ceil(arm / spacing));
      for (int i = 1; i <= arms; ++i) {
        for (double side : {-1.0, 1.0}) {
          Eigen::VectorXd p = c;
          p[0] -= arm * i / arms;
          p[1] += side * w;
          s.obstacles.push_back(sphere(p, radius));
        }
      }
      break;
    }
    case Family::kIiwa:
      break;
  }
  return s;
}

// The obstacles' surface distance to x over t in [0, horizon] (moving obstacles: the closest
// point of their straight path).
double worst_distance(const std::vector<Obstacle>& obstacles, const Eigen::VectorXd& x,
                      double horizon) {
  double best = kNoObstacle;
  for (const Obstacle& o : obstacles) {
    const Eigen::VectorXd p = o.position;
    const Eigen::VectorXd v = o.velocity;
    double t = 0.0;
    if (v.squaredNorm() > 0.0) t = std::clamp((x - p).dot(v) / v.squaredNorm(), 0.0, horizon);
    best = std::min(best, (x - (p + t * v)).norm() - o.radius);
  }
  return best;
}

// The method's obstacles: the scenario's geometry with the library's default gains for `method`,
// modulation_tau the DMP's tau, and the swept parameter.
std::vector<Obstacle> with_method(const std::vector<Obstacle>& geometry, FieldType method,
                                  double tau, const Options& options, double sweep_value) {
  std::vector<Obstacle> obstacles;
  for (const Obstacle& g : geometry) {
    Obstacle o;
    o.position = g.position;
    o.velocity = g.velocity;
    o.radius = g.radius;
    o.field = method;
    o.modulation_tau = tau;
    if (!options.sweep_key.empty()) set_parameter(o, options.sweep_key, sweep_value);
    obstacles.push_back(o);
  }
  return obstacles;
}

struct Outcome1 {
  Outcome outcome = Outcome::kTimeout;
  bool error = false;
  bool goal_blocked = false;
  double min_clearance = kNoObstacle;
  double path_ratio = 0.0;
  double max_acceleration = 0.0;
};

ProgressSettings progress_for(double distance, double tau) {
  ProgressSettings p;  // dmp-rollout's defaults relative to the motion
  p.stall_speed = 0.02 * distance / tau;
  p.stall_time = 0.1 * tau;
  p.goal_tolerance = 0.01 * distance;
  return p;
}

Outcome1 roll_out(const Motion& m, std::vector<Obstacle> obstacles, std::vector<double>* trace) {
  Outcome1 result;
  DiscreteDmpRollout rollout(*m.dmp);
  const double tau = rollout.tau();
  const long long steps = std::llround(2.0 * tau / kDt);
  const int count = static_cast<int>(obstacles.size());
  const int d = rollout.dimensions();
  ProgressMonitor monitor(progress_for((m.goal - m.start).norm(), tau), d);
  Eigen::VectorXd coupling = Eigen::VectorXd::Zero(d);
  Eigen::VectorXd previous = rollout.position();
  double length = 0.0;
  for (long long k = 0;; ++k) {
    const double t = static_cast<double>(k) * kDt;
    const Eigen::VectorXd& y = rollout.position();
    monitor.update(t, y, rollout.goal(), obstacles.data(), count);
    result.min_clearance =
        std::min(result.min_clearance, min_surface_distance(obstacles.data(), count, y));
    length += (y - previous).norm();
    previous = y;
    if (trace != nullptr && k % kTraceEvery == 0) {
      trace->push_back(y[0]);
      trace->push_back(y[1]);
    }
    if (k == steps) break;
    obstacle_coupling(obstacles.data(), count, y, rollout.velocity(), coupling, rollout.goal());
    if (rollout.step(kDt, coupling) != Status::kOk || !rollout.position().allFinite() ||
        !rollout.velocity().allFinite()) {
      result.error = true;
      break;
    }
    result.max_acceleration = std::max(result.max_acceleration, rollout.acceleration().norm());
    for (Obstacle& o : obstacles) o.advance(kDt);
  }
  const OutcomeReport report = monitor.report();
  result.outcome = report.outcome;
  result.goal_blocked = report.goal_blocked;
  result.path_ratio = length / m.demo_length;
  return result;
}

void add(Cell& cell, const Outcome1& r) {
  ++cell.runs;
  if (r.error) {
    ++cell.error;
  } else {
    switch (r.outcome) {
      case Outcome::kReached:
        ++cell.reached;
        break;
      case Outcome::kCollided:
        ++cell.collided;
        break;
      case Outcome::kStalled:
        ++cell.stalled;
        if (r.goal_blocked) ++cell.goal_blocked;
        break;
      case Outcome::kTimeout:
        ++cell.timeout;
        break;
    }
  }
  cell.min_clearance.push_back(r.min_clearance);
  cell.path_ratio.push_back(r.path_ratio);
  cell.max_acceleration.push_back(r.max_acceleration);
}

std::uint64_t fingerprint(std::uint64_t h, const std::vector<Obstacle>& obstacles) {
  for (const Obstacle& o : obstacles) {
    for (double v : o.position) h = mix(h, v);
    for (double v : o.velocity) h = mix(h, v);
    h = mix(h, o.radius);
  }
  return h;
}

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

FamilyResult run_offline(Family family, const Options& options, double sweep_value,
                         HeadOn* head_on) {
  const int d = family == Family::k3d ? 3 : 2;
  Eigen::VectorXd start = Eigen::VectorXd::Zero(d), goal = Eigen::VectorXd::Zero(d);
  start[0] = -3.0;
  goal[0] = 3.0;
  const Motion m = make_motion(start, goal);
  FamilyResult result;
  result.family = family;
  for (FieldType method : options.methods) {
    Cell cell;
    cell.method = method;
    result.cells.push_back(cell);
  }
  Random r(options.seed * 0x100000001B3ull + static_cast<std::uint64_t>(family) + 1);
  const double tau = kDuration;
  for (long long i = 0; i < options.count; ++i) {
    const Scenario s = generate(family, m, r, i);
    ++result.generated;
    if (worst_distance(s.obstacles, m.start, 0.0) < 0.0 ||
        worst_distance(s.obstacles, m.goal, 2.0 * tau) < 0.0) {
      ++result.excluded;
      ++result.excluded_by[static_cast<int>(Exclusion::kEndpointInside)];
      continue;
    }
    result.fingerprint = fingerprint(result.fingerprint, s.obstacles);
    const bool trace = head_on != nullptr && family == Family::kOne && i == 0;
    if (trace) {
      head_on->present = true;
      for (int j = 0; j < m.demo.size(); j += kTraceEvery) {
        head_on->demo.push_back(m.demo.y(j, 0));
        head_on->demo.push_back(m.demo.y(j, 1));
      }
      head_on->obstacle_x = s.obstacles[0].position[0];
      head_on->obstacle_y = s.obstacles[0].position[1];
      head_on->obstacle_radius = s.obstacles[0].radius;
    }
    for (std::size_t k = 0; k < options.methods.size(); ++k) {
      const FieldType method = options.methods[k];
      std::vector<double> path;
      const Clock::time_point t0 = Clock::now();
      const Outcome1 o = roll_out(m, with_method(s.obstacles, method, tau, options, sweep_value),
                                  trace ? &path : nullptr);
      result.cells[k].seconds += seconds_since(t0);
      add(result.cells[k], o);
      if (trace) {
        head_on->methods.push_back(method);
        head_on->paths.push_back(path);
        head_on->outcomes.push_back(o.error ? "error" : to_string(o.outcome));
      }
    }
  }
  return result;
}

// The iiwa family: the planner of iiwa_6dof.yaml in its kinematic closed loop (q += dq dt) at
// its rate, from the start configuration, arm avoidance as configured (on), for 2 tau of DMP
// time after the approach.
struct Iiwa {
  PlannerConfig config;
  PlannerDmp dmp;
  // The run without obstacles, every 10th tick of its DMP time [0, tau].
  std::vector<Eigen::VectorXd> q_path;
  std::vector<Eigen::Vector3d> flange_path;  // the same
  Eigen::VectorXd q_goal;                    // its configuration at 2 tau (at the goal)
  Eigen::Vector3d start, goal;
  double demo_length = 0.0;
  double tau = 0.0;
};

struct IiwaRun {
  Outcome1 result;
  std::vector<Eigen::VectorXd> q;
  std::vector<Eigen::Vector3d> flange;
  Eigen::VectorXd q_end;  // the configuration at the end
};

// --diagnose: the planner's state over the last 0.1 tau of a run (the stall detector's window).
struct IiwaTrace {
  PlannerState state = PlannerState::kWaiting;  // at the end
  bool planner_stalled = false;    // the planner's own stall check (the DMP's) fired at some tick
  double dmp_goal_distance = 0.0;  // m, |goal - p_d| at the end
  double flange_goal_distance = 0.0;  // m, |goal - p| at the end
  double flange_deviation = 0.0;      // m, |p_d - p| at the end
  double flange_clearance = 0.0;      // m, the flange's surface distance at the end
  double arm_clearance = 0.0;         // m, the links' at the end
  int closest_link = -1;              // its frame
  int arm_constraints = 0;            // active at the last tick
  long long window = 0, constrained = 0, limited = 0, scaled = 0;  // ticks in the window
  unsigned binding = 0;  // frames (bits) whose clearance was within 2 mm of d_s at the end
  std::string reason;    // the planner's reason (PlannerOutput::fault) at the end
  bool detour = false;   // following the arm's detour at the end
};

IiwaRun run_planner(const Iiwa& iiwa, const std::vector<Obstacle>& obstacles, bool record,
                    IiwaTrace* trace = nullptr) {
  IiwaRun run;
  Planner planner(iiwa.config.planner, iiwa.dmp, *iiwa.config.chain, obstacles);
  const SerialChain& chain = planner.chain();
  Eigen::VectorXd q = planner.start_configuration();
  Eigen::VectorXd dq = Eigen::VectorXd::Zero(chain.num_joints());
  const double distance = (iiwa.goal - iiwa.start).norm();
  ProgressMonitor monitor(progress_for(distance, iiwa.tau), 3);
  const double dt = planner.period();
  const long long max_ticks = std::llround((2.0 * iiwa.tau + 20.0) / dt);
  std::vector<Obstacle> held;
  double length = 0.0;
  bool started = false;
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  Eigen::Vector3d previous_velocity = Eigen::Vector3d::Zero();
  Outcome1& result = run.result;
  bool collided = false;
  const Eigen::Vector3d goal = iiwa.goal;
  for (long long k = 0; k < max_ticks; ++k) {
    const PlannerOutput& out = planner.tick(q, dq);
    planner.plan_detour_now();  // planner.arm_detour: between ticks, here and now
    if (out.state == PlannerState::kFault) {
      result.error = true;
      break;
    }
    result.min_clearance = std::min({result.min_clearance, out.min_clearance, out.arm_clearance});
    if (std::min(out.min_clearance, out.arm_clearance) < 0.0) collided = true;
    // The DMP's task goes on while the planner reports it stalled or its goal blocked.
    const bool running = out.state == PlannerState::kRunning || out.state == PlannerState::kDone ||
                         out.state == PlannerState::kStalled ||
                         out.state == PlannerState::kGoalBlocked;
    if (running) {
      const Eigen::Vector3d p = out.measured_position;
      const Eigen::Vector3d v = out.desired_velocity.head<3>();
      if (started) {
        length += (p - previous).norm();
        result.max_acceleration =
            std::max(result.max_acceleration, (v - previous_velocity).norm() / dt);
      }
      started = true;
      previous = p;
      previous_velocity = v;
      planner.obstacles().gather(planner.clock());
      monitor.update(out.time, p, goal, planner.obstacles().obstacles(),
                     planner.obstacles().gathered());
      if (record && k % kTraceEvery == 0 && out.time <= iiwa.tau) {
        run.q.push_back(q);
        run.flange.push_back(p);
      }
      if (trace != nullptr) {
        if (out.state == PlannerState::kStalled) trace->planner_stalled = true;
        if (out.time >= 1.9 * iiwa.tau) {
          ++trace->window;
          if (out.arm_constraints > 0) ++trace->constrained;
          if (out.limit_guarded) ++trace->limited;
          if (out.velocity_scaled) ++trace->scaled;
        }
        trace->state = out.state;
        if (trace->reason != out.fault) trace->reason = out.fault;
        trace->detour = out.detour;
        trace->dmp_goal_distance = (goal - out.desired_position).norm();
        trace->flange_goal_distance = (goal - p).norm();
        trace->flange_deviation = out.flange_deviation;
        trace->flange_clearance = out.min_clearance;
        trace->arm_clearance = out.arm_clearance;
        trace->closest_link = out.closest_link;
        trace->arm_constraints = out.arm_constraints;
        trace->binding = 0;
        const double d_s = iiwa.config.planner.arm_avoidance.safety_distance;
        for (int f = 0; f < out.link_clearance.size() && f < 32; ++f) {
          if (out.link_clearance[f] < d_s + 0.002) trace->binding |= 1u << f;
        }
      }
      if (out.time >= 2.0 * iiwa.tau) break;
    }
    dq = out.joint_velocity;
    q += dq * dt;
  }
  const OutcomeReport report = monitor.report();
  result.outcome = collided ? Outcome::kCollided : report.outcome;
  if (!collided && report.outcome == Outcome::kCollided) result.outcome = Outcome::kTimeout;
  result.goal_blocked = report.goal_blocked;
  result.path_ratio = iiwa.demo_length > 0.0 ? length / iiwa.demo_length : 0.0;
  run.q_end = q;
  return run;
}

Iiwa load_iiwa(const Options& options) {
  Iiwa iiwa;
  iiwa.config = load_planner_config(options.iiwa_config);
  iiwa.config.obstacles.clear();
  // The arm starts at the start configuration, at the DMP's start pose: the DMP runs at once
  // (planner.start measured), so that the approach, which the arm avoidance can hold off near a
  // link obstacle, is not part of the scenario.
  iiwa.config.planner.start = StartMode::kMeasured;
  if (options.detour >= 0) iiwa.config.planner.arm_detour.enabled = options.detour == 1;
  iiwa.dmp = learn_planner_dmp(iiwa.config);
  const Trajectory& demo = *iiwa.config.demo.position;
  iiwa.start = demo.y.row(0).transpose();
  iiwa.goal = demo.y.row(demo.size() - 1).transpose();
  for (int j = 1; j < demo.size(); ++j) {
    iiwa.demo_length += (demo.y.row(j) - demo.y.row(j - 1)).norm();
  }
  iiwa.tau = iiwa.dmp.time_scale * demo.duration();
  IiwaRun free = run_planner(iiwa, {}, true);
  iiwa.q_path = free.q;
  iiwa.flange_path = free.flange;
  iiwa.q_goal = free.q_end;
  if (iiwa.q_path.size() < 10) throw std::runtime_error("the iiwa run without obstacles failed");
  return iiwa;
}

Scenario generate_iiwa(const Iiwa& iiwa, Random& r) {
  Scenario s;
  const SerialChain& chain = *iiwa.config.chain;
  const int n = r.integer(1, 4);
  const int samples = static_cast<int>(iiwa.q_path.size());
  for (int i = 0; i < n; ++i) {
    const double radius = r.uniform(0.03, 0.08);
    const int at = static_cast<int>(r.uniform(0.15, 0.85) * samples);
    Eigen::Vector3d centre;
    if (r.uniform(0.0, 1.0) < 0.5) {
      // Near the flange's path: the centre 0..(r + 10 cm) from a point of it.
      centre = iiwa.flange_path[at] + r.uniform(0.0, radius + 0.1) * r.direction();
    } else {
      // Near a moving link: 1..10 cm from its capsule's surface, at a point along it.
      ChainData data(chain);
      forward_kinematics(chain, data, iiwa.q_path[at]);
      std::vector<const LinkCapsule*> moving;
      for (const LinkCapsule& c : chain.capsules()) {
        if (c.frame >= chain.joint_frame(0)) moving.push_back(&c);
      }
      const LinkCapsule& c = *moving[r.integer(0, static_cast<int>(moving.size()) - 1)];
      const Eigen::Isometry3d& X = frame_pose(data, c.frame);
      const Eigen::Vector3d a = X * c.a, b = X * c.b;
      const Eigen::Vector3d point = a + r.uniform(0.0, 1.0) * (b - a);
      Eigen::Vector3d dir = r.direction();
      const Eigen::Vector3d axis =
          (b - a).norm() > 1e-9 ? Eigen::Vector3d((b - a).normalized()) : Eigen::Vector3d::Zero();
      dir -= dir.dot(axis) * axis;
      if (dir.norm() < 1e-6) dir = axis.unitOrthogonal();
      dir.normalize();
      centre = point + (c.radius + radius + r.uniform(0.01, 0.1)) * dir;
    }
    s.obstacles.push_back(sphere(centre, radius));
  }
  return s;
}

double goal_self_motion_clearance(const Iiwa& iiwa, const std::vector<Obstacle>& spheres);

// Start or goal inside (the first reason that holds, or nothing for a kept scenario): the
// flange's start or goal, a link at the start configuration, a link at every configuration of the
// goal pose along the arm's self-motion (the goal pose held only with a link inside a sphere: the
// goal is inside an obstacle for the arm), or, for every configuration, a link within the arm
// avoidance's safety distance d_s (the goal inside an obstacle's surface plus the safety margin,
// issue 17's definition of a blocked goal: the velocity damper never lets a link cross d_s).
std::optional<Exclusion> iiwa_excluded(const Iiwa& iiwa, const Scenario& s) {
  if (worst_distance(s.obstacles, iiwa.start, 0.0) < 0.0 ||
      worst_distance(s.obstacles, iiwa.goal, 0.0) < 0.0) {
    return Exclusion::kEndpointInside;
  }
  const SerialChain& chain = *iiwa.config.chain;
  ChainData data(chain);
  forward_kinematics(chain, data, iiwa.config.planner.start_configuration);
  for (const LinkCapsule& c : chain.capsules()) {
    const Eigen::Isometry3d& X = frame_pose(data, c.frame);
    for (const Obstacle& o : s.obstacles) {
      // A solid other than a sphere may hold the links no joint moves (arm_overlap's rule).
      if (o.shape != ShapeKind::kSphere && c.frame < chain.joint_frame(0)) continue;
      if (capsule_shape_contact(X * c.a, X * c.b, c.radius, obstacle_shape(o)).distance < 0.0)
        return Exclusion::kStartCollides;
    }
  }
  const double clearance = goal_self_motion_clearance(iiwa, s.obstacles);
  if (clearance < 0.0) return Exclusion::kGoalPoseCollides;
  if (clearance < iiwa.config.planner.arm_avoidance.safety_distance) {
    return Exclusion::kGoalPoseInMargin;
  }
  return std::nullopt;
}

// --diagnose: the smallest surface distance of the moving links to the obstacles (any shape,
// capsule_shape_contact) at q (m), and the frame of that link.
double link_clearance_at(const SerialChain& chain, ChainData& data, const Eigen::VectorXd& q,
                         const std::vector<Obstacle>& spheres, int* frame = nullptr) {
  forward_kinematics(chain, data, q);
  double best = kNoObstacle;
  for (const LinkCapsule& c : chain.capsules()) {
    if (c.frame < chain.joint_frame(0)) continue;
    const Eigen::Isometry3d& X = frame_pose(data, c.frame);
    for (const Obstacle& o : spheres) {
      const double d =
          capsule_shape_contact(X * c.a, X * c.b, c.radius, obstacle_shape(o)).distance;
      if (d < best) {
        best = d;
        if (frame != nullptr) *frame = c.frame;
      }
    }
  }
  return best;
}

// The largest link clearance (m) over the self-motion of the goal pose: from the free
// run's goal configuration along the Jacobian's null space both ways (steps of 0.02 rad, the pose
// restored by inverse kinematics after each), until a joint limit or 2 pi of joint-space arc.
// Below the safety distance the goal pose cannot be held by this branch of the arm with the links
// clear: a scenario blocked for the links, not a stall of the controller.
double goal_self_motion_clearance(const Iiwa& iiwa, const std::vector<Obstacle>& spheres) {
  const SerialChain& chain = *iiwa.config.chain;
  ChainData data(chain);
  const int frame = chain.tip_frame();
  const Eigen::Vector3d& tool = iiwa.config.planner.tool_offset;
  forward_kinematics(chain, data, iiwa.q_goal);
  const Eigen::Isometry3d X_goal = frame_pose(data, frame);
  double best = link_clearance_at(chain, data, iiwa.q_goal, spheres);
  IkOptions ik;
  ik.max_iterations = 30;
  ik.tolerance_position = 1e-5;
  ik.tolerance_orientation = 1e-4;
  for (double side : {-1.0, 1.0}) {
    Eigen::VectorXd q = iiwa.q_goal;
    Eigen::VectorXd previous = Eigen::VectorXd::Zero(q.size());
    for (int step = 0; step < 315; ++step) {
      forward_kinematics(chain, data, q);
      Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, q.size());
      frame_jacobian(chain, data, frame, tool, J);
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV);
      Eigen::VectorXd n = svd.matrixV().col(q.size() - 1);
      if (step == 0) n *= side;
      if (step > 0 && n.dot(previous) < 0.0) n = -n;
      previous = n;
      q += 0.02 * n;
      const IkResult r = inverse_kinematics(chain, data, frame, tool, X_goal, ik, q);
      if (!r.converged || !r.within_limits) break;
      bool margin = true;
      for (int i = 0; i < q.size(); ++i) {
        margin = margin &&
                 q[i] > chain.lower_limits()[i] + iiwa.config.planner.joint_limit_margin &&
                 q[i] < chain.upper_limits()[i] - iiwa.config.planner.joint_limit_margin;
      }
      if (!margin) break;
      best = std::max(best, link_clearance_at(chain, data, q, spheres));
    }
  }
  return best;
}

// --diagnose: one line per run that did not reach the goal, and its class (see to_table).
enum class Diagnosis {
  kGoalCollides,
  kGoalInMargin,
  kDmpHeld,
  kOnDetour,
  kNoDetour,
  kLinkHeld,
  kJointLimit,
  kOther
};
constexpr int kDiagnoses = 8;
const char* to_string(Diagnosis d) {
  switch (d) {
    case Diagnosis::kGoalCollides:
      return "goal_pose_collides";
    case Diagnosis::kGoalInMargin:
      return "goal_pose_in_margin";
    case Diagnosis::kDmpHeld:
      return "dmp_held";
    case Diagnosis::kOnDetour:
      return "on_detour";
    case Diagnosis::kNoDetour:
      return "no_detour";
    case Diagnosis::kLinkHeld:
      return "link_held";
    case Diagnosis::kJointLimit:
      return "joint_limit";
    case Diagnosis::kOther:
      return "other";
  }
  return "?";
}

std::string diagnose(const Iiwa& iiwa, long long index, FieldType method, const Outcome1& o,
                     const IiwaTrace& t, const std::vector<Obstacle>& spheres, Diagnosis* out) {
  const SerialChain& chain = *iiwa.config.chain;
  ChainData data(chain);
  const double d_s = iiwa.config.planner.arm_avoidance.safety_distance;
  const double tolerance = 0.01 * (iiwa.goal - iiwa.start).norm();
  const double goal_clearance = goal_self_motion_clearance(iiwa, spheres);
  const auto rate = [](long long part, long long whole) {
    return whole > 0 ? static_cast<double>(part) / static_cast<double>(whole) : NAN;
  };
  std::ostringstream s;
  char text[512];
  std::snprintf(text, sizeof(text),
                "diagnose iiwa #%lld %s %s: end %s%s, goal %.3f m (DMP %.3f m), deviation %.3f m, "
                "flange clearance %.3f m, arm %.3f m (frame %d), %d active, window %.0f %% "
                "constrained, %.0f %% limit-guarded, %.0f %% scaled; binding frames",
                index, to_string(method), o.error ? "error" : to_string(o.outcome),
                to_string(t.state), t.planner_stalled ? " (planner stalled once)" : "",
                t.flange_goal_distance, t.dmp_goal_distance, t.flange_deviation, t.flange_clearance,
                t.arm_clearance, t.closest_link, t.arm_constraints,
                100.0 * rate(t.constrained, t.window), 100.0 * rate(t.limited, t.window),
                100.0 * rate(t.scaled, t.window));
  s << text;
  for (int f = 0; f < 32; ++f) {
    if (t.binding & (1u << f)) s << " " << f;
  }
  std::snprintf(text, sizeof(text), "; goal self-motion best link clearance %.3f m; spheres",
                goal_clearance);
  if (!t.reason.empty()) s << "; reason: " << t.reason;
  s << text;
  for (const Obstacle& sphere_k : spheres) {
    double flange = kNoObstacle;
    for (const Eigen::Vector3d& p : iiwa.flange_path) {
      flange = std::min(flange, surface_distance(obstacle_shape(sphere_k), p).distance);
    }
    double link = kNoObstacle;
    int frame = -1;
    for (const Eigen::VectorXd& q : iiwa.q_path) {
      int f = -1;
      const double d = link_clearance_at(chain, data, q, {sphere_k}, &f);
      if (d < link) {
        link = d;
        frame = f;
      }
    }
    std::snprintf(text, sizeof(text),
                  " [r %.3f at [%.4f, %.4f, %.4f], free path: flange %.3f, link %.3f frame %d]",
                  sphere_k.radius, sphere_k.position[0], sphere_k.position[1], sphere_k.position[2],
                  flange, link, frame);
    s << text;
  }
  Diagnosis d = Diagnosis::kOther;
  if (goal_clearance < 0.0) {
    d = Diagnosis::kGoalCollides;
  } else if (goal_clearance < d_s) {
    d = Diagnosis::kGoalInMargin;
  } else if (t.dmp_goal_distance > tolerance) {
    d = Diagnosis::kDmpHeld;
  } else if (t.detour) {
    d = Diagnosis::kOnDetour;
  } else if (t.reason.find("none found") != std::string::npos) {
    d = Diagnosis::kNoDetour;
  } else if (t.constrained * 2 > t.window) {
    d = Diagnosis::kLinkHeld;
  } else if (t.limited * 2 > t.window) {
    d = Diagnosis::kJointLimit;
  }
  s << " -> " << to_string(d) << "\n";
  *out = d;
  return s.str();
}

FamilyResult run_iiwa(const Iiwa& iiwa, const Options& options, double sweep_value) {
  FamilyResult result;
  result.family = Family::kIiwa;
  for (FieldType method : options.methods) {
    Cell cell;
    cell.method = method;
    result.cells.push_back(cell);
  }
  Random r(options.seed * 0x100000001B3ull + static_cast<std::uint64_t>(Family::kIiwa) + 1);
  for (long long i = 0; i < options.count; ++i) {
    const Scenario s = generate_iiwa(iiwa, r);
    ++result.generated;
    if (const std::optional<Exclusion> reason = iiwa_excluded(iiwa, s)) {
      ++result.excluded;
      ++result.excluded_by[static_cast<int>(*reason)];
      continue;
    }
    result.fingerprint = fingerprint(result.fingerprint, s.obstacles);
    for (std::size_t k = 0; k < options.methods.size(); ++k) {
      const Clock::time_point t0 = Clock::now();
      IiwaTrace trace;
      const IiwaRun run = run_planner(
          iiwa, with_method(s.obstacles, options.methods[k], iiwa.tau, options, sweep_value), false,
          options.diagnose ? &trace : nullptr);
      result.cells[k].seconds += seconds_since(t0);
      add(result.cells[k], run.result);
      if (options.diagnose && (run.result.error || run.result.outcome != Outcome::kReached)) {
        Diagnosis d = Diagnosis::kOther;
        result.diagnosis +=
            diagnose(iiwa, i, options.methods[k], run.result, trace, s.obstacles, &d);
        ++result.cells[k].diagnosis[static_cast<int>(d)];
      }
    }
  }
  return result;
}

double quantile(std::vector<double> values, double q) {
  std::vector<double> finite;
  for (double v : values) {
    if (std::isfinite(v)) finite.push_back(v);
  }
  if (finite.empty()) return NAN;
  std::sort(finite.begin(), finite.end());
  const double at = q * static_cast<double>(finite.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(at));
  const std::size_t hi = std::min(lo + 1, finite.size() - 1);
  return finite[lo] + (at - static_cast<double>(lo)) * (finite[hi] - finite[lo]);
}

double largest(const std::vector<double>& values) {
  double best = NAN;
  for (double v : values) {
    if (std::isfinite(v) && !(v <= best)) best = v;
  }
  return best;
}

double rate(long long part, long long whole) {
  return whole > 0 ? static_cast<double>(part) / static_cast<double>(whole) : NAN;
}

void number(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char text[32];
  std::snprintf(text, sizeof(text), "%.9g", v);
  out += text;
}

// The parameters each method reads, with their library defaults.
std::string parameters(FieldType method) {
  const Obstacle o;
  std::ostringstream s;
  switch (method) {
    case FieldType::kStatic:
      s << "eta " << o.eta << ", influence " << o.influence << " m";
      break;
    case FieldType::kDynamic:
      s << "lambda " << o.lambda << ", beta " << o.beta;
      break;
    case FieldType::kSteering:
      s << "gamma " << o.gamma << " s, steering_beta " << o.steering_beta << "/rad, decay "
        << o.steering_decay;
      break;
    case FieldType::kVolumetric:
      s << "lambda " << o.volumetric_lambda << ", beta " << o.volumetric_beta << ", eta "
        << o.volumetric_eta << ", A " << o.volumetric_gain;
      break;
    case FieldType::kModulation:
      s << "gain " << o.modulation_gain << ", reach " << o.modulation_reach
        << ", tau_m = the DMP's tau";
      break;
  }
  s << ", min_distance " << o.min_distance << " m";
  return s.str();
}

}  // namespace

const char* to_string(Family family) {
  switch (family) {
    case Family::kOne:
      return "one";
    case Family::kMulti:
      return "multi";
    case Family::k3d:
      return "3d";
    case Family::kMoving:
      return "moving";
    case Family::kTrap:
      return "trap";
    case Family::kIiwa:
      return "iiwa";
  }
  return "?";
}

const char* to_string(Exclusion reason) {
  switch (reason) {
    case Exclusion::kEndpointInside:
      return "start_or_goal_inside";
    case Exclusion::kStartCollides:
      return "start_configuration_collides";
    case Exclusion::kGoalPoseCollides:
      return "goal_pose_collides";
    case Exclusion::kGoalPoseInMargin:
      return "goal_pose_in_margin";
  }
  return "?";
}

const std::vector<Family>& all_families() {
  static const std::vector<Family> list = {Family::kOne,    Family::kMulti, Family::k3d,
                                           Family::kMoving, Family::kTrap,  Family::kIiwa};
  return list;
}

const std::vector<FieldType>& all_methods() {
  static const std::vector<FieldType> list = {FieldType::kStatic, FieldType::kDynamic,
                                              FieldType::kSteering, FieldType::kVolumetric,
                                              FieldType::kModulation};
  return list;
}

bool set_parameter(Obstacle& obstacle, const std::string& key, double value) {
  double Obstacle::*member = obstacle_gain(key.c_str());
  if (member == nullptr) return false;
  obstacle.*member = value;
  return true;
}

std::vector<std::string> sweep_keys() {
  std::vector<std::string> keys;
  for (const ObstacleGain& gain : obstacle_gains()) keys.push_back(gain.name);
  return keys;
}

Report run(const Options& options) {
  Report report;
  report.options = options;
  std::vector<double> values = options.sweep_values;
  if (options.sweep_key.empty()) values = {0.0};
  for (double v : values) {
    if (options.sweep_key.empty()) break;
    Obstacle o;
    o.position = FieldVector::Zero(2);
    o.velocity = FieldVector::Zero(2);
    if (!set_parameter(o, options.sweep_key, v)) {
      throw std::invalid_argument("--sweep: unknown key '" + options.sweep_key + "'");
    }
    try {
      o.validate();
    } catch (const std::invalid_argument& error) {
      throw std::invalid_argument("--sweep " + options.sweep_key + ": " + error.what());
    }
  }
  std::unique_ptr<Iiwa> iiwa;
  for (std::size_t i = 0; i < values.size(); ++i) {
    Run run;
    run.sweep_value = values[i];
    for (Family family : options.families) {
      if (family == Family::kIiwa) {
        if (!iiwa) iiwa = std::make_unique<Iiwa>(load_iiwa(options));
        run.families.push_back(run_iiwa(*iiwa, options, values[i]));
      } else {
        run.families.push_back(
            run_offline(family, options, values[i], i == 0 ? &report.head_on : nullptr));
      }
    }
    report.runs.push_back(std::move(run));
  }
  return report;
}

std::string to_json(const Report& report, bool timing) {
  const Options& o = report.options;
  std::string out = "{\"program\": \"dmp-scenarios\", \"seed\": ";
  out += std::to_string(o.seed);
  out += ", \"count\": " + std::to_string(o.count);
  out += ", \"dt\": ";
  number(out, kDt);
  out += ", \"demo_duration\": ";
  number(out, kDuration);
  out += ", \"sweep_key\": ";
  out += o.sweep_key.empty() ? "null" : "\"" + o.sweep_key + "\"";
  out += ", \"parameters\": {";
  for (std::size_t k = 0; k < o.methods.size(); ++k) {
    out += (k ? ", \"" : "\"") + std::string(to_string(o.methods[k])) + "\": \"" +
           parameters(o.methods[k]) + "\"";
  }
  out += "}, \"runs\": [";
  for (std::size_t i = 0; i < report.runs.size(); ++i) {
    const Run& run = report.runs[i];
    out += i ? ", {" : "{";
    out += "\"sweep_value\": ";
    if (o.sweep_key.empty()) {
      out += "null";
    } else {
      number(out, run.sweep_value);
    }
    out += ", \"families\": [";
    for (std::size_t f = 0; f < run.families.size(); ++f) {
      const FamilyResult& fr = run.families[f];
      out += f ? ", {" : "{";
      out += "\"family\": \"" + std::string(to_string(fr.family)) + "\"";
      out += ", \"generated\": " + std::to_string(fr.generated);
      out += ", \"excluded\": " + std::to_string(fr.excluded);
      out += ", \"excluded_by\": {";
      for (int e = 0; e < kExclusions; ++e) {
        out += (e ? ", \"" : "\"") + std::string(to_string(static_cast<Exclusion>(e))) +
               "\": " + std::to_string(fr.excluded_by[e]);
      }
      out += "}";
      char hex[32];
      std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(fr.fingerprint));
      out += ", \"scenarios_hash\": \"" + std::string(hex) + "\", \"methods\": [";
      for (std::size_t k = 0; k < fr.cells.size(); ++k) {
        const Cell& c = fr.cells[k];
        out += k ? ", {" : "{";
        out += "\"method\": \"" + std::string(to_string(c.method)) + "\"";
        out += ", \"runs\": " + std::to_string(c.runs);
        for (auto [name, n] : {std::pair<const char*, long long>{"reached", c.reached},
                               {"collided", c.collided},
                               {"stalled", c.stalled},
                               {"timeout", c.timeout},
                               {"error", c.error},
                               {"goal_blocked", c.goal_blocked}}) {
          out += ", \"" + std::string(name) + "\": " + std::to_string(n);
        }
        const std::pair<const char*, double> values[] = {
            {"success_rate", rate(c.reached, c.runs)},
            {"collision_rate", rate(c.collided, c.runs)},
            {"stall_rate", rate(c.stalled, c.runs)},
            {"timeout_rate", rate(c.timeout, c.runs)},
            {"error_rate", rate(c.error, c.runs)},
            {"min_clearance_median", quantile(c.min_clearance, 0.5)},
            {"min_clearance_p5", quantile(c.min_clearance, 0.05)},
            {"path_ratio_median", quantile(c.path_ratio, 0.5)},
            {"max_acceleration_median", quantile(c.max_acceleration, 0.5)},
            {"max_acceleration_max", largest(c.max_acceleration)},
        };
        for (const auto& [name, v] : values) {
          out += ", \"" + std::string(name) + "\": ";
          number(out, v);
        }
        if (timing) {
          out += ", \"time_per_rollout_us\": ";
          number(out, c.runs > 0 ? 1e6 * c.seconds / static_cast<double>(c.runs) : NAN);
        }
        out += "}";
      }
      out += "]}";
    }
    out += "]}";
  }
  out += "]";
  const HeadOn& h = report.head_on;
  if (h.present) {
    out += ", \"head_on\": {\"obstacle\": [";
    number(out, h.obstacle_x);
    out += ", ";
    number(out, h.obstacle_y);
    out += "], \"radius\": ";
    number(out, h.obstacle_radius);
    auto list = [&](const std::vector<double>& xs) {
      out += "[";
      for (std::size_t j = 0; j < xs.size(); ++j) {
        if (j) out += ", ";
        char text[24];
        std::snprintf(text, sizeof(text), "%.5g", xs[j]);
        out += std::isfinite(xs[j]) ? text : "null";
      }
      out += "]";
    };
    out += ", \"demo\": ";
    list(h.demo);
    out += ", \"paths\": {";
    for (std::size_t k = 0; k < h.methods.size(); ++k) {
      out += (k ? ", \"" : "\"") + std::string(to_string(h.methods[k])) + "\": {\"outcome\": \"" +
             h.outcomes[k] + "\", \"xy\": ";
      list(h.paths[k]);
      out += "}";
    }
    out += "}}";
  }
  out += "}";
  return out;
}

std::string to_table(const Report& report) {
  const Options& o = report.options;
  std::ostringstream s;
  char line[256];
  s << "dmp-scenarios: seed " << o.seed << ", " << o.count
    << " scenarios per family; success = within 1 % of |g - y0| of the goal at 2 tau and never "
       "inside an obstacle\n";
  s << "offline families: 2-D/3-D min_accel demo [-3, 0(, 0)] -> [3, 0(, 0)], T = tau = 1 s, "
       "DMP defaults (alpha_z 25, alpha_x 1, 50 basis functions) with forcing_gate after_tau, "
       "dt 1 ms; iiwa: "
    << o.iiwa_config << " in the planner's kinematic closed loop, arm avoidance on"
    << (o.detour == 1   ? ", arm detour on"
        : o.detour == 0 ? ", arm detour off"
                        : "")
    << "\n";
  s << "method parameters (library defaults):\n";
  for (FieldType m : o.methods) s << "  " << to_string(m) << ": " << parameters(m) << "\n";
  for (const Run& run : report.runs) {
    if (!o.sweep_key.empty()) s << "\n" << o.sweep_key << " = " << run.sweep_value << "\n";
    s << "\n";
    std::snprintf(line, sizeof(line), "%-7s %-10s %5s %6s %6s %6s %6s %6s %8s %8s %6s %9s %9s\n",
                  "family", "method", "runs", "succ", "coll", "stall", "tmout", "error", "clr_med",
                  "clr_p5", "path", "acc_max", "us/run");
    s << line;
    for (const FamilyResult& f : run.families) {
      for (const Cell& c : f.cells) {
        std::snprintf(line, sizeof(line),
                      "%-7s %-10s %5lld %6.3f %6.3f %6.3f %6.3f %6.3f %8.4f %8.4f %6.3f %9.1f "
                      "%9.0f\n",
                      to_string(f.family), to_string(c.method), c.runs, rate(c.reached, c.runs),
                      rate(c.collided, c.runs), rate(c.stalled, c.runs), rate(c.timeout, c.runs),
                      rate(c.error, c.runs), quantile(c.min_clearance, 0.5),
                      quantile(c.min_clearance, 0.05), quantile(c.path_ratio, 0.5),
                      largest(c.max_acceleration),
                      c.runs > 0 ? 1e6 * c.seconds / static_cast<double>(c.runs) : NAN);
        s << line;
      }
      s << "        (" << to_string(f.family) << ": " << f.generated << " generated, " << f.excluded
        << " left out:";
      for (int e = 0; e < kExclusions; ++e) {
        s << (e ? ", " : " ") << f.excluded_by[e] << " " << to_string(static_cast<Exclusion>(e));
      }
      s << ")\n";
      if (o.diagnose && f.family == Family::kIiwa) {
        s << f.diagnosis;
        for (const Cell& c : f.cells) {
          s << "diagnosis " << to_string(c.method) << ":";
          for (int d = 0; d < kDiagnoses; ++d) {
            s << " " << to_string(static_cast<Diagnosis>(d)) << " " << c.diagnosis[d];
          }
          s << "\n";
        }
      }
    }
  }
  return s.str();
}

}  // namespace dmpfield::scenarios
