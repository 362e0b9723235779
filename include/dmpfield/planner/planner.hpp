/// @file
/// The DMP planner's control tick: integrates the DMP with the obstacle coupling and turns the
/// desired motion of the control point into joint velocities (report 2.3, 3.2; EQUATIONS.md
/// "6-DOF DMP and Cartesian velocity control"). No LCM here: the dmp-planner process feeds it
/// measured joint states and publishes what it returns.
#pragma once

#include <cmath>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dmpfield/coupling/obstacle_set.hpp"
#include "dmpfield/dmp/discrete_dmp.hpp"
#include "dmpfield/dmp/pose_dmp.hpp"
#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/damped_pinv.hpp"
#include "dmpfield/kinematics/serial_chain.hpp"
#include "dmpfield/planner/arm_avoidance.hpp"
#include "dmpfield/planner/planner_dmp.hpp"
#include "dmpfield/planner/planner_settings.hpp"
#include "dmpfield/planner/planner_state.hpp"  // generated from lcmtypes/planner_state_t.lcm

namespace dmpfield {

// kHolding: the arm's state is unknown (no status for planner.status_timeout, see hold()); no
// motion is commanded until a status comes, then the motion resumes from the measured pose.

// What one tick computed. Vectors are sized at construction.
struct PlannerOutput {
  PlannerState state = PlannerState::kWaiting;
  const char* fault = "";          // static text, set with kFault and kHolding (the reason)
  Eigen::VectorXd joint_velocity;  // rad/s, N: the command (zero unless approaching/running)
  double phase = 1.0;
  double time = 0.0;                                           // s since the DMP started
  Eigen::Vector3d desired_position = Eigen::Vector3d::Zero();  // m, control point, world
  Eigen::Quaterniond desired_orientation = Eigen::Quaterniond::Identity();
  Eigen::Matrix<double, 6, 1> desired_velocity = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Vector3d measured_position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond measured_orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d coupling = Eigen::Vector3d::Zero();  // C added to the position DMP
  double min_clearance = INFINITY;      // m, control point to the nearest obstacle surface
  double goal_position_error = 0.0;     // m
  double goal_orientation_error = 0.0;  // rad; NaN in position mode (orientation not controlled)
  int num_obstacles = 0;
  bool velocity_scaled = false;  // the command was scaled down to the velocity limits
  bool limit_guarded = false;    // a component pushing into a joint limit was zeroed
  // Whole-arm avoidance, measured every tick at the measured joints (also when it is disabled):
  double arm_clearance = INFINITY;  // m, nearest link capsule to an obstacle surface
  int closest_link = -1;            // chain frame of that link, -1 without obstacles
  Eigen::VectorXd link_clearance;   // m, per chain frame (num_frames), +infinity without capsules
  int arm_constraints = 0;          // inequalities that changed this tick's command
  bool safety_override = false;     // the arm's safety overrode the flange task this tick
  double flange_deviation = 0.0;    // m, |desired - measured position| while running or done
};

class Planner {
 public:
  /// Takes the settings, the learned DMP of settings.mode (learn_planner_dmp), the robot's chain
  /// (base to the control frame) and the permanent obstacles (3-D, world frame, m; none in joint
  /// mode), and prepares every buffer. Reads no file. Throws std::invalid_argument when they do
  /// not fit each other (the DMP's mode or dimension, the start configuration, joint limits).
  Planner(const PlannerSettings& settings, PlannerDmp dmp, SerialChain chain,
          const std::vector<Obstacle>& obstacles = {});

  // One control tick at the fixed period 1 / rate: q and dq are the measured joint positions
  // and velocities (N, rad and rad/s, finite: the caller validates messages). The first tick
  // leaves kWaiting; without planner.start_configuration it also solves the start pose's inverse
  // kinematics seeded by q (at most 500 iterations). No allocation, no exception, no I/O.
  const PlannerOutput& tick(const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::Ref<const Eigen::VectorXd>& dq);

  // Instead of a tick when no valid status came for too long (the caller's clock decides, see
  // planner.status_timeout): the arm's pose is unknown, so the planner goes to kHolding (from
  // approaching, running or done; waiting and fault stay) with the static text reason, commands
  // zero velocity and advances its clock by one period. The next tick() resumes from the pose it
  // measures: once the DMP has started, always by re-entering it there (resume_from_measured);
  // before, by starting as on a first tick. No allocation.
  const PlannerOutput& hold(const char* reason);

  // A new goal for the control point during the motion (report 1.3): position (m, world) and,
  // in pose mode, optionally an orientation. kInvalidArgument in joint mode, for a non-finite
  // position or a non-unit orientation; nothing changes then.
  Status set_goal(const Eigen::Vector3d& position, const std::optional<Eigen::Quaterniond>& q);

