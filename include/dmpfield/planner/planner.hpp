/// @file
/// The DMP planner's control tick: integrates the DMP with the obstacle coupling and turns the
/// desired motion of the control point into joint velocities (report 2.3, 3.2; EQUATIONS.md
/// "6-DOF DMP and Cartesian velocity control"). What differs between the control modes is a
/// PlannerTask (planner_task.hpp: PoseTask, PositionTask, JointTask); the Planner runs the states
/// around it (waiting, the approach of approach_profile.hpp, running, done, hold and resume),
/// the whole-arm avoidance and the limits on the command. No LCM and no file reading here: the
/// dmp-planner process feeds it measured joint states and publishes what it returns.
/// Frames: world = the chain's base link; the control point is settings.tool_offset in the
/// chain's tip frame. Units: m, rad, s.
#pragma once

#include <cmath>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dmpfield/coupling/obstacle_set.hpp"
#include "dmpfield/dmp/status.hpp"
#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/serial_chain.hpp"
#include "dmpfield/planner/approach_profile.hpp"
#include "dmpfield/planner/arm_avoidance.hpp"
#include "dmpfield/planner/planner_dmp.hpp"
#include "dmpfield/planner/planner_settings.hpp"
#include "dmpfield/planner/planner_state.hpp"  // generated from lcmtypes/planner_state_t.lcm

namespace dmpfield {

// kHolding: the arm's state is unknown (no status for planner.status_timeout, see hold()); no
// motion is commanded until a status comes, then the motion resumes from the measured pose.

/// What one tick computed (Planner::tick, hold). Vectors are sized at construction; positions
/// in the world frame (m), orientations as unit quaternions, velocities in rad/s, m/s, rad/s.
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

class PlannerTask;

class Planner {
 public:
  /// Takes the settings, the learned DMP of settings.mode (learn_planner_dmp), the robot's chain
  /// (base to the control frame) and the permanent obstacles (3-D, world frame, m; none in joint
  /// mode), and prepares every buffer. Reads no file. Throws std::invalid_argument when they do
  /// not fit each other (the DMP's mode or dimension, the start configuration, joint limits).
  Planner(const PlannerSettings& settings, PlannerDmp dmp, SerialChain chain,
          const std::vector<Obstacle>& obstacles = {});
  ~Planner();
  /// Not copied or moved: the task refers to the settings, the chain and its workspace.
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;

  /// One control tick at the fixed period 1 / rate: q and dq are the measured joint positions
  /// and velocities (N, rad and rad/s, finite: the caller validates messages). The first tick
  /// leaves kWaiting; without planner.start_configuration it also solves the start pose's inverse
  /// kinematics seeded by q (at most 500 iterations). No allocation, no exception, no I/O.
  const PlannerOutput& tick(const Eigen::Ref<const Eigen::VectorXd>& q,
                            const Eigen::Ref<const Eigen::VectorXd>& dq);

  /// Instead of a tick when no valid status came for too long (the caller's clock decides, see
  /// planner.status_timeout): the arm's pose is unknown, so the planner goes to kHolding (from
  /// approaching, running or done; waiting and fault stay) with the static text reason, commands
  /// zero velocity and advances its clock by one period. The next tick() resumes from the pose it
  /// measures: once the DMP has started, always by re-entering it there (resume_from_measured);
  /// before, by starting as on a first tick. No allocation.
  const PlannerOutput& hold(const char* reason);

  /// A new goal for the control point during the motion (report 1.3): position (m, world) and,
  /// in pose mode, optionally an orientation. kInvalidArgument in joint mode, for a non-finite
  /// position or a non-unit orientation; nothing changes then. No allocation.
  Status set_goal(const Eigen::Vector3d& position, const std::optional<Eigen::Quaterniond>& q);

  ObstacleSet& obstacles() { return obstacles_; }
  const ObstacleSet& obstacles() const { return obstacles_; }
  const Obstacle& obstacle_defaults() const { return settings_.obstacle_defaults; }
  const PlannerOutput& output() const { return out_; }
  const SerialChain& chain() const { return chain_; }
  double period() const { return dt_; }                               ///< s, 1 / planner.rate
  double clock() const { return clock_; }                             ///< s since the first tick
  double tau() const;                                                 ///< s, the DMP's duration tau
  double status_timeout() const { return settings_.status_timeout; }  ///< s
  /// The joint configuration the approach moves to (N, rad).
  const Eigen::VectorXd& start_configuration() const;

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
  void approach(const Eigen::Ref<const Eigen::VectorXd>& q,
                const Eigen::Ref<const Eigen::VectorXd>& dq);
  void run(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& dq);
  void measure(const Eigen::Ref<const Eigen::VectorXd>& q);
  void limit_command(const Eigen::Ref<const Eigen::VectorXd>& q);
  bool pushes_into_limit(const Eigen::Ref<const Eigen::VectorXd>& q, int joint,
                         double velocity) const;
  // Corrects the command so that every link keeps its distance (arm_avoidance), safety first.
  void avoid(const Eigen::Ref<const Eigen::VectorXd>& q);
  void fault(const char* reason);
  void solve_start_configuration(const Eigen::Ref<const Eigen::VectorXd>& seed);

  const PlannerSettings settings_;
  const SerialChain chain_;
  ChainData data_;  // FK, the Jacobian (J) and its pseudo-inverse (pinv) of the tick
  const int frame_;
  const int n_;
  const double dt_;
  double clock_ = 0.0;
  double timeout_;
  ObstacleSet obstacles_;
  ArmAvoidance arm_;
  std::unique_ptr<PlannerTask> task_;
  ApproachProfile approach_;

  bool dmp_started_ = false;
  long long settled_ticks_ = 0;    // consecutive ticks at the goal and at rest after tau
  std::vector<bool> frozen_;       // joints the arm avoidance may not move (this tick)
  Eigen::VectorXd task_velocity_;  // the command before the arm avoidance
  PlannerOutput out_;
};

}  // namespace dmpfield
