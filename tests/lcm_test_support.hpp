// SPDX-License-Identifier: BSD-3-Clause
// The test's own LCM endpoint, for the tests that run the nodes as real processes inside a private
// network namespace (ctest starts each case under tools/netns-run) and talk LCM over its loopback
// multicast with LCM's default URL: iiwa statuses and planner states in, commands, obstacles and
// goals out. Every status it receives is checked against the arm's limits
// (config/robots/iiwa14.urdf): no joint past its position limit, no joint faster than its velocity
// limit; a status that breaks one fails the test. The bus is one sender (common/sender.hpp): its
// commands, obstacles and goals carry its sender_id and a rising sequence. Link
// dmpfield::nodes_common, lcm and dmpfield::kinematics.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "common/sender.hpp"
#include "dmpfield/iiwa_command_t.hpp"
#include "dmpfield/iiwa_status_t.hpp"
#include "dmpfield/kinematics/serial_chain.hpp"
#include "dmpfield/obstacles_t.hpp"
#include "dmpfield/planner_goal_t.hpp"
#include "dmpfield/planner_state_t.hpp"
#include "process.hpp"
#include "test_support.hpp"

namespace dmpfield::test {

// The limits of the arm every status must respect, and the worst values seen.
class LimitCheck {
 public:
  // Tolerances: what the simulator's joint stops and motors may overshoot by numerically.
  static constexpr double kPositionTolerance = 1e-6;  // rad
  static constexpr double kVelocityTolerance = 1e-9;  // share of the limit

  LimitCheck()
      : chain_(SerialChain::from_urdf_file(repo_path("config/robots/iiwa14.urdf"), "iiwa_link_0",
                                           "iiwa_link_ee")) {}

  // Fails the test (printing the joint and the values) when status breaks a limit.
  void check(const iiwa_status_t& status) {
    assert_int_equal(status.num_joints, chain_.num_joints());
    for (int j = 0; j < chain_.num_joints(); ++j) {
      const double q = status.joint_position_measured[j];
      const double margin = std::min(q - chain_.lower_limits()[j], chain_.upper_limits()[j] - q);
      const double ratio =
          std::fabs(status.joint_velocity_estimated[j]) / chain_.velocity_limits()[j];
      min_margin_ = std::min(min_margin_, margin);
      max_ratio_ = std::max(max_ratio_, ratio);
      if (!(margin >= -kPositionTolerance) || !(ratio <= 1.0 + kVelocityTolerance)) {
        std::fprintf(stderr,
                     "status utime %lld: joint %d at %.9f rad (limits [%g, %g]), %.9f rad/s (limit "
                     "%g): past a limit\n",
                     static_cast<long long>(status.utime), j + 1, q, chain_.lower_limits()[j],
                     chain_.upper_limits()[j], status.joint_velocity_estimated[j],
                     chain_.velocity_limits()[j]);
        fail();
      }
    }
  }

  double min_margin() const { return min_margin_; }  // rad, over every status checked
  double max_ratio() const { return max_ratio_; }    // |velocity| / limit, over the same

 private:
  SerialChain chain_;
  double min_margin_ = INFINITY;
  double max_ratio_ = 0.0;
};

// Subscribes IIWA_STATUS and PLANNER_STATE on construction (before the nodes start, so that the
// first status is not missed); publishes IIWA_COMMAND and OBSTACLES.
class LcmTestBus {
 public:
  LcmTestBus() {
    assert_true(lcm_.good());
    lcm_.subscribe("IIWA_STATUS", &LcmTestBus::on_status, this);
    lcm_.subscribe("PLANNER_STATE", &LcmTestBus::on_state, this);
  }

  // Handles messages until done() holds (true) or timeout_s of wall time (times time_scale())
  // passed (false).
  bool wait_until(const std::function<bool()>& done, double timeout_s) {
    const double deadline = wall_seconds() + scaled(timeout_s);
    while (!done()) {
      if (wall_seconds() > deadline) return false;
      lcm_.handleTimeout(10);
    }
    return true;
  }

  // Handles messages until the next status arrived (true) or timeout_s passed (false).
  bool next_status(double timeout_s = 10.0) {
    const long long before = statuses_;
    return wait_until([this, before] { return statuses_ > before; }, timeout_s);
  }

  const iiwa_status_t& status() const { return status_; }
  LimitCheck& limits() { return limits_; }
  const planner_state_t& state() const { return state_; }
  bool has_status() const { return statuses_ > 0; }
  bool has_state() const { return states_ > 0; }
  // The planner states seen, in order, each once per run of equal states (PLANNER_STATE codes).
  const std::vector<std::int8_t>& state_sequence() const { return state_sequence_; }
  // Every status received from now on is appended to log (nullptr: none).
  void record(std::vector<iiwa_status_t>* log) { log_ = log; }

