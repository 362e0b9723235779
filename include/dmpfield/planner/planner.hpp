// SPDX-License-Identifier: BSD-3-Clause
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
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dmpfield/coupling/obstacle_set.hpp"
#include "dmpfield/coupling/progress.hpp"
#include "dmpfield/dmp/status.hpp"
#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/serial_chain.hpp"
#include "dmpfield/planner/approach_profile.hpp"
#include "dmpfield/planner/arm_avoidance.hpp"
#include "dmpfield/planner/planner_dmp.hpp"
#include "dmpfield/planner/planner_settings.hpp"
#include "dmpfield/planner/planner_state.hpp"  // generated from lcmtypes/planner_state_t.lcm

namespace dmpfield {

/// What one tick computed (Planner::tick, hold). Vectors are sized at construction; positions
/// in the world frame (m), orientations as unit quaternions, velocities in rad/s, m/s, rad/s.
struct PlannerOutput {
  /// The planner's state (PlannerState, generated from lcmtypes/planner_state_t.lcm). kHolding:
  /// the arm's state is unknown (no status for planner.status_timeout, see Planner::hold()); no
  /// motion is commanded until a status comes, then the motion resumes from the measured pose.
  PlannerState state = PlannerState::kWaiting;
  /// The reason with kFault and kHolding (static text), kStalled and kGoalBlocked (the Planner's
  /// buffer, written when the state began: valid while the Planner lives, until its next change
  /// of state); else "".
  const char* fault = "";
  /// rad/s, N: the command (zero unless approaching, running or done), within the velocity and
  /// joint limits.
  Eigen::VectorXd joint_velocity;
  /// The DMP's phase x (1 at its start, decaying toward 0); a rhythmic DMP's phi / (2 pi), the
  /// fraction of its cycle in [0, 1).
  double phase = 1.0;
  /// The phase stopping factor s >= 1 of this tick's DMP step (planner.phase_stopping; 1: off or
  /// no lag): the DMP ran at 1/s of its speed, its phase rate -alpha_x x / (s tau).
  double phase_slowdown = 1.0;
  /// s, DMP time since the DMP started (a resume re-enters part-way; a rhythmic DMP's restarts
  /// at 0 on a resume).
  double time = 0.0;
  Eigen::Vector3d desired_position = Eigen::Vector3d::Zero();  ///< m, control point, world
  /// The control frame's desired orientation (world); the measured one in position mode.
  Eigen::Quaterniond desired_orientation = Eigen::Quaterniond::Identity();
  /// Desired twist [v; w] of the control point (m/s, rad/s, world); w = 0 in position mode.
  Eigen::Matrix<double, 6, 1> desired_velocity = Eigen::Matrix<double, 6, 1>::Zero();
  /// m, the control point at the measured q, world.
  Eigen::Vector3d measured_position = Eigen::Vector3d::Zero();
  /// The control frame's orientation at the measured q, world.
  Eigen::Quaterniond measured_orientation = Eigen::Quaterniond::Identity();
  /// C added to the position DMP (EQUATIONS.md; 0 in joint mode).
  Eigen::Vector3d coupling = Eigen::Vector3d::Zero();
  /// m, control point to the nearest obstacle surface (true radii); +infinity without obstacles.
  double min_clearance = INFINITY;
  double goal_position_error = 0.0;  ///< m, |goal - measured position| of the control point
  /// rad, angle between the goal and the measured orientation; NaN in position mode (orientation
  /// not controlled).
  double goal_orientation_error = 0.0;
  int num_obstacles = 0;         ///< obstacles held (permanent and live) at this tick
  bool velocity_scaled = false;  ///< the command was scaled down to the velocity limits
  bool limit_guarded = false;    ///< a component pushing into a joint limit was zeroed
  /// Whole-arm avoidance, measured every tick at the measured joints (also when it is disabled):
  /// m, nearest link capsule to an obstacle surface (+infinity without obstacles or capsules).
  double arm_clearance = INFINITY;
  int closest_link = -1;  ///< chain frame of that link, -1 without obstacles
  /// m, per chain frame (num_frames), +infinity without capsules.
  Eigen::VectorXd link_clearance;
  int arm_constraints = 0;       ///< inequalities that changed this tick's command
  bool safety_override = false;  ///< the arm's safety overrode the flange task this tick
  /// m, |desired - measured position| while running or done (0 while approaching).
  double flange_deviation = 0.0;
  /// A stall or a blocked goal happened since the DMP (re)started: from then on the obstacles'
  /// field acts in full after tau too (the forcing gate no longer closes the field of obstacles
  /// at rest; EQUATIONS.md, "Motion that settles"), so that the DMP is not let through them.
  bool field_held = false;
  /// The arm follows a detour (planner.arm_detour; EQUATIONS.md, "The arm's detour"): a joint
  /// path round the obstacles to the goal pose, after a stall with the DMP at its goal.
  bool detour = false;
};

class PlannerTask;

/// The planner of one chain and one learned DMP: construct at start-up (allocates, may throw),
/// then call tick() (or hold()) once per period from the control loop (no allocation, no
/// exception, no I/O). Not thread-safe: one thread ticks it and edits obstacles() between ticks.
class Planner {
 public:
  /// Takes the settings, the learned DMP of settings.mode (learn_planner_dmp), the robot's chain
  /// (base to the control frame) and the permanent obstacles (3-D, world frame, m; none in joint
  /// mode), and prepares every buffer. Reads no file. Throws std::invalid_argument when they do
  /// not fit each other (the DMP's mode or dimension, the start configuration, joint limits).
  Planner(const PlannerSettings& settings, PlannerDmp dmp, SerialChain chain,
          const std::vector<Obstacle>& obstacles = {});
  ~Planner();  ///< defined where PlannerTask is complete
  /// Not copied or moved: the task refers to the settings, the chain and its workspace.
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;  ///< not assigned either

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
  /// in pose mode, optionally an orientation. A rhythmic DMP takes the position as its new
  /// anchor (filtered: no step) and refuses an orientation (the held one stays). kInvalidArgument
  /// in joint mode, for a non-finite position or a non-unit orientation; nothing changes then. No
  /// allocation.
  Status set_goal(const Eigen::Vector3d& position, const std::optional<Eigen::Quaterniond>& q);

