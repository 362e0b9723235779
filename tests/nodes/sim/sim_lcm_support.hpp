// SPDX-License-Identifier: BSD-3-Clause
// Shared set-up of the iiwa-sim process tests (sim_lcm_test.cpp, sim_lcm_obstacles_test.cpp):
// the test's side of the LCM link (SimClient), starting iiwa-sim, and the iiwa 14's start pose
// and limits they check against.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "iiwa_start.hpp"
#include "lcm_test_support.hpp"
#include "process.hpp"
#include "test_support.hpp"

namespace dmpfield::test {

inline constexpr int kJoints = 7;
inline constexpr double kDt = 1e-3;  // s, physics_rate 1000 Hz
// config/sim.yaml's initial_q (rad).
inline const std::vector<double> kInitialQ(kIiwaStartQ.begin(), kIiwaStartQ.end());
// iiwa 14 limits (docs/iiwa.md): joint 1 speed (rad/s), joint 7 upper position (rad).
inline constexpr double kJoint1Speed = 1.48353;
inline constexpr double kJoint7Upper = 3.05433;
// The origin of iiwa_link_4 at kInitialQ (m, world), a point on the arm.
inline const std::array<double, 3> kOnTheArm = {-0.014669, 0.075563, 0.772886};

// The test's side of the LCM link, plus driving the lockstep simulator.
class SimClient : public LcmTestBus {
 public:
  // Answers the current status with v, n times; log gets every status received.
  void drive(const std::vector<double>& v, int n, std::vector<iiwa_status_t>* log = nullptr) {
    for (int i = 0; i < n; ++i) {
      command(v, status().utime);
      assert_true(next_status());
      if (log != nullptr) log->push_back(status());
    }
  }
};

inline std::vector<double> zeros() { return std::vector<double>(kJoints, 0.0); }

// Starts iiwa-sim in lockstep with extra config lines; the client subscribed before, so the
// first status (sim time 0) is not missed.
inline ChildProcess start_sim(const std::string& extra_config, bool lockstep = true) {
  std::vector<std::string> args = {"--config", sim_config(extra_config)};
  if (lockstep) args.push_back("--lockstep");
  return ChildProcess("iiwa-sim", args, false);
}

}  // namespace dmpfield::test
