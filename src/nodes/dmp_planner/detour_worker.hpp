// SPDX-License-Identifier: BSD-3-Clause
// planner.arm_detour in the dmp-planner process: the detour is planned on a worker thread, so
// that the control loop never waits for it. The loop offers the Planner's request and collects
// the result between ticks, each with a try_lock (never blocking); while the worker plans, the
// planner stays stalled and the arm holds.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>

#include "common/async_log.hpp"
#include "dmpfield/planner/arm_detour.hpp"
#include "dmpfield/planner/planner.hpp"
#include "dmpfield/planner/planner_settings.hpp"

namespace dmpfield::planner_node {

class DetourWorker {
 public:
  // No thread unless settings.arm_detour.enabled. The worker's ArmDetour plans on `chain` (the
  // Planner's copy, which outlives the worker).
  DetourWorker(const SerialChain& chain, const PlannerSettings& settings, nodes::AsyncLog& log);
  ~DetourWorker();  // stops the thread (a plan under way finishes first)
  DetourWorker(const DetourWorker&) = delete;
  DetourWorker& operator=(const DetourWorker&) = delete;

  // Between ticks: hands a new request of the planner to the idle worker, and a finished result
  // to the planner. Never blocks (try_lock; otherwise it tries again after the next tick); copies
  // into storage sized at construction.
  void exchange(Planner& planner);

 private:
  void work();

  nodes::AsyncLog& log_;
  std::unique_ptr<ArmDetour> detour_;
  std::mutex mutex_;
  std::condition_variable wake_;
  DetourRequest request_;  // guarded by mutex_
  DetourResult result_;    // guarded by mutex_
  bool has_request_ = false;
  bool has_result_ = false;
  bool stop_ = false;
  std::int64_t offered_ = 0;  // the last request id handed over (loop thread only)
  std::thread thread_;
};

}  // namespace dmpfield::planner_node
