// SPDX-License-Identifier: BSD-3-Clause
#include "dmp_replay/replay.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <stdexcept>

#include <lcm/lcm-cpp.hpp>

#include "common/async_log.hpp"
#include "common/bounded_decode.hpp"
#include "common/channels.hpp"
#include "dmp_planner/planner_node.hpp"
#include "dmpfield/iiwa_command_t.hpp"
#include "dmpfield/iiwa_status_t.hpp"
#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/obstacles_t.hpp"
#include "dmpfield/planner_state_t.hpp"

namespace dmpfield::replay {
namespace {

struct Recorded {
  std::vector<double> joint_velocity;
  int answers = 0;  // recorded commands with this status_utime
};

// The log's events in order; throws std::runtime_error naming the file.
class Log {
 public:
  explicit Log(const std::string& path) : path_(path), file_(path, "r") {
    if (!file_.good()) throw std::runtime_error(path + ": cannot open it as an LCM log");
  }
  const lcm::LogEvent* next() { return file_.readNextEvent(); }

 private:
  std::string path_;
  lcm::LogFile file_;
};

// A logged message decoded as a node decodes a received one (common/bounded_decode.hpp): a
// corrupt log is read as messages that do not decode, never as a crash.
template <class Message>
bool decode(const lcm::LogEvent& event, Message& message) {
  return nodes::decode_message(message, event.data, event.datalen);
}

// "" when the configured obstacles (negative ids) of a PLANNER_OBSTACLES message are those of
// `config`, otherwise what differs: the same velocity, radius and shape code, and a centre that
// is the configured one moved on by velocity * t (within 1e-9 m), with one t >= 0 for every moving
// obstacle (the message holds the positions at the planner's clock, and the configured ones are
// at its t = 0; a still obstacle's centre is the configured one).
std::string compare_configured(const PlannerConfig& config, const obstacles_t& message) {
  std::vector<const obstacle_t*> configured;
  for (int i = 0; i < message.num_obstacles; ++i) {
    if (message.obstacles[i].id < 0) configured.push_back(&message.obstacles[i]);
  }
  const auto mismatch = [&] {
    return "the log's planner had " + std::to_string(configured.size()) +
           " configured obstacle(s), this configuration has " +
           std::to_string(config.obstacles.size()) + " (or at other places)";
  };
  if (configured.size() != config.obstacles.size()) return mismatch();
  double clock = -1.0;  // s, the planner's clock of the message, from the first moving obstacle
  for (std::size_t k = 0; k < configured.size(); ++k) {
    const Obstacle& o = config.obstacles[k];
    const obstacle_t& logged = *configured[k];
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
    for (int i = 0; i < 3 && i < o.position.size(); ++i) {
      centre[i] = o.position[i];
      velocity[i] = o.velocity[i];
    }
    const Eigen::Vector3d position(logged.position[0], logged.position[1], logged.position[2]);
    const Eigen::Vector3d logged_velocity(logged.velocity[0], logged.velocity[1],
                                          logged.velocity[2]);
    double d = std::max(std::fabs(logged.radius - o.radius),
                        (logged_velocity - velocity).cwiseAbs().maxCoeff());
    if (logged.shape != nodes::code_of_shape(o.shape)) return mismatch();
    const double speed2 = velocity.squaredNorm();
    if (speed2 > 0.0) {
      const double t = (position - centre).dot(velocity) / speed2;
      if (clock < 0.0) clock = t;
      if (!(t >= -1e-9) || !(std::fabs(t - clock) * std::sqrt(speed2) <= 1e-9)) return mismatch();
      centre += clock * velocity;
    }
    d = std::max(d, (position - centre).cwiseAbs().maxCoeff());
    if (!(d <= 1e-9)) return mismatch();
  }
  return "";
}

}  // namespace

ReplayResult replay_log(const PlannerConfig& config, const std::string& log_path) {
  ReplayResult result;
  // Pass 1: the recorded commands by the status they answer, and the logged statuses.
  std::map<std::int64_t, Recorded> recorded;
  std::map<std::int64_t, bool> logged_status;
  std::set<std::int64_t> ticked;  // statuses the planner answered: from commands and states
  {
    Log log(log_path);
    iiwa_command_t command;
    iiwa_status_t status;
    planner_state_t state;
    obstacles_t planner_obstacles;
    bool seen_obstacles = false;
    while (const lcm::LogEvent* event = log.next()) {
      if (event->channel == nodes::kIiwaCommandChannel && decode(*event, command)) {
        ++result.recorded_commands;
        ticked.insert(command.status_utime);
        Recorded& r = recorded[command.status_utime];
        if (++r.answers == 1) r.joint_velocity = command.joint_velocity;
      } else if (event->channel == nodes::kIiwaStatusChannel && decode(*event, status)) {
        ++result.statuses;
        logged_status[status.utime] = true;
      } else if (event->channel == nodes::kPlannerObstaclesChannel && !seen_obstacles &&
                 decode(*event, planner_obstacles)) {
        seen_obstacles = true;
        result.config_mismatch = compare_configured(config, planner_obstacles);
      } else if (event->channel == nodes::kPlannerStateChannel && decode(*event, state) &&
                 state.state != planner_state_t::WAITING) {
        ticked.insert(state.utime);  // a tick answered that status
      }
    }
  }
  if (result.statuses == 0) throw std::runtime_error(log_path + ": no IIWA_STATUS messages");
  for (const auto& [utime, r] : recorded) {
    if (r.answers > 1) ++result.repeated;
  }
  for (const std::int64_t utime : ticked) {
    if (logged_status.count(utime) != 0) continue;
    ++result.lost_statuses;
    result.first_loss_utime = std::min(result.first_loss_utime, utime);
  }
  // Statuses come at a fixed period (the most frequent step between them): a longer step is a
  // run of statuses the log lost, answered or not.
  std::map<std::int64_t, long long> steps;
  for (auto it = logged_status.begin(); std::next(it) != logged_status.end(); ++it) {
    ++steps[std::next(it)->first - it->first];
  }
  std::int64_t period = 0;
  long long most = 0;
  for (const auto& [step, count] : steps) {
    if (count > most) {
      most = count;
      period = step;
    }
  }
  for (auto it = logged_status.begin(); period > 0 && std::next(it) != logged_status.end(); ++it) {
    const std::int64_t step = std::next(it)->first - it->first;
    if (step <= period) continue;
    result.lost_statuses += step / period - 1;
    result.first_loss_utime = std::min(result.first_loss_utime, it->first + period);
  }

  // Pass 2: the node, fed in log order.
  lcm::LCM lcm("memq://");
  nodes::AsyncLog node_log;
  planner_node::PlannerNode node(config, lcm, node_log);
  Log log(log_path);
  iiwa_status_t status;
  auto compare = [&](std::int64_t status_utime) {
    auto it = recorded.find(status_utime);
    if (it == recorded.end()) {
      ++result.unanswered;
      return;
    }
    ++result.compared;
    const std::vector<double>& want = it->second.joint_velocity;
    const iiwa_command_t& got = node.command();
    for (int j = 0; j < got.num_joints; ++j) {
      const double recorded_j = j < static_cast<int>(want.size()) ? want[j] : NAN;
      const double d = std::fabs(got.joint_velocity[j] - recorded_j);
      const Difference here{result.compared, status_utime, j, recorded_j, got.joint_velocity[j]};
      if (!(d <= result.max_difference) || result.largest.index < 0) {
        result.max_difference = std::isnan(d) ? INFINITY : d;
        result.largest = here;
      }
      if (!(d <= kCheckTolerance) && result.first.index < 0) result.first = here;
    }
  };
  while (const lcm::LogEvent* event = log.next()) {
    const double t = static_cast<double>(event->timestamp) * 1e-6;
    if (event->channel == nodes::kIiwaStatusChannel) {
      if (!decode(*event, status)) continue;
      if (status.utime >= result.first_loss_utime) break;  // the planner's input is incomplete
      node.handle_status(event->data, event->datalen, t);
      node.tick(t, 0.0);
      compare(status.utime);
    } else if (event->channel == nodes::kObstaclesChannel) {
      node.handle_obstacles(event->data, event->datalen, event->timestamp);
    } else if (event->channel == nodes::kPlannerGoalChannel) {
      node.handle_goal(event->data, event->datalen);
    }
  }
  result.final_state = to_string(node.planner().output().state);
  return result;
}

void print_summary(const ReplayResult& r, std::ostream& out) {
  out << "replay: " << r.statuses << " statuses, " << r.recorded_commands
      << " recorded commands; compared " << r.compared << " commands";
  if (r.unanswered > 0) out << " (" << r.unanswered << " logged statuses had no recorded command)";
  out << "; replayed planner ends " << r.final_state << "\n";
  char line[256];
  if (r.compared > 0) {
    std::snprintf(line, sizeof line,
                  "replay: largest difference %.3g rad/s (command %lld, status_utime %lld, joint "
                  "%d)\n",
                  r.max_difference, r.largest.index, static_cast<long long>(r.largest.status_utime),
                  r.largest.joint + 1);
    out << line;
  }
  if (!r.config_mismatch.empty()) {
    out << "replay: the log was recorded with another configuration: " << r.config_mismatch << "\n";
  }
  if (r.first.index < 0) {
    out << "replay: no command differs by more than " << kCheckTolerance << " rad/s\n";
  } else {
    std::snprintf(line, sizeof line,
                  "replay: first differing command: %lld (status_utime %lld), joint %d: recorded "
                  "%.17g, replayed %.17g rad/s\n",
                  r.first.index, static_cast<long long>(r.first.status_utime), r.first.joint + 1,
                  r.first.recorded, r.first.replayed);
    out << line;
    if (!r.realtime_log()) {
      out << "replay: from there on the planner's behaviour differs from the recording (a "
             "changed planner, or a log recorded with another configuration)\n";
    }
  }
  if (r.realtime_log()) {
    out << "replay: " << r.repeated
        << " statuses were answered by several commands: a realtime log. Its planner ticked on "
           "its own clock, not once per status, so the replay (one tick per status) cannot "
           "reproduce it exactly; record with --lockstep for an exact replay\n";
  }
  if (r.lost_statuses > 0) {
    out << "replay: the log lost " << r.lost_statuses
        << " statuses that the planner answered (lcm-logger over UDP), the first at status_utime "
        << r.first_loss_utime
        << ": every later tick depends on it, so the replay compared the commands before it "
           "only\n";
  }
}

void print_demo_path(const PlannerConfig& config, int stride, std::ostream& out) {
  const Demonstration& demo = config.demo;
  out << "t,x,y,z,qw,qx,qy,qz\n";
  char line[256];
  auto row = [&](double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
    std::snprintf(line, sizeof line, "%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", t, p.x(), p.y(),
                  p.z(), q.w(), q.x(), q.y(), q.z());
    out << line;
  };
  if (config.planner.mode == ControlMode::kJoint) {
    const SerialChain& chain = *config.chain;  // read once by load_planner_config
    ChainData data(chain);
    const Trajectory& joints = *demo.position;
    for (int k = 0; k < joints.size(); ++k) {
      if (k % stride != 0 && k != joints.size() - 1) continue;
      forward_kinematics(chain, data, joints.y.row(k).transpose());
      const Eigen::Isometry3d& X = frame_pose(data, chain.tip_frame());
      row(joints.t[k], X * config.planner.tool_offset, Eigen::Quaterniond(X.linear()));
    }
    return;
  }
  const Trajectory& path = *demo.position;
  for (int k = 0; k < path.size(); ++k) {
    if (k % stride != 0 && k != path.size() - 1) continue;
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    if (demo.orientation) q = demo.orientation->q[std::min(k, demo.orientation->size() - 1)];
    row(path.t[k], path.y.row(k).transpose(), q);
  }
}

}  // namespace dmpfield::replay
