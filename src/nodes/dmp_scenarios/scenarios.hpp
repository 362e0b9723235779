// SPDX-License-Identifier: BSD-3-Clause
// dmp-scenarios (issue 17): seeded random obstacle scenarios in families, every coupling method
// (FieldType) on every scenario, in process: offline DMP rollouts for the 2-D and 3-D families and
// the planner's kinematic closed loop (arm avoidance on) for the iiwa family. Per family and
// method: outcome rates, clearances, path length, acceleration and time per rollout. A benchmark,
// not a test: it measures and prints, it asserts nothing about the scores.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dmpfield/coupling/obstacle_field.hpp"

namespace dmpfield::scenarios {

// The families, in the order they run and print.
enum class Family { kOne, kMulti, k3d, kMoving, kTrap, kIiwa };
const char* to_string(Family family);  // "one", "multi", "3d", "moving", "trap", "iiwa"
const std::vector<Family>& all_families();
const std::vector<FieldType>& all_methods();

struct Options {
  long long count = 1000;  // scenarios generated per family (before exclusions)
  std::uint64_t seed = 1;
  std::vector<Family> families = all_families();
  std::vector<FieldType> methods = all_methods();
  bool json = false;
  std::string sweep_key;             // empty: no sweep
  std::vector<double> sweep_values;  // with sweep_key
  std::string iiwa_config;           // the iiwa family's planner file (iiwa_6dof.yaml)
  bool diagnose = false;  // iiwa: a line per run not reached, its class, and counts per class
  int detour = -1;        // iiwa: planner.arm_detour.enabled 1 or 0; -1: the file's
};

// The Obstacle members --sweep can set ("lambda", "beta", ...); false for an unknown key.
bool set_parameter(Obstacle& obstacle, const std::string& key, double value);
std::vector<std::string> sweep_keys();

// One family x method over every kept scenario.
struct Cell {
  FieldType method = FieldType::kDynamic;
  long long runs = 0;
  long long reached = 0, collided = 0, stalled = 0, timeout = 0, error = 0;
  long long goal_blocked = 0;            // of the stalled: the goal was inside an obstacle
  std::vector<double> min_clearance;     // m, per run (nearest surface over the run)
  std::vector<double> path_ratio;        // per run: path length / the demonstration's
  std::vector<double> max_acceleration;  // m/s^2, per run: largest |d2y/dt2|
  double seconds = 0.0;                  // wall clock of all runs
  // --diagnose (iiwa): runs not reached per class: the goal pose collides for every
  // configuration of its self-motion, or keeps a link inside the safety distance; the DMP held
  // short by its field; on the arm's detour at 2 tau; no detour found; a link held by its
  // constraint; a joint limit; other (scenarios.cpp's Diagnosis, in that order).
  long long diagnosis[8] = {0, 0, 0, 0, 0, 0, 0, 0};
};

// Why a scenario was left out, in the order the checks run (the first that holds counts): the
// control point's start or goal inside an obstacle; a link inside one at the start configuration
// (iiwa); the goal pose held only with a link inside one (iiwa, every configuration of its
// self-motion); or only with a link inside the arm avoidance's safety distance d_s of one (iiwa:
// the goal inside an obstacle's surface plus the safety margin, issue 17's blocked goal).
enum class Exclusion { kEndpointInside, kStartCollides, kGoalPoseCollides, kGoalPoseInMargin };
inline constexpr int kExclusions = 4;
const char* to_string(Exclusion reason);  // "start_or_goal_inside", ..., "goal_pose_in_margin"

struct FamilyResult {
  Family family = Family::kOne;
  long long generated = 0;
  long long excluded = 0;                             // left out, all reasons
  long long excluded_by[kExclusions] = {0, 0, 0, 0};  // per Exclusion
  std::vector<Cell> cells;                            // one per method, in Options::methods order
  std::uint64_t fingerprint = 0;                      // hash of the kept scenarios' obstacles
  std::string diagnosis;  // --diagnose: the lines of the runs not reached
};

// The exact head-on case of family "one" (its scenario 0): the demonstration's path, the
// obstacle and each method's path (x, y pairs every 10th step).
struct HeadOn {
  bool present = false;
  std::vector<double> demo;  // x0, y0, x1, y1, ...
  double obstacle_x = 0.0, obstacle_y = 0.0, obstacle_radius = 0.0;
  std::vector<FieldType> methods;
  std::vector<std::vector<double>> paths;
  std::vector<std::string> outcomes;
};

struct Run {
  double sweep_value = 0.0;  // with a sweep
  std::vector<FamilyResult> families;
};

struct Report {
  Options options;
  std::vector<Run> runs;  // one, or one per sweep value
  HeadOn head_on;
};

// Runs the benchmark. Throws std::invalid_argument for a bad sweep value (naming key and value)
// and std::runtime_error / ConfigError when the iiwa family's file cannot be read.
Report run(const Options& options);

// The whole report as one line of JSON; with timing = false the wall-clock times are left out
// (then the same seed gives the same text).
std::string to_json(const Report& report, bool timing = true);
// The table for people, with the parameters each method ran with.
std::string to_table(const Report& report);

// The command line: exit code 0, 1 (a failure while running) or 2 (bad arguments: one line and
// the usage on stderr).
int main(int argc, const char* const* argv);

}  // namespace dmpfield::scenarios
