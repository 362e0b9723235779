// SPDX-License-Identifier: BSD-3-Clause
#include "dmp_planner/detour_worker.hpp"

#include <chrono>
#include <utility>

#include "dmpfield/coupling/obstacle_set.hpp"

namespace dmpfield::planner_node {

DetourWorker::DetourWorker(const SerialChain& chain, const PlannerSettings& settings,
                           nodes::AsyncLog& log)
    : log_(log) {
  if (!settings.arm_detour.enabled) return;
  detour_ = std::make_unique<ArmDetour>(chain, settings.arm_detour,
                                        settings.arm_avoidance.safety_distance,
                                        settings.tool_offset, settings.joint_limit_margin);
  request_.q = Eigen::VectorXd::Zero(chain.num_joints());
  request_.obstacles.reserve(ObstacleSet::kCapacity);
  thread_ = std::thread([this] { work(); });
}

DetourWorker::~DetourWorker() {
  if (!thread_.joinable()) return;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

void DetourWorker::exchange(Planner& planner) {
  if (!detour_) return;
  std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return;
  if (has_result_) {
    has_result_ = false;
    const Status status = planner.deliver_detour(result_);
    if (status != Status::kOk) {
      log_.print(stderr, "dmp-planner: detour %lld refused by the planner (bad path)\n",
                 static_cast<long long>(result_.id));
    }
  }
  const DetourRequest* request = planner.detour_request();
  if (request != nullptr && request->id != offered_ && !has_request_) {
    request_.id = request->id;
    request_.q = request->q;
    request_.goal = request->goal;
    request_.obstacles.assign(request->obstacles.begin(), request->obstacles.end());
    has_request_ = true;
    offered_ = request->id;
    lock.unlock();
    wake_.notify_one();
  }
}

void DetourWorker::work() {
  DetourRequest request;
  request.obstacles.reserve(ObstacleSet::kCapacity);
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || has_request_; });
      if (stop_) return;
      request = request_;
      has_request_ = false;
    }
    const auto start = std::chrono::steady_clock::now();
    DetourResult result = detour_->plan(request);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (result.found) {
      log_.print(stdout,
                 "dmp-planner: detour %lld planned in %.1f ms: %zu configurations, link "
                 "clearance %.3f m, %d samples, %d goal configurations\n",
                 static_cast<long long>(result.id), ms, result.path.size(), result.clearance,
                 result.samples, result.goal_configurations);
    } else {
      log_.print(stdout, "dmp-planner: detour %lld not found in %.1f ms: %s\n",
                 static_cast<long long>(result.id), ms, result.reason.c_str());
    }
    const std::lock_guard<std::mutex> lock(mutex_);
    result_ = std::move(result);
    has_result_ = true;
  }
}

}  // namespace dmpfield::planner_node
