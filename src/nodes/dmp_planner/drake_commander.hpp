// SPDX-License-Identifier: BSD-3-Clause
// dmp-planner --protocol drake: Drake's iiwa protocol from the planner's side. Each
// drake.lcmt_iiwa_status (every 5 ms) is answered by one lcmt_iiwa_command of joint positions.
//
// The commanded position starts at the measured one (the first status, and again after a gap in
// the status: motion resumes from the measured pose) and then integrates the planner's
// joint-velocity commands, tick by tick (the DMP keeps its own fixed rate: a status period holds
// several planner ticks). Each command is then limited, joint by joint, to one status period of
// the velocity limits from the last command and to the joint limits minus 1 degree (the margin
// drake-iiwa-driver keeps); a limited joint also limits the integrated position, so the next
// command starts from what was sent.
//
// Nothing here allocates after construction.
#pragma once

#include <Eigen/Core>

namespace dmpfield::planner_node {

class DrakeCommander {
 public:
  // Joint limits (rad) and velocity limits (rad/s), one entry per joint; status_period in s.
  DrakeCommander(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                 const Eigen::VectorXd& velocity_limits, double status_period);

  // (Re)starts the commanded position at the measured q.
  void restart(const Eigen::VectorXd& measured);
  bool started() const { return started_; }

  // Adds one planner tick's joint velocities v (rad/s) over dt (s) to the commanded position.
  void integrate(const Eigen::VectorXd& v, double dt);

  // The command answering this status into joint_position (num_joints entries): the integrated
  // position limited as described above. It becomes the last command. Returns the number of
  // joints that were limited.
  int finish(double* joint_position);

  const Eigen::VectorXd& last_command() const { return last_; }

 private:
  Eigen::VectorXd lower_;  // rad, limits minus the margin
  Eigen::VectorXd upper_;
  Eigen::VectorXd max_step_;  // rad, velocity limits times the status period
  Eigen::VectorXd position_;  // rad, integrated
  Eigen::VectorXd last_;      // rad, the last command sent
  bool started_ = false;
};

}  // namespace dmpfield::planner_node
