// SPDX-License-Identifier: BSD-3-Clause
// Benchmarks: prints how long the library's real-time calls, the learning, the planner's tick and
// the simulator's step take on this machine; with --json the last line is one JSON object of
// them (docs/results.md, "Speed" names the keys). Not a test (timing depends on the machine and its
// load): run build/bin/dmp-bench.
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "bench/dmp_sweep.hpp"
#include "common/command_line.hpp"
#include "common/message_auth.hpp"
#include "common/program_version.hpp"
#include "dmpfield/config/data_dir.hpp"
#include "dmpfield/config/planner_config.hpp"
#include "dmpfield/coupling/obstacle_field.hpp"
#include "dmpfield/demo/generators.hpp"
#include "dmpfield/dmp/discrete_dmp.hpp"
#include "dmpfield/dmp/pose_dmp.hpp"
#include "dmpfield/iiwa_command_t.hpp"
#include "dmpfield/iiwa_status_t.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/kinematics/jacobian.hpp"
#include "dmpfield/obstacles_t.hpp"
#include "dmpfield/planner/arm_avoidance.hpp"
#include "dmpfield/planner/planner.hpp"
#include "dmpfield/planner_goal_t.hpp"
#include "planner/arm_shapes.hpp"
#include "planner/planner_support.hpp"
#include "sim/arm_model.hpp"
#include "sim/arm_simulator.hpp"

using namespace dmpfield;