  // Waits until the planner is RUNNING with at least dmp_time s of DMP time.
  void wait_running(double dmp_time, double timeout_s = 60.0) {
    const bool running = wait_until(
        [this, dmp_time] {
          return has_state() && state_.state == planner_state_t::RUNNING && state_.time >= dmp_time;
        },
        timeout_s);
    if (!running) {
      std::fprintf(stderr, "the planner was not running at DMP time %g s within %g s\n", dmp_time,
                   scaled(timeout_s));
      fail();
    }
  }

  // Publishes msg stamped with the bus's sender id and its next sequence number.
  void command(iiwa_command_t msg) {
    stamp_.stamp(msg);
    assert_int_equal(lcm_.publish("IIWA_COMMAND", &msg), 0);
  }

  // The joint velocities v (rad/s, any count) answering the status of status_utime.
  void command(const std::vector<double>& v, std::int64_t status_utime) {
    iiwa_command_t msg{};
    msg.num_joints = static_cast<std::int32_t>(v.size());
    msg.joint_velocity = v;
    msg.status_utime = status_utime;
    command(msg);
  }

  // A PLANNER_GOAL at position (m, world), without orientation.
  void goal(const std::array<double, 3>& position) {
    planner_goal_t msg{};
    for (int i = 0; i < 3; ++i) msg.position[i] = position[i];
    msg.orientation[0] = 1.0;
    msg.has_orientation = false;
    stamp_.stamp(msg);
    assert_int_equal(lcm_.publish("PLANNER_GOAL", &msg), 0);
  }

  void obstacles(const std::vector<obstacle_t>& entries) {
    obstacles_t msg{};
    msg.num_obstacles = static_cast<std::int32_t>(entries.size());
    msg.obstacles = entries;
    stamp_.stamp(msg);
    assert_int_equal(lcm_.publish("OBSTACLES", &msg), 0);
  }

 private:
  void on_status(const lcm::ReceiveBuffer* buffer, const std::string&) {
    assert_true(status_.decode(buffer->data, 0, static_cast<int>(buffer->data_size)) > 0);
    ++statuses_;
    limits_.check(status_);
    if (log_ != nullptr) log_->push_back(status_);
  }

  void on_state(const lcm::ReceiveBuffer* buffer, const std::string&) {
    assert_true(state_.decode(buffer->data, 0, static_cast<int>(buffer->data_size)) > 0);
    ++states_;
    if (state_sequence_.empty() || state_sequence_.back() != state_.state) {
      state_sequence_.push_back(state_.state);
    }
  }

  lcm::LCM lcm_;
  nodes::SenderStamp stamp_;
  LimitCheck limits_;
  iiwa_status_t status_{};
  planner_state_t state_{};
  long long statuses_ = 0;
  long long states_ = 0;
  std::vector<iiwa_status_t>* log_ = nullptr;
  std::vector<std::int8_t> state_sequence_;
};

// The IIWA_COMMANDs on the bus (call handle() to take what arrived): how many, and how many answer
// a status whose utime is not a multiple of 1000 us. The simulator's statuses are at whole
// milliseconds, so the tests that forge statuses give theirs an odd utime and count the commands
// that answer one.
class CommandWatch {
 public:
  CommandWatch() { lcm_.subscribe("IIWA_COMMAND", &CommandWatch::on_command, this); }
  void handle() {
    while (lcm_.handleTimeout(0) > 0) {
    }
  }
  long long commands() const { return commands_; }
  long long answering_odd_utimes() const { return answering_odd_utimes_; }

 private:
  void on_command(const lcm::ReceiveBuffer*, const std::string&, const iiwa_command_t* msg) {
    ++commands_;
    if (msg->status_utime % 1000 != 0) ++answering_odd_utimes_;
  }
  lcm::LCM lcm_;
  long long commands_ = 0;
  long long answering_odd_utimes_ = 0;
};

// An ADD_OR_UPDATE sphere of radius (m) at position (m, world).
inline obstacle_t sphere_obstacle(int id, const std::array<double, 3>& position, double radius) {
  obstacle_t o{};
  o.id = id;
  o.action = obstacle_t::ADD_OR_UPDATE;
  for (int i = 0; i < 3; ++i) o.position[i] = position[i];
  o.radius = radius;
  return o;
}

}  // namespace dmpfield::test
