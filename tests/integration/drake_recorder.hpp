// SPDX-License-Identifier: BSD-3-Clause
// The bus side of the drake-protocol integration tests (drake_loop_test.cpp, drake_bus_test.cpp):
// a Recorder that decodes one system's status, commands and PLANNER_STATE into a Record, and the
// simulator and planner processes of one run (tools/drake-sim or iiwa-sim, dmp-planner) on given
// channels.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "dmpfield/iiwa_status_t.hpp"
#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/kinematics/serial_chain.hpp"
#include "dmpfield/planner_state_t.hpp"
#include "drake/lcmt_iiwa_command.hpp"
#include "drake/lcmt_iiwa_status.hpp"
#include "integration/integration_support.hpp"
#include "process.hpp"
#include "test_support.hpp"

namespace dmpfield::test {

inline constexpr int kJoints = 7;
inline constexpr double kStatusPeriod = 0.005;         // s
inline constexpr std::int64_t kStatusPeriodUs = 5000;  // us, the same
inline constexpr double kRunTimeout = 150.0;           // s of wall time for one run
// The sphere of config/iiwa_6dof_obstacle.yaml (m, world).
inline const Eigen::Vector3d kSphere(-0.006, 0.234, 0.94);
inline constexpr double kSphereRadius = 0.05;

// What one run looked like on the bus.
struct Record {
  long long statuses = 0;
  long long commands = 0;
  long long commands_off_utime = 0;        // commands whose utime is off the statuses' grid
  double min_flange_clearance = INFINITY;  // m, from the measured q (FK)
  double min_limit_margin = INFINITY;      // rad, measured q to the joint limits
  double max_command_step_ratio = 0.0;     // max |q_cmd - previous q_cmd| / (v_max T)
  double min_command_margin = INFINITY;    // rad, commanded q to the joint limits
  // Tracking: the flange position the planner wanted for the next status (PLANNER_STATE's
  // desired_position after its ticks for one status) against the one measured at that status
  // (FK of its joint positions), while running. m.
  double max_tracking = 0.0;
  double rms_tracking = NAN;
  planner_state_t last_state{};
  bool ended = false;  // DONE or FAULT seen
};

// Listens to one system's status, command and PLANNER_STATE channels.
class Recorder {
 public:
  // drake: the status and commands are Drake's (else the project's status, commands ignored);
  // sphere: measure the flange's clearance to config/iiwa_6dof_obstacle.yaml's sphere.
  Recorder(const std::string& status_channel, const std::string& command_channel, bool drake,
           bool sphere)
      : chain_(dmpfield::SerialChain::from_urdf_file(repo_path("config/robots/iiwa14.urdf"),
                                                     "iiwa_link_0", "iiwa_link_ee")),
        data_(chain_),
        sphere_(sphere) {
    assert_true(lcm_.good());
    if (drake) {
      lcm_.subscribe(status_channel, &Recorder::on_status, this);
      lcm_.subscribe(command_channel, &Recorder::on_command, this);
    } else {
      lcm_.subscribe(status_channel, &Recorder::on_own_status, this);
    }
    lcm_.subscribe("PLANNER_STATE", &Recorder::on_state, this);
  }

  bool wait_until(const std::function<bool()>& done, double timeout_s) {
    const double deadline = dmpfield::test::wall_seconds() + dmpfield::test::scaled(timeout_s);
    while (!done()) {
      if (dmpfield::test::wall_seconds() > deadline) return false;
      lcm_.handleTimeout(10);
    }
    return true;
  }

  bool wait_end(double timeout_s) {
    return wait_until([this] { return record_.ended; }, timeout_s);
  }

  // The latest PLANNER_STATE (as record().last_state, without computing the record).
  const planner_state_t& last_state() const { return record_.last_state; }

  // The record, with the tracking error computed.
  Record record() const {
    Record r = record_;
    // Every status has a utime on the grid 0, T, 2T, ... (T the status period; Drake's simulator
    // rounds its time to within 1 us of it): a command that answers one carries such a utime. Not
    // "a utime this recorder received": under load it may miss datagrams the planner got (the
    // simulator's own count checks one command per status).
    for (const std::int64_t utime : command_utimes_) {
      const std::int64_t off = utime % kStatusPeriodUs;
      if (utime < 0 || std::min(off, kStatusPeriodUs - off) > 1) ++r.commands_off_utime;
    }
    double sum2 = 0.0;
    long long count = 0;
    for (const auto& [utime, desired] : desired_) {
      const auto next = flange_.upper_bound(utime);
      if (next == flange_.end()) continue;
      const double e = (desired - next->second).norm();
      r.max_tracking = std::max(r.max_tracking, e);
      sum2 += e * e;
      ++count;
    }
    if (count > 0) r.rms_tracking = std::sqrt(sum2 / static_cast<double>(count));
    return r;
  }