namespace {

// --cpu-time: the calling thread's CPU time instead of the wall clock.
clockid_t g_clock = CLOCK_MONOTONIC;

double now() {
  timespec t{};
  clock_gettime(g_clock, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

// Median over `repeats` batches of the time per call of f (ns).
double per_call_ns(int calls, int repeats, const std::function<void()>& f) {
  std::vector<double> batches;
  for (int r = 0; r < repeats; ++r) {
    const double start = now();
    for (int i = 0; i < calls; ++i) f();
    batches.push_back((now() - start) / calls * 1e9);
  }
  std::sort(batches.begin(), batches.end());
  return batches[batches.size() / 2];
}

// One line of the human-readable table.
void report(const char* what, double ns) { std::printf("%-66s %10.1f ns\n", what, ns); }

// The JSON line's keys and values, in order (us per call, ms for *_fit_ms).
std::vector<std::pair<std::string, double>> g_json;

// A value that is not a time (flops, GFLOP/s, a ratio), printed and kept as it is.
void keep_value(const std::string& key, const std::string& what, double value) {
  std::printf("%-66s %10.4g\n", what.c_str(), value);
  g_json.emplace_back(key, value);
}

void keep(const char* key, const char* what, double ns, bool milliseconds = false) {
  report(what, ns);
  g_json.emplace_back(key, ns * (milliseconds ? 1e-6 : 1e-3));
}

// The workloads of movement_primitives' own examples: 7-D sin(t) over 10 s at 1 kHz (10 001
// samples a dimension), N basis functions a dimension; learning and one 1 ms step.
double joint7(int n_basis, const char* step_key, const char* fit_key) {
  DmpParameters p;
  p.n_basis = n_basis;
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(7);
  const Eigen::VectorXd zeros = Eigen::VectorXd::Zero(7);
  const Trajectory demo = sine_trajectory(ones, ones / (2 * M_PI), zeros, zeros, 10.0, 0.001);
  const std::string n = std::to_string(n_basis);
  keep(fit_key, ("learn 7-D, N " + n + ", 10001 samples of sin(t)").c_str(),
       per_call_ns(3, 7, [&] { DiscreteDmp dmp(p, demo); }), true);
  const DiscreteDmp dmp(p, demo);
  DiscreteDmpRollout rollout(dmp);
  const double ns = per_call_ns(100000, 7, [&] {
    if (rollout.time() > 10.0) rollout.reset(dmp.demo_start(), dmp.demo_start_velocity());
    rollout.step(0.001);
  });
  keep(step_key, ("step 7-D, N " + n).c_str(), ns);
  return ns * 1e-3;
}

// `count` dynamic-field obstacles (Park 2008, lambda 20) 5 to 20 cm beside the straight line of
// the 6-DOF workload, so that every one acts on the state as it passes.
std::vector<Obstacle> obstacles_along_the_line(int count) {
  std::vector<Obstacle> obstacles;
  for (int k = 0; k < count; ++k) {
    const double s = (k + 0.5) / count;
    const Eigen::Vector3d side(std::cos(2.4 * k), 0.0, std::sin(2.4 * k));
    Obstacle obstacle;
    obstacle.position =
        Eigen::Vector3d(0.4 - 0.6 * s, -0.2 + 0.6 * s, 0.8 + 0.2 * s) + (0.05 + 0.15 * s) * side;
    obstacle.velocity = Eigen::Vector3d::Zero();
    obstacle.radius = 0.02;
    obstacle.lambda = 20.0;
    obstacles.push_back(obstacle);
  }
  return obstacles;
}

// The 6-DOF workload: a straight line from [0.4, -0.2, 0.8] to [-0.2, 0.4, 1.0] at constant
// speed and constant orientation, 10 001 samples over 10 s; N 100.
void cart6() {
  DmpParameters p;
  p.n_basis = 100;
  Trajectory position;
  position.t = Eigen::VectorXd::LinSpaced(10001, 0.0, 10.0);
  position.y.resize(10001, 3);
  const Eigen::Vector3d start(0.4, -0.2, 0.8), goal(-0.2, 0.4, 1.0);
  for (int i = 0; i < 10001; ++i) {
    position.y.row(i) = (start + (goal - start) * (position.t[i] / 10.0)).transpose();
  }
  const Eigen::Quaterniond q0 =
      Eigen::Quaterniond(0.68512454, -0.17494102, 0.68512454, -0.17494102).normalized();
  const OrientationTrajectory orientation =
      slerp_trajectory(q0, q0, 10.0, 0.001, SlerpTimeLaw::kLinear);
  keep("cart6_N100_fit_ms", "learn 6-DOF, N 100, 10001 samples of a line",
       per_call_ns(3, 7, [&] { PoseDmp dmp(p, position, orientation); }), true);
  const PoseDmp dmp(p, position, orientation);
  PoseDmpRollout rollout(dmp);
  const auto restart = [&] {
    if (rollout.time() > 10.0) {
      rollout.reset(start, Eigen::Vector3d::Zero(), q0, Eigen::Vector3d::Zero());
    }
  };
  keep("cart6_N100_step_us", "step 6-DOF (position + quaternion), N 100",
       per_call_ns(100000, 7, [&] {
         restart();
         rollout.step(0.001);
       }));
  const std::vector<Obstacle> obstacles = obstacles_along_the_line(10);
  Eigen::VectorXd C(3);
  keep("cart6_N100_obstacles10_step_us", "step 6-DOF, N 100, 10 dynamic-field obstacles",
       per_call_ns(100000, 7, [&] {
         restart();
         obstacle_coupling(obstacles.data(), 10, rollout.position().position(),
                           rollout.position().velocity(), C);
         rollout.step(0.001, C);
       }));
  // The same with each coupling method (issue 17): the obstacles above with `field` set, every
  // other gain at the library's default (lambda 20 only read by the dynamic field), modulation_tau
  // the DMP's tau (10 s).
  for (const FieldType field : {FieldType::kStatic, FieldType::kDynamic, FieldType::kSteering,
                                FieldType::kVolumetric, FieldType::kModulation}) {
    std::vector<Obstacle> with_field = obstacles;
    for (Obstacle& obstacle : with_field) {
      obstacle.field = field;
      obstacle.modulation_tau = 10.0;
    }
    const std::string key = std::string("cart6_N100_obstacles10_") + to_string(field) + "_step_us";
    const std::string what =
        std::string("step 6-DOF, N 100, 10 obstacles, field ") + to_string(field);
    keep(key.c_str(), what.c_str(), per_call_ns(100000, 7, [&] {
           restart();
           obstacle_coupling(with_field.data(), 10, rollout.position().position(),
                             rollout.position().velocity(), C);
           rollout.step(0.001, C);
         }));
  }
}

// The planner's tick in config/iiwa_6dof.yaml with `count` live obstacles 5 cm from the links
// at the start configuration (test::obstacles_near_the_arm; the live-obstacle field acts on the
// flange too), from the end of the approach on. field: every obstacle's coupling method (null:
// as obstacles_near_the_arm makes them). boxes: boxes instead (test::boxes_near_the_arm: random
// rotations, edges of 3 to 10 cm, placed as the spheres are, their surfaces 5 cm from the links).
// reference: the arm avoidance's reference path (ArmAvoidance::set_reference: the code before the
// broad phase and the fast path), for --sweep's line of before.
double planner_tick_ns(int count, bool avoidance, const FieldType* field = nullptr,
                       bool boxes = false, bool reference = false) {
  PlannerConfig config = load_planner_config(data_dir() + "/iiwa_6dof.yaml");
  config.planner.arm_avoidance.enabled = avoidance;
  Planner planner = make_planner(config);
  planner.arm_avoidance().set_reference(reference);
  Eigen::VectorXd q = planner.start_configuration();
  Eigen::VectorXd dq = Eigen::VectorXd::Zero(7);
  const std::vector<Obstacle> near = boxes ? test::boxes_near_the_arm(planner, q, count)
                                           : test::obstacles_near_the_arm(planner, q, count);
  for (int i = 0; i < count; ++i) {
    Obstacle obstacle = near[i];
    if (field != nullptr) {
      obstacle.field = *field;
      obstacle.modulation_tau = planner.tau();
    }
    planner.obstacles().update(i, obstacle, 0.0, 0.0);
  }
  for (int k = 0; k < 600; ++k) planner.tick(q, dq);  // through the approach
  return per_call_ns(1000, 7, [&] {
    const PlannerOutput& out = planner.tick(q, dq);
    dq = out.joint_velocity;
    q += dq * planner.period();
  });
}

// The whole-arm tick's keys: planner_tick_whole_arm_obstacles{1,16,64}_us, and
// planner_tick_whole_arm_boxes16_us (issue 18: the same tick with 16 boxes).
void planner_tick_whole_arm() {
  for (int count : {16, 1, 64}) {
    const std::string key = "planner_tick_whole_arm_obstacles" + std::to_string(count) + "_us";
    const std::string what = "planner tick, arm avoidance, " + std::to_string(count) + " obstacles";
    keep(key.c_str(), what.c_str(), planner_tick_ns(count, true));
  }
  keep("planner_tick_whole_arm_boxes16_us", "planner tick, arm avoidance, 16 boxes",
       planner_tick_ns(16, true, nullptr, true));
  // The same 16 with each coupling method (issue 17) acting on the flange:
  // planner_tick_whole_arm_obstacles16_<method>_us.
  for (const FieldType field : {FieldType::kStatic, FieldType::kDynamic, FieldType::kSteering,
                                FieldType::kVolumetric, FieldType::kModulation}) {
    const std::string key =
        std::string("planner_tick_whole_arm_obstacles16_") + to_string(field) + "_us";
    const std::string what =
        std::string("planner tick, arm avoidance, 16 obstacles, field ") + to_string(field);
    keep(key.c_str(), what.c_str(), planner_tick_ns(16, true, &field));
  }
}

// The tick against the number of obstacles near the arm (0 to 64, ObstacleSet::kCapacity): one
// line "tick_vs_obstacles <count> <us>" each (--sweep draws the same beside the reference path).
void planner_tick_sweep() {
  std::printf("# planner tick, whole-arm avoidance, against obstacles near the links (us)\n");
  for (int count : {0, 1, 2, 4, 8, 16, 24, 32, 48, 64}) {
    std::printf("tick_vs_obstacles %d %.3f\n", count, planner_tick_ns(count, true) * 1e-3);
  }
}

// The whole-arm avoidance alone (measure and enforce) for `count` obstacles near the links at
// the start configuration, some inside the safety distance so that the active set works; with
// boxes, test::boxes_near_the_arm's boxes instead of spheres.
double arm_avoidance_ns(int count, bool boxes = false) {
  const PlannerConfig config = load_planner_config(data_dir() + "/iiwa_6dof.yaml");
  const Planner planner = make_planner(config);
  const SerialChain& chain = planner.chain();
  ChainData data(chain);
  const Eigen::VectorXd q = planner.start_configuration();
  forward_kinematics(chain, data, q);
  std::vector<Obstacle> obstacles = boxes ? test::boxes_near_the_arm(planner, q, count)
                                          : test::obstacles_near_the_arm(planner, q, count);
  for (int i = 0; i < count; i += 5) obstacles[i].velocity = Eigen::Vector3d(0.0, 0.0, 0.3);
  ArmAvoidance avoidance(chain, config.planner.arm_avoidance, count);
  const std::vector<bool> frozen(7, false);
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, 7);
  frame_jacobian(chain, data, chain.tip_frame(), Eigen::Vector3d::Zero(), J);
  Eigen::VectorXd v(7);
  {
    avoidance.measure(chain, data, obstacles.data(), count);
    v.setConstant(0.3);
    const int active = avoidance.enforce(&J, frozen, v);
    std::printf("  (%d %s: %d inequalities, %d exact distances of %d pairs, %d active)\n", count,
                boxes ? "boxes" : "obstacles", avoidance.num_constraints(), avoidance.num_exact(),
                count * static_cast<int>(chain.capsules().size()), active);
  }
  return per_call_ns(2000, 7, [&] {
    avoidance.measure(chain, data, obstacles.data(), count);
    v.setConstant(0.3);
    avoidance.enforce(&J, frozen, v);
  });
}

// Keys arm_avoidance_obstacles{1,16,64,256}_us and arm_avoidance_boxes16_us.
void arm_avoidance_alone() {
  for (int count : {1, 16, 64, 256}) {
    const std::string key = "arm_avoidance_obstacles" + std::to_string(count) + "_us";
    const std::string what =
        "arm avoidance alone (measure + enforce), " + std::to_string(count) + " obstacles";
    keep(key.c_str(), what.c_str(), arm_avoidance_ns(count));
  }
  keep("arm_avoidance_boxes16_us", "arm avoidance alone (measure + enforce), 16 boxes",
       arm_avoidance_ns(16, true));
}

// The JSON line of g_json when `json`.
void print_json(bool json) {
  if (!json) return;
  std::printf("{");
  for (std::size_t i = 0; i < g_json.size(); ++i) {
    std::printf("%s\"%s\": %.4g", i ? ", " : "", g_json[i].first.c_str(), g_json[i].second);
  }
  std::printf("}\n");
}

// One iiwa-sim physics step (ODE, collision checking, clearances) with 16 obstacles 5 cm from
// the links, the arm moving.
double sim_step_ns() {
  const sim::ArmModel model =
      sim::load_arm_model(data_dir() + "/robots/iiwa14.urdf", "iiwa_link_0", "iiwa_link_ee");
  const PlannerConfig config = load_planner_config(data_dir() + "/iiwa_6dof.yaml");
  const Planner planner = make_planner(config);
  sim::SimParameters parameters;
  parameters.initial_q = planner.start_configuration();
  sim::ArmSimulator simulator(model, parameters);
  for (const Obstacle& obstacle : test::obstacles_near_the_arm(planner, parameters.initial_q, 16)) {
    simulator.add_permanent_obstacle(obstacle);
  }
  Eigen::VectorXd v = Eigen::VectorXd::Constant(7, 0.05);
  return per_call_ns(1000, 7, [&] {
    const double now = simulator.state().sim_time;
    if (simulator.state().steps % 2000 == 0) v = -v;
    simulator.command_velocities(v.data(), simulator.state().steps, now);
    simulator.step(now);
  });
}

// Signing (sign_message: auth_utime, keyed BLAKE2b) and verifying (MessageVerifier::authenticate:
// the mac, constant-time compare, and the freshness) one encoded message of each type at its
// typical size, 7 joints; OBSTACLES with one entry (obstacle-send) and with 64 (a full table, as
// PLANNER_OBSTACLES). Keys auth_sign_<what>_us, auth_verify_<what>_us.
template <class Message>
void auth_cost(const char* name, const char* channel, const Message& msg) {
  unsigned char key_bytes[32] = {1, 2, 3};
  const auto key = std::make_shared<const nodes::MessageKey>(key_bytes, sizeof(key_bytes));
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(msg.getEncodedSize()));
  const int size = static_cast<int>(bytes.size());
  const std::int64_t utime = 1700000000000000;
  msg.encode(bytes.data(), 0, size);
  const double sign =
      per_call_ns(10000, 7, [&] { nodes::sign_message(*key, channel, bytes.data(), size, utime); });
  nodes::MessageVerifier verifier(key, false);
  int accepted = 0;
  const double verify = per_call_ns(10000, 7, [&] {
    accepted += verifier.authenticate(channel, bytes.data(), size, utime).ok();
  });
  if (accepted != 70000) std::fprintf(stderr, "dmp-bench: %s did not verify\n", name);
  const std::string what = std::string(name) + " (" + std::to_string(size) + " bytes)";
  keep(("auth_sign_" + std::string(name) + "_us").c_str(), ("sign " + what).c_str(), sign);
  keep(("auth_verify_" + std::string(name) + "_us").c_str(), ("verify " + what).c_str(), verify);
}

void auth_costs() {
  iiwa_status_t status{};
  status.num_joints = 7;
  for (auto* a : {&status.joint_position_measured, &status.joint_velocity_estimated,
                  &status.joint_velocity_commanded, &status.joint_torque_measured}) {
    a->assign(7, 0.1);
  }
  auth_cost("status", "IIWA_STATUS", status);
  iiwa_command_t command{};
  command.num_joints = 7;
  command.joint_velocity.assign(7, 0.1);
  auth_cost("command", "IIWA_COMMAND", command);
  for (int n : {1, 64}) {
    obstacles_t obstacles{};
    obstacles.num_obstacles = n;
    obstacles.obstacles.resize(static_cast<std::size_t>(n));
    auth_cost(n == 1 ? "obstacles1" : "obstacles64", "OBSTACLES", obstacles);
  }
  auth_cost("goal", "PLANNER_GOAL", planner_goal_t{});
}

// step_flops, GFLOP/s and the ratio to both peaks of the 7-D N 100 / N 1000 steps (keys
// joint7_N*_step_flops, *_gflops, peak_*_gflops, *_fraction_of_peak).
void flop_report(double n100_us, double n1000_us) {
  const double peak = bench::measured_peak_gflops();
  const double nominal = bench::nominal_peak_gflops();
  keep_value("peak_measured_gflops", "one core's peak, this build (mul+add chains), GFLOP/s", peak);
  keep_value("peak_nominal_avx2_fma_gflops", "one core's nominal peak (16 flops/cycle), GFLOP/s",
             nominal);
  const std::pair<int, double> steps[] = {{100, n100_us}, {1000, n1000_us}};
  for (const auto& [n, us] : steps) {
    const int window = BasisFunctions(n, 1.0).window_size();
    const double flops = bench::step_flops(window, 7);
    const double gflops = flops / (us * 1e3);
    const std::string key = "joint7_N" + std::to_string(n) + "_step";
    const std::string what =
        "step 7-D, N " + std::to_string(n) + ": window " + std::to_string(window) + ", flops";
    keep_value(key + "_flops", what, flops);
    keep_value(key + "_gflops", "step 7-D, N " + std::to_string(n) + ", GFLOP/s", gflops);
    keep_value(key + "_fraction_of_measured_peak", "  fraction of the measured peak",
               gflops / peak);
    if (nominal > 0.0) {
      keep_value(key + "_fraction_of_nominal_peak", "  fraction of the nominal peak",
                 gflops / nominal);
    }
  }
}

}  // namespace