  /// Rhythmic DMPs (PlannerDmp::rhythmic): ends the motion at the anchor, at rest. The
  /// amplitude is filtered to 0 (no step in the command; EQUATIONS.md, "The planner's rhythmic
  /// task"), the DMP converges to its anchor, and the planner reports kDone once the control
  /// point is within goal_tolerance_position of the anchor at rest for settle_time. Also before
  /// the DMP started (it then starts and converges). kInvalidArgument for a discrete DMP (it
  /// ends at its goal). No allocation. planner.cycles calls it after that many cycles.
  Status stop();
  /// Rhythmic DMPs: a new amplitude factor r (finite, >= 0; 1: the demonstration's), reached
  /// through the rollout's filter (no step). kInvalidArgument for a discrete DMP, a bad value or
  /// after stop(). The anchor changes with set_goal (position only). No allocation.
  Status set_amplitude(double amplitude);
  /// Rhythmic DMPs: the cycles run (whole and partial) since the DMP started; 0 otherwise.
  double cycles() const;

  /// planner.arm_detour: the detour the planner waits for (kStalled, the arm held while the DMP
  /// waits at its goal), or nullptr when it waits for none. Whoever plans it (ArmDetour::plan:
  /// the dmp-planner process's worker thread, a kinematic loop between ticks) hands the result to
  /// deliver_detour(). Valid until the next tick.
  const DetourRequest* detour_request() const;
  /// Takes a detour planned for detour_request() (between ticks; the path is copied into
  /// preallocated storage, no allocation): the arm follows it from the next tick on, in joint
  /// space, each edge a quintic blend, with the arm avoidance still on. A result whose id is not
  /// the pending request's (the goal changed, the planner held or resumed since) is ignored, and
  /// so is one for a planner no longer stalled. A result without a path is reported in the stall's
  /// reason, and no other detour is asked for until the DMP restarts. kInvalidArgument for a path
  /// that does not start at the request's q or has more than kMaxDetourPoints entries.
  Status deliver_detour(const DetourResult& result);
  /// Plans the pending detour here, with the Planner's own ArmDetour, and delivers it. Allocates
  /// and takes milliseconds: for kinematic loops and tests between ticks, never a control loop.
  void plan_detour_now();
  static constexpr int kMaxDetourPoints = 256;  ///< configurations of a detour, at most

