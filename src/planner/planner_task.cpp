// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/planner/planner_task.hpp"

#include <cmath>
#include <stdexcept>

#include "dmpfield/planner/cartesian_task.hpp"
#include "dmpfield/planner/joint_task.hpp"
#include "dmpfield/planner/rhythmic_task.hpp"

namespace dmpfield {

PlannerTask::PlannerTask(const PlannerSettings& settings, const SerialChain& chain, ChainData& data,
                         const PlannerDmp& dmp, bool controls_orientation)
    : settings_(settings),
      chain_(chain),
      data_(data),
      frame_(chain.tip_frame()),
      n_(chain.num_joints()),
      time_scale_(dmp.time_scale),
      controls_orientation_(controls_orientation),
      q_start_(Eigen::VectorXd::Zero(chain.num_joints())),
      blocked_(chain.num_joints(), false) {
  if (dmp.path.rows() < 1 || dmp.path.rows() != dmp.times.size()) {
    throw std::invalid_argument("PlannerDmp: the demonstrated path and its times do not match");
  }
  // The demonstrated path, for resuming part-way: DMP time = time_scale * demonstration time.
  path_ = dmp.path;
  times_ = time_scale_ * (dmp.times.array() - dmp.times[0]).matrix();
}

int PlannerTask::nearest_sample(const Eigen::Ref<const Eigen::VectorXd>& q,
                                const Eigen::Vector3d& measured_position, double* distance) const {
  const bool joint = settings_.mode == ControlMode::kJoint;
  int nearest = 0;
  double best = INFINITY;
  for (int k = 0; k < path_.rows(); ++k) {
    double d2 = 0.0;
    for (int d = 0; d < path_.cols(); ++d) {
      const double e = path_(k, d) - (joint ? q[d] : measured_position[d]);
      d2 += e * e;
    }
    if (d2 < best) {
      best = d2;
      nearest = k;
    }
  }
  *distance = std::sqrt(best);
  return nearest;
}

std::unique_ptr<PlannerTask> make_planner_task(const PlannerSettings& settings,
                                               const SerialChain& chain, ChainData& data,
                                               const PlannerDmp& dmp) {
  if (dmp.rhythmic) return std::make_unique<RhythmicTask>(settings, chain, data, dmp);
  switch (settings.mode) {
    case ControlMode::kPose:
      return std::make_unique<PoseTask>(settings, chain, data, dmp);
    case ControlMode::kPosition:
      return std::make_unique<PositionTask>(settings, chain, data, dmp);
    case ControlMode::kJoint:
      return std::make_unique<JointTask>(settings, chain, data, dmp);
  }
  throw std::invalid_argument("planner.mode: unknown control mode");
}

}  // namespace dmpfield