 private:
  void on_status(const lcm::ReceiveBuffer*, const std::string&,
                 const ::drake::lcmt_iiwa_status* status) {
    assert_int_equal(status->num_joints, kJoints);
    measured(status->utime, status->joint_position_measured);
  }

  void on_own_status(const lcm::ReceiveBuffer*, const std::string&,
                     const dmpfield::iiwa_status_t* status) {
    measured(status->utime, status->joint_position_measured);
  }

  void measured(std::int64_t utime, const std::vector<double>& position) {
    if (record_.ended) return;
    ++record_.statuses;
    Eigen::VectorXd q(kJoints);
    for (int j = 0; j < kJoints; ++j) q[j] = position[j];
    for (int j = 0; j < kJoints; ++j) {
      record_.min_limit_margin =
          std::min({record_.min_limit_margin, q[j] - chain_.lower_limits()[j],
                    chain_.upper_limits()[j] - q[j]});
    }
    dmpfield::forward_kinematics(chain_, data_, q);
    const Eigen::Vector3d flange =
        dmpfield::frame_pose(data_, chain_.num_frames() - 1).translation();
    flange_[utime] = flange;
    if (sphere_) {
      record_.min_flange_clearance =
          std::min(record_.min_flange_clearance, (flange - kSphere).norm() - kSphereRadius);
    }
  }

  void on_command(const lcm::ReceiveBuffer*, const std::string&,
                  const ::drake::lcmt_iiwa_command* command) {
    if (record_.ended) return;
    assert_int_equal(command->num_joints, kJoints);
    assert_int_equal(command->num_torques, 0);
    ++record_.commands;
    command_utimes_.push_back(command->utime);
    for (int j = 0; j < kJoints; ++j) {
      const double q = command->joint_position[j];
      assert_true(std::isfinite(q));
      record_.min_command_margin = std::min(
          {record_.min_command_margin, q - chain_.lower_limits()[j], chain_.upper_limits()[j] - q});
      // Between the answers to consecutive statuses only: the recorder may miss a datagram.
      if (!last_command_.empty() &&
          std::llabs(command->utime - last_command_utime_ - kStatusPeriodUs) <= 1) {
        record_.max_command_step_ratio = std::max(
            record_.max_command_step_ratio,
            std::fabs(q - last_command_[j]) / (chain_.velocity_limits()[j] * kStatusPeriod));
      }
    }
    last_command_ = command->joint_position;
    last_command_utime_ = command->utime;
  }

  void on_state(const lcm::ReceiveBuffer*, const std::string&, const planner_state_t* state) {
    if (record_.ended) return;
    record_.last_state = *state;
    if (state->state == planner_state_t::RUNNING) {
      desired_[state->utime] = Eigen::Vector3d(
          state->desired_position[0], state->desired_position[1], state->desired_position[2]);
    }
    if (state->state == planner_state_t::DONE || state->state == planner_state_t::FAULT) {
      record_.ended = true;
    }
  }

  lcm::LCM lcm_;
  dmpfield::SerialChain chain_;
  dmpfield::ChainData data_;
  std::vector<std::int64_t> command_utimes_;
  std::vector<double> last_command_;
  std::int64_t last_command_utime_ = -1;
  const bool sphere_;
  std::map<std::int64_t, Eigen::Vector3d> flange_;   // status utime: measured flange position
  std::map<std::int64_t, Eigen::Vector3d> desired_;  // answered status utime: desired position
  Record record_;
};

enum class Sim { kDrake, kOde };

inline std::vector<std::string> channel_args(const std::string& status,
                                             const std::string& command) {
  return {"--status-channel", status, "--command-channel", command};
}

// tools/drake-sim or iiwa-sim (with the experiment's obstacles) in lockstep, on the channels.
inline Script start_sim(Sim sim, const std::string& config, const std::string& protocol,
                        const std::string& status, const std::string& command) {
  std::vector<std::string> args = {"--lockstep"};
  if (sim == Sim::kDrake) args.insert(args.end(), {"--lockstep-timeout", "5"});
  const std::vector<std::string> channels = channel_args(status, command);
  args.insert(args.end(), channels.begin(), channels.end());
  if (sim == Sim::kDrake) return Script(repo_path("tools/drake-sim"), args);
  args.insert(args.end(), {"--protocol", protocol, "--obstacles", repo_path("config/" + config)});
  return Script(dmpfield::test::bin_path("iiwa-sim"), args);
}

inline Script start_planner(const std::string& config, const std::string& protocol,
                            const std::string& status, const std::string& command) {
  std::vector<std::string> args = {"--config", repo_path("config/" + config), "--lockstep",
                                   "--protocol", protocol};
  const std::vector<std::string> channels = channel_args(status, command);
  args.insert(args.end(), channels.begin(), channels.end());
  return Script(dmpfield::test::bin_path("dmp-planner"), args);
}

}  // namespace dmpfield::test