constexpr char kUsage[] =
    "usage: dmp-bench [--json] [--tick] [--sweep] [--only-dmp] [--cpu-time] [--help]\n"
    "Prints how long the library's real-time calls, the learning, the planner's tick, the\n"
    "simulator's step and signing and verifying a message take on this machine (median of 7\n"
    "batches, per call); the planner runs config/iiwa_6dof.yaml and iiwa_6dof_obstacle.yaml of\n"
    "the data folder. --json: the last line is one JSON object of the medians (us, *_fit_ms in\n"
    "ms). --tick: only the whole-arm planner tick and the arm avoidance, then the tick against\n"
    "the number of obstacles (0 to 64). --sweep: instead, step and fit cost against N (10-2000),\n"
    "dimensions (1-30) and samples (1k-100k), and the whole-arm tick against the obstacles\n"
    "(0-64), each beside the code it replaced; the last line one JSON object of the curves\n"
    "(tools/plot sweep draws it). --only-dmp: only the DMP keys (step, fit, flops).\n"
    "--cpu-time: time the calling thread's CPU time instead of the wall clock (on a loaded\n"
    "machine, the time the bench ran, not the time other processes held the core).\n"
    "Exit codes: 0 done, 2 bad command\n"
    "line or configuration.\n";

int main(int argc, char** argv) {
  if (dmpfield::nodes::print_version(argc, argv, "dmp-bench")) return 0;
  bool json = false;
  bool tick_only = false;
  bool only_dmp = false;
  try {
    const nodes::CommandLine command_line(
        argc, argv, {}, {"--help", "--json", "--tick", "--sweep", "--only-dmp", "--cpu-time"});
    if (command_line.has("--help")) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    json = command_line.has("--json");
    tick_only = command_line.has("--tick");
    only_dmp = command_line.has("--only-dmp");
    if (command_line.has("--cpu-time")) g_clock = CLOCK_THREAD_CPUTIME_ID;
    if (command_line.has("--sweep")) {
      // The tick's "before": ArmAvoidance's reference path (every distance, Eigen's active set).
      bench::sweep([](int count) {
        return std::make_pair(planner_tick_ns(count, true) * 1e-3,
                              planner_tick_ns(count, true, nullptr, false, true) * 1e-3);
      });
      return 0;
    }
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s\n", nodes::usage_error_line("dmp-bench", e.what(), kUsage).c_str());
    return 2;
  }
  std::printf("dmp-bench: median of 7 batches, per call\n");
  if (tick_only) {
    planner_tick_whole_arm();
    arm_avoidance_alone();
    planner_tick_sweep();
    print_json(json);
    return 0;
  }
  const double n100_us = joint7(100, "joint7_N100_step_us", "joint7_N100_fit_ms");
  const double n1000_us = joint7(1000, "joint7_N1000_step_us", "joint7_N1000_fit_ms");
  cart6();
  flop_report(n100_us, n1000_us);
  if (!only_dmp) {
    // planner_tick_us, and planner_tick_phase_stopping_us with planner.phase_stopping on
    // (docs/results.md's gains: the error, one angle and one exponential more per tick).
    for (const bool phase_stopping : {false, true}) {
      PlannerConfig config = load_planner_config(data_dir() + "/iiwa_6dof_obstacle.yaml");
      if (phase_stopping) config.planner.phase_stopping = PhaseStoppingSettings{1e5, 1e3, 0.0};
      Planner planner = make_planner(config);
      Eigen::VectorXd q = planner.start_configuration();
      Eigen::VectorXd dq = Eigen::VectorXd::Zero(7);
      for (int k = 0; k < 1000; ++k) planner.tick(q, dq);  // through the approach
      keep(phase_stopping ? "planner_tick_phase_stopping_us" : "planner_tick_us",
           phase_stopping ? "planner tick as planner_tick_us, with phase stopping"
                          : "planner tick: 6-DOF DMP + obstacle + FK + Jacobian + DLS",
           per_call_ns(10000, 7, [&] {
             const PlannerOutput& out = planner.tick(q, dq);
             dq = out.joint_velocity;
             q += dq * planner.period();
           }));
    }
    planner_tick_whole_arm();
    arm_avoidance_alone();
    keep("planner_tick_obstacles16_avoidance_off_us",
         "planner tick, arm avoidance off, 16 obstacles", planner_tick_ns(16, false));
    keep("sim_step_us", "iiwa-sim physics step, 16 obstacles", sim_step_ns());
    auth_costs();
  }
  print_json(json);
  return 0;
}