  /// The permanent and live obstacles (3-D, world frame, m) the next tick uses; the caller adds,
  /// updates and removes live ones between ticks, with times on clock().
  ObstacleSet& obstacles() { return obstacles_; }
  const ObstacleSet& obstacles() const { return obstacles_; }  ///< as above, read only
  /// planner.obstacle_defaults: the field and gains given to a live obstacle.
  const Obstacle& obstacle_defaults() const { return settings_.obstacle_defaults; }
  const PlannerOutput& output() const { return out_; }  ///< what the last tick or hold returned
  const SerialChain& chain() const { return chain_; }   ///< the Planner's copy of the chain
  /// The whole-arm avoidance the tick uses (tests switch its reference path with it).
  ArmAvoidance& arm_avoidance() { return arm_; }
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
  // The stall check of a running DMP (after its step): enters kStalled (the DMP's mean speed
  // below stall_speed for stall_time away from the goal) or kGoalBlocked (the goal inside a field
  // obstacle) with the reason, and leaves them for kRunning once the DMP moves again or the goal
  // is free. Position and pose modes; no allocation.
  void check_progress(const Eigen::Ref<const Eigen::VectorXd>& q);
  // The goal blocked for the body rigid with the control frame (pose mode, arm avoidance on):
  // some capsule of tip_body_ at the goal pose closer to an obstacle than the arm avoidance lets a
  // link come, by more than the goal tolerances allow for. Then true, and with describe the reason
  // in reason_. No allocation.
  bool goal_pose_blocked(bool describe);
  void restart_progress();  // both stall checks from now on
  // While the DMP waits at its goal: true once the arm has come no nearer to the goal by
  // stall_radius_ for stall_time_ (and is outside the goal tolerance). No allocation.
  bool arm_without_progress(const Eigen::Vector3d& goal);
  // planner.arm_detour: asks for a detour (fills detour_request_) when the arm stalls with the
  // DMP at its goal; follow_detour commands the path, one blend per edge.
  void request_detour(const Eigen::Ref<const Eigen::VectorXd>& q);
  void follow_detour(const Eigen::Ref<const Eigen::VectorXd>& q);
  void clear_detour();
  void forget_detours();  // clear_detour, and the attempts and the refusal counted again
  static constexpr double kDetourLag = 0.1;  // rad: the arm this far behind its detour is held
  // The id (ObstacleSet::id) of the k-th gathered obstacle.
  int gathered_id(int k) const;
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
  long long settled_ticks_ = 0;              // consecutive ticks at the goal and at rest after tau
  std::optional<ProgressMonitor> progress_;  // the stall check; none in joint mode
  // The same check on the measured control point: the DMP moves on (or has arrived) while the
  // arm does not follow (held by its avoidance or a joint limit).
  std::optional<ProgressMonitor> arm_progress_;
  bool arm_stall_ = false;    // the current stall is the arm's (arm_progress_), not the DMP's
  double paused_time_ = 0.0;  // s spent stalled or blocked (not counted to timeout_)
  // s: the DMP time the run started at plus the real time since (equal to the DMP's time
  // without phase stopping); the stall check and the timeout run on it.
  double run_time_ = 0.0;
  double stall_goal_distance_ = 0.0;     // m, the DMP's goal distance when the stall was detected
  double stall_exit_ = 0.0;              // m, progress that ends a stall: max(10 stall_speed
                                         // stall_time, goal tolerance)
  double stall_goal_tolerance_ = 0.0;    // m, the stall check's goal tolerance
  double stall_radius_ = 0.0;            // m, stall_speed stall_time
  double stall_time_ = 0.0;              // s
  double arm_best_distance_ = INFINITY;  // m, the arm's nearest to the goal since its progress
  double arm_progress_time_ = 0.0;       // s of run time when it last made progress
  char reason_[256] = "";                // the reason of kStalled and kGoalBlocked
  // The goal last found free (outside every obstacle, its pose clear of them; check_progress):
  // for this obstacle revision and goal pose. Found blocked, it is checked again at every tick.
  bool goal_free_ = false;
  std::uint64_t goal_free_revision_ = 0;
  Eigen::Vector3d goal_free_position_ = Eigen::Vector3d::Zero();
  Eigen::Vector4d goal_free_orientation_ = Eigen::Vector4d::Zero();
  // The links no joint moves relative to the control frame (the iiwa's link 7 and the flange):
  // their capsules in the tip frame, fixed by the goal pose; none in position and joint modes and
  // with the arm avoidance off. tip_body_reach_: m, the furthest point of them from the control
  // point (the lever of the goal's orientation tolerance).
  std::vector<LinkCapsule> tip_body_;
  double tip_body_reach_ = 0.0;
  // planner.arm_detour: the request (preallocated), whether the planner waits for it, the
  // detours asked for since the DMP (re)started, and the path being followed (its configurations
  // as columns, the edge whose blend detour_edge_profile_ runs).
  DetourRequest detour_request_;
  bool detour_pending_ = false;
  int detour_attempts_ = 0;
  bool detour_refused_ = false;  // a detour was not found: none is asked for until a restart
  Eigen::MatrixXd detour_path_;
  int detour_points_ = 0;
  int detour_edge_ = 0;
  ApproachProfile detour_edge_profile_;
  std::unique_ptr<ArmDetour> detour_planner_;  // plan_detour_now's
  std::vector<bool> frozen_;                   // joints the arm avoidance may not move (this tick)
  Eigen::VectorXd task_velocity_;              // the command before the arm avoidance
  PlannerOutput out_;
};

}  // namespace dmpfield
