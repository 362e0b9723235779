// Benchmarks: prints how long the library's real-time calls and the learning take on this machine.
// Not a test (timing depends on the machine and its load): run build/bin/dmp-bench.
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "common/command_line.hpp"
#include "dmpfield/config/data_dir.hpp"
#include "dmpfield/coupling/obstacle_field.hpp"
#include "dmpfield/demo/generators.hpp"
#include "dmpfield/dmp/discrete_dmp.hpp"
#include "dmpfield/dmp/pose_dmp.hpp"
#include "dmpfield/planner/planner.hpp"

using namespace dmpfield;

namespace {

double now() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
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

void report(const char* what, double ns) { std::printf("%-58s %10.1f ns\n", what, ns); }

}  // namespace

constexpr char kUsage[] =
    "usage: dmp-bench [--help]\n"
    "Prints how long the library's real-time calls and the learning take on this machine (median\n"
    "of 7 batches, per call); the planner tick runs config/iiwa_6dof_obstacle.yaml of the data\n"
    "folder. Exit codes: 0 done, 2 bad command line or configuration.\n";

int main(int argc, char** argv) {
  try {
    const nodes::CommandLine command_line(argc, argv, {}, {"--help"});
    if (command_line.has("--help")) {
      std::fputs(kUsage, stdout);
      return 0;
    }
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s\n", nodes::usage_error_line("dmp-bench", e.what(), kUsage).c_str());
    return 2;
  }
  std::printf("dmp-bench: median of 7 batches, per call\n");
  {
    DmpParameters p;
    p.alpha_z = 50;
    p.n_basis = 100;
    const Trajectory demo =
        min_accel_trajectory(Eigen::Vector2d(-3, 2), Eigen::Vector2d(3, -2), Eigen::Vector2d(-1, 0),
                             Eigen::Vector2d(0, 0), 5.0, 0.001);
    report("learn 2-D, N 100, 5001 samples", per_call_ns(5, 7, [&] { DiscreteDmp dmp(p, demo); }));
    const DiscreteDmp dmp(p, demo);
    DiscreteDmpRollout rollout(dmp);
    report("step 2-D, N 100", per_call_ns(100000, 7, [&] {
             if (rollout.time() > 10.0) rollout.reset(dmp.demo_start(), dmp.demo_start_velocity());
             rollout.step(0.001);
           }));
    Obstacle obstacle;
    obstacle.position = Eigen::Vector2d(-0.5, 0);
    obstacle.velocity = Eigen::Vector2d(0, 0);
    Eigen::VectorXd C(2);
    report("step 2-D, N 100, with a dynamic-field obstacle", per_call_ns(100000, 7, [&] {
             if (rollout.time() > 10.0) rollout.reset(dmp.demo_start(), dmp.demo_start_velocity());
             obstacle_coupling(&obstacle, 1, rollout.position(), rollout.velocity(), C);
             rollout.step(0.001, C);
           }));
  }
  {
    DmpParameters p;
    p.alpha_z = 10;
    p.alpha_x = 0.5;
    p.n_basis = 1000;
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(7);
    const Trajectory demo = sine_trajectory(ones, ones / (2 * M_PI), Eigen::VectorXd::Zero(7),
                                            Eigen::VectorXd::Zero(7), 1.5 * M_PI, 0.001);
    report("learn 7-D, N 1000, 4713 samples", per_call_ns(3, 7, [&] { DiscreteDmp dmp(p, demo); }));
    const DiscreteDmp dmp(p, demo);
    DiscreteDmpRollout rollout(dmp);
    report("step 7-D, N 1000", per_call_ns(100000, 7, [&] {
             if (rollout.time() > 10.0) rollout.reset(dmp.demo_start(), dmp.demo_start_velocity());
             rollout.step(0.001);
           }));
  }
  {
    DmpParameters p;
    p.alpha_z = 20;
    p.alpha_x = 0.5;
    p.n_basis = 100;
    const Trajectory position =
        min_accel_trajectory(Eigen::Vector3d(0.4, -0.2, 0.8), Eigen::Vector3d(-0.2, 0.4, 1.0),
                             Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 10.0, 0.001);
    const OrientationTrajectory orientation = slerp_trajectory(
        Eigen::Quaterniond(0.68512454, -0.17494102, 0.68512454, -0.17494102).normalized(),
        Eigen::Quaterniond(0.9689, 0.2474, -0.1, 0.1).normalized(), 10.0, 0.001,
        SlerpTimeLaw::kCubic);
    report("learn 6-DOF, N 100, 10001 samples",
           per_call_ns(3, 7, [&] { PoseDmp dmp(p, position, orientation); }));
    const PoseDmp dmp(p, position, orientation);
    PoseDmpRollout rollout(dmp);
    report("step 6-DOF (position + quaternion), N 100", per_call_ns(100000, 7, [&] {
             if (rollout.time() > 20.0) {
               rollout.reset(Eigen::Vector3d(0.4, -0.2, 0.8), Eigen::Vector3d::Zero(),
                             dmp.orientation().demo_start(), Eigen::Vector3d::Zero());
             }
             rollout.step(0.001);
           }));
  }
  {
    const PlannerConfig config = load_planner_config(data_dir() + "/iiwa_6dof_obstacle.yaml");
    Planner planner(config);
    Eigen::VectorXd q = planner.start_configuration();
    Eigen::VectorXd dq = Eigen::VectorXd::Zero(7);
    for (int k = 0; k < 1000; ++k) planner.tick(q, dq);  // through the approach
    report("planner tick: 6-DOF DMP + obstacle + FK + Jacobian + DLS", per_call_ns(10000, 7, [&] {
             const PlannerOutput& out = planner.tick(q, dq);
             dq = out.joint_velocity;
             q += dq * planner.period();
           }));
  }
  return 0;
}