  ObstacleSet& obstacles() { return obstacles_; }
  const ObstacleSet& obstacles() const { return obstacles_; }
  const Obstacle& obstacle_defaults() const { return settings_.obstacle_defaults; }
  const PlannerOutput& output() const { return out_; }
  const SerialChain& chain() const { return chain_; }
  double period() const { return dt_; }
  double clock() const { return clock_; }  // s since the first tick
  double tau() const;
  double status_timeout() const { return settings_.status_timeout; }  // s, planner.status_timeout
  // The joint configuration the approach moves to (N, rad).
  const Eigen::VectorXd& start_configuration() const { return q_start_; }

 private:
  void start_dmp(const Eigen::Ref<const Eigen::VectorXd>& q);
  // The first tick, and a resume before the DMP started: re-enters the DMP at the measured pose
  // when the arm is part-way along the demonstration, else approaches its start (or, with
  // planner.start measured, starts the DMP at the measured pose).
  void begin(const Eigen::Ref<const Eigen::VectorXd>& q);
  // The one mechanism for every resume and every start part-way: the DMP's state becomes the
  // measured pose at rest, at the DMP time of the demonstrated sample nearest to it (so its
  // forcing term continues from there), with the goal kept. The obstacle coupling acts from the
  // first step on, and the desired pose equals the measured one: no jump.
  void resume_from_measured(const Eigen::Ref<const Eigen::VectorXd>& q, int sample);
  // The demonstrated sample nearest to the measured control point (joint mode: to q), and its
  // distance (m; rad in joint mode).
  int nearest_demo_sample(const Eigen::Ref<const Eigen::VectorXd>& q, double* distance) const;
  void approach(const Eigen::Ref<const Eigen::VectorXd>& q,
                const Eigen::Ref<const Eigen::VectorXd>& dq);
  void run(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& dq);
  void measure(const Eigen::Ref<const Eigen::VectorXd>& q);
  // out_.coupling for the position DMP's state: every obstacle's field while the forcing gate is
  // open, then the moving obstacles' and the static ones' times the gate.
  void couple(const DiscreteDmpRollout& position);
  void cartesian_command(const Eigen::Ref<const Eigen::VectorXd>& q);
  void limit_command(const Eigen::Ref<const Eigen::VectorXd>& q);
  // True when `velocity` moves joint `joint` further into its limit margin.
  bool pushes_into_limit(const Eigen::Ref<const Eigen::VectorXd>& q, int joint,
                         double velocity) const;
  // Corrects the command so that every link keeps its distance (arm_avoidance), safety first.
  void avoid(const Eigen::Ref<const Eigen::VectorXd>& q);
  void fault(const char* reason);
  void compute_start_configuration(const Eigen::Ref<const Eigen::VectorXd>& seed);

  PlannerSettings settings_;
  SerialChain chain_;
  ChainData data_;
  DampedPinvWorkspace pinv_;
  int frame_;
  int n_;
  double dt_;
  double clock_ = 0.0;
  double timeout_;
  ObstacleSet obstacles_;
  ArmAvoidance arm_;

  std::shared_ptr<const PoseDmp> pose_dmp_;
  std::shared_ptr<const DiscreteDmp> dmp_;  // position (3) or joint (N) mode
  std::unique_ptr<PoseDmpRollout> pose_rollout_;
  std::unique_ptr<DiscreteDmpRollout> rollout_;
  double time_scale_;

  Eigen::MatrixXd demo_path_;   // demonstrated positions, one sample per row (joint mode: q)
  Eigen::VectorXd demo_times_;  // their DMP times (s since the DMP start)
  bool dmp_started_ = false;
  Eigen::VectorXd q_start_;  // approach target
  Eigen::VectorXd q_from_;   // approach start
  double approach_duration_ = 0.0;
  double approach_time_ = 0.0;
  long long settled_ticks_ = 0;  // consecutive ticks at the goal and at rest after tau
  Eigen::Vector3d goal_position_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond goal_orientation_ = Eigen::Quaterniond::Identity();

  Eigen::Matrix<double, 6, Eigen::Dynamic> J_;
  Eigen::Matrix<double, 6, 1> twist_;
  Eigen::VectorXd null_motion_;
  Eigen::VectorXd joint_error_;
  Eigen::VectorXd initial_position_;  // DMP start state (position or joint mode)
  Eigen::VectorXd initial_velocity_;
  std::vector<bool> blocked_;      // joints removed from the task at their limit (this tick)
  std::vector<bool> frozen_;       // joints the arm avoidance may not move (this tick)
  Eigen::VectorXd task_velocity_;  // the command before the arm avoidance
  Eigen::Vector3d velocity_3d_;
  Eigen::Vector3d static_coupling_ = Eigen::Vector3d::Zero();
  PlannerOutput out_;
};

}  // namespace dmpfield
