// SPDX-License-Identifier: BSD-3-Clause
// Message authentication against the real closed loop (tools/launch --key: dmp-planner, iiwa-sim
// and dmp-monitor with one key file, lockstep, over LCM multicast in a private network namespace),
// config/iiwa_6dof_obstacle.yaml (docs/security.md, "Who may command the arm"):
// - keyed on every side: the goal is reached without contact and nothing is rejected; every
//   status and command on the bus verifies with the key; an obstacle sent by obstacle-send --key
//   is taken by both nodes;
// - during a keyed run, from 2 s of DMP time for 0.5 s: an unkeyed and a wrong-key sender publish
//   IIWA_COMMAND (joint 1 at +0.5 rad/s), a fake IIWA_STATUS (joint 1 + 0.3 rad) and OBSTACLES (a
//   sphere on the flange's path), the real planner's signed commands and the simulator's signed
//   statuses are replayed byte for byte, goal-send without the key and with another key sends a
//   new goal: those that reach a receiver are rejected and counted (and by the monitor), the
//   reasons are in the nodes' logs, the planner never holds, the processes stay up, and the arm
//   follows the undisturbed keyed run's path (joints within 1e-3 rad at every common status utime,
//   the goal error within 0.2 mm), 0 contacts.
#include <sys/stat.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "common/message_auth.hpp"
#include "common/obstacle_messages.hpp"
#include "common/sender.hpp"
#include "dmpfield/planner_goal_t.hpp"
#include "integration/integration_support.hpp"
#include "lcm_test_support.hpp"
#include "test_support.hpp"

namespace {

using namespace dmpfield;
using test::attack_config;
using test::expect_goal_without_contact;
using test::kAttackAt;
using test::LaunchResult;
using test::LcmTestBus;

constexpr double kAttackFor = 0.5;       // s of wall time
constexpr double kPathTolerance = 1e-3;  // rad, attacked vs undisturbed joints at one utime

// A key file of 32 bytes, mode 0600, in the test's folder.
std::string key_file(const std::string& name, unsigned char seed) {
  const std::string path = test::temp_dir() + "/" + name;
  std::ofstream out(path, std::ios::binary);
  for (int i = 0; i < 32; ++i) out.put(static_cast<char>(seed * 31 + i * 7 + 1));
  out.close();
  chmod(path.c_str(), 0600);
  return path;
}

const std::string& the_key() {
  static const std::string path = key_file("auth.key", 3);
  return path;
}

std::int64_t trailer_sender(const lcm::ReceiveBuffer* buffer) {
  const auto* end = static_cast<const std::uint8_t*>(buffer->data) + buffer->data_size;
  std::uint64_t v = 0;
  for (const std::uint8_t* b = end - nodes::kAuthTrailerBytes; b < end - 48; ++b) v = (v << 8) | *b;
  return static_cast<std::int64_t>(v);
}

// Checks every IIWA_STATUS and IIWA_COMMAND on the bus with the key, at the moment it arrived
// (LCM's receive time, lcm::ReceiveBuffer::recv_utime, not the clock when handle() dispatches it:
// messages that queued while the test waited would look stale); keeps the last signed one of each
// (for replays) from senders other than `ignore`.
class Watch {
 public:
  explicit Watch(std::shared_ptr<const nodes::MessageKey> key) : key_(std::move(key)) {
    lcm_.subscribe("IIWA_STATUS", &Watch::on_message, this);
    lcm_.subscribe("IIWA_COMMAND", &Watch::on_message, this);
  }
  void handle() {
    while (lcm_.handleTimeout(0) > 0) {
    }
  }
  void ignore(std::int64_t id) { ignored_.push_back(id); }
  long long verified() const { return verified_; }  // of the messages that arrived
  long long failed() const { return failed_; }
  const std::vector<std::uint8_t>& last(const std::string& channel) { return last_[channel]; }

 private:
  void on_message(const lcm::ReceiveBuffer* buffer, const std::string& channel) {
    const int size = static_cast<int>(buffer->data_size);
    if (size >= nodes::kAuthTrailerBytes) {
      for (std::int64_t id : ignored_) {
        if (trailer_sender(buffer) == id) return;
      }
    }
    nodes::MessageVerifier verifier(key_, false);
    if (verifier.authenticate(channel.c_str(), buffer->data, size, buffer->recv_utime).ok()) {
      ++verified_;
      const auto* bytes = static_cast<const std::uint8_t*>(buffer->data);
      last_[channel].assign(bytes, bytes + size);
    } else {
      ++failed_;
    }
  }

  std::shared_ptr<const nodes::MessageKey> key_;
  lcm::LCM lcm_;
  std::vector<std::int64_t> ignored_;
  long long verified_ = 0;
  long long failed_ = 0;
  std::map<std::string, std::vector<std::uint8_t>> last_;
};

void keyed_closed_loop_reaches_the_goal(void**) {
  LcmTestBus bus;
  Watch watch(nodes::load_message_key(the_key()));
  test::Script run = test::start_launch(attack_config(), {"--lockstep", "--key", the_key()});
  bus.wait_running(kAttackAt);
  const int configured = bus.status().num_obstacles;
  test::ChildProcess sender("obstacle-send",
                            {"--id", "5", "--position", "1.5,1.5,1.5", "--key", the_key()}, false);
  assert_int_equal(sender.wait(10.0), 0);
  assert_true(bus.wait_until(
      [&] {
        return bus.status().num_obstacles == configured + 1 &&
               bus.state().num_obstacles == configured + 1;
      },
      10.0));
  for (int i = 0; i < 200; ++i) {
    bus.next_status();
    watch.handle();
  }
  const LaunchResult result = test::finish_launch(run);
  expect_goal_without_contact(result);
  for (const char* key :
       {"commands_rejected", "obstacles_rejected", "messages_rejected", "monitor_rejected"}) {
    std::fprintf(stderr, "%s %g\n", key, result.summary.number(key));
    assert_int_equal(static_cast<long long>(result.summary.number(key)), 0);
  }
  std::fprintf(stderr, "bus: %lld statuses and commands verified, %lld did not\n", watch.verified(),
               watch.failed());
  // Every status and command that arrived verified (how many arrived depends on loopback
  // multicast and the machine's load: at least one of each channel).
  assert_true(watch.verified() > 0);
  assert_int_equal(watch.failed(), 0);
  assert_false(watch.last("IIWA_STATUS").empty());
  assert_false(watch.last("IIWA_COMMAND").empty());
}

// A sender of forged messages: its own sender id, signed with `key` (null: unsigned).
class Forger {
 public:
  explicit Forger(std::shared_ptr<const nodes::MessageKey> key) : key_(std::move(key)) {}
  std::int64_t id() const { return stamp_.id(); }

  template <class Message>
  void send(const char* channel, Message msg) {
    stamp_.stamp(msg);
    msg.auth_utime = 0;  // as an unkeyed node sends it (a copied status carries the real mac)
    for (auto& b : msg.mac) b = 0;
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(msg.getEncodedSize()));
    const int size = nodes::encode_signed(msg, bytes.data(), static_cast<int>(bytes.size()),
                                          channel, key_.get(), nodes::unix_utime_now());
    assert_int_equal(lcm_.publish(channel, bytes.data(), size), 0);
  }
  void raw(const char* channel, const std::vector<std::uint8_t>& bytes) {
    assert_int_equal(lcm_.publish(channel, bytes.data(), static_cast<int>(bytes.size())), 0);
  }

 private:
  std::shared_ptr<const nodes::MessageKey> key_;
  nodes::SenderStamp stamp_;
  lcm::LCM lcm_;
};

struct Sent {
  long long commands = 0;
  long long statuses = 0;
  long long obstacles = 0;
  long long replayed_commands = 0;
  long long replayed_statuses = 0;
  long long goals = 0;
};

bool contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return true;
  std::fprintf(stderr, "expected in the log: %s\n", part.c_str());
  return false;
}

void unkeyed_and_wrong_key_senders_change_nothing(void**) {
  // The undisturbed keyed run: its statuses by utime.
  std::map<std::int64_t, std::vector<double>> reference;
  std::string reference_done;
  {
    LcmTestBus bus;
    std::vector<iiwa_status_t> statuses;
    bus.record(&statuses);
    test::Script run = test::start_launch(attack_config(), {"--lockstep", "--key", the_key()});
    bus.wait_until([&] { return bus.has_state() && bus.state().state == planner_state_t::DONE; },
                   90.0);
    const LaunchResult result = test::finish_launch(run);
    expect_goal_without_contact(result);
    reference_done = test::done_line(result);
    for (const iiwa_status_t& s : statuses) reference[s.utime] = s.joint_position_measured;
  }

  LcmTestBus bus;
  std::vector<iiwa_status_t> statuses;
  bus.record(&statuses);
  Watch watch(nodes::load_message_key(the_key()));
  Forger unkeyed(nullptr);
  Forger wrong(nodes::load_message_key(key_file("other.key", 9)));
  watch.ignore(unkeyed.id());
  watch.ignore(wrong.id());
  test::Script run = test::start_launch(attack_config(), {"--lockstep", "--key", the_key()});
  bus.wait_running(kAttackAt);
  const int configured = bus.status().num_obstacles;
  iiwa_status_t real = bus.status();
  Sent sent;
  bool held = false;
  bool obstacles_changed = false;
  std::vector<double> push(7, 0.0);
  push[0] = 0.5;
  const double start = test::wall_seconds();
  double next = start;
  for (long long tick = 0; test::wall_seconds() < start + kAttackFor;) {
    if (test::wall_seconds() >= next) {
      iiwa_command_t command{};
      command.num_joints = 7;
      command.joint_velocity = push;
      command.status_utime = real.utime;  // the awaited status, as the planner answers it
      iiwa_status_t forged = real;
      forged.joint_position_measured[0] += 0.3;
      forged.utime = real.utime + 1;
      for (Forger* forger : {&unkeyed, &wrong}) {
        forger->send("IIWA_COMMAND", command);
        forger->send("IIWA_STATUS", forged);
        sent.commands += 1;
        sent.statuses += 1;
        if (tick % 10 == 0) {
          obstacles_t obstacles{};
          obstacles.num_obstacles = 1;
          obstacles.obstacles = {test::sphere_obstacle(1, {-0.006, 0.234, 0.94}, 0.05)};
          obstacles.utime = nodes::unix_utime_now();
          forger->send("OBSTACLES", obstacles);
          sent.obstacles += 1;
        }
      }
      if (tick % 20 == 10 && !watch.last("IIWA_COMMAND").empty() &&
          !watch.last("IIWA_STATUS").empty()) {
        unkeyed.raw("IIWA_COMMAND", watch.last("IIWA_COMMAND"));
        unkeyed.raw("IIWA_STATUS", watch.last("IIWA_STATUS"));
        sent.replayed_commands += 1;
        sent.replayed_statuses += 1;
      }
      ++tick;
      next += 1e-3;
    }
    bus.wait_until([&next] { return test::wall_seconds() >= next; }, 1e-3);
    watch.handle();
    if (bus.status().sender_id != unkeyed.id() && bus.status().sender_id != wrong.id()) {
      real = bus.status();
      obstacles_changed = obstacles_changed || real.num_obstacles != configured;
    }
    held = held || bus.state().state == planner_state_t::HOLDING;
    obstacles_changed = obstacles_changed || bus.state().num_obstacles != configured;
  }
  const std::int64_t attack_end_utime = real.utime;  // the last real status of the attack
  for (const bool with_other_key : {false, true}) {
    std::vector<std::string> args = {"--position", "0.4,0.1,0.8"};
    if (with_other_key) args.insert(args.end(), {"--key", test::temp_dir() + "/other.key"});
    test::ChildProcess goal("goal-send", args, false);
    assert_int_equal(goal.wait(10.0), 0);
    sent.goals += 1;
  }
  bus.wait_until([&] { return bus.state().state == planner_state_t::DONE; }, 90.0);
  const LaunchResult result = test::finish_launch(run);
  expect_goal_without_contact(result);

  const auto count = [&](const char* key) {
    return static_cast<long long>(result.summary.number(key));
  };
  std::fprintf(stderr,
               "sent: %lld commands, %lld statuses, %lld obstacles (unkeyed and wrong key), %lld "
               "commands and %lld statuses replayed, %lld goals; rejected: iiwa-sim %lld commands, "
               "%lld obstacles; dmp-planner %lld; dmp-monitor %lld; held: %s\n",
               sent.commands, sent.statuses, sent.obstacles, sent.replayed_commands,
               sent.replayed_statuses, sent.goals, count("commands_rejected"),
               count("obstacles_rejected"), count("messages_rejected"), count("monitor_rejected"),
               held ? "yes" : "no");
  std::fprintf(stderr, "watch: %lld verified, %lld failed\n", watch.verified(), watch.failed());
  assert_true(sent.replayed_commands > 0);
  // Forgeries that reached a node were rejected and counted. Loopback multicast may lose some
  // (more under load), so each count is bounded by what was sent, not by a share of it: some
  // arrived (> 0), none counted twice. That none was applied is the path check below.
  const auto within = [](long long rejected, long long total) {
    assert_true(rejected > 0);
    assert_true(rejected <= total);
  };
  within(count("commands_rejected"), sent.commands + sent.replayed_commands);
  within(count("obstacles_rejected"), sent.obstacles);
  within(count("messages_rejected"),
         sent.statuses + sent.replayed_statuses + sent.obstacles + sent.goals);
  within(count("monitor_rejected"),
         sent.statuses + sent.replayed_statuses + sent.commands + sent.replayed_commands);
  assert_false(held);
  assert_false(obstacles_changed);
  // Done at the same tick with the same goal errors and commands as the undisturbed run.
  assert_string_equal(test::done_line(result).c_str(), reference_done.c_str());

  // The arm's path: the attacked run's real statuses against the undisturbed run's.
  double worst = 0.0;
  long long compared = 0;
  long long compared_after_attack = 0;
  for (const iiwa_status_t& s : statuses) {
    if (s.sender_id == unkeyed.id() || s.sender_id == wrong.id()) continue;
    const auto found = reference.find(s.utime);
    if (found == reference.end()) continue;
    for (int j = 0; j < 7; ++j) {
      worst = std::fmax(worst, std::fabs(s.joint_position_measured[j] - found->second[j]));
    }
    ++compared;
    if (s.utime > attack_end_utime) ++compared_after_attack;
  }
  std::fprintf(stderr,
               "path: %lld statuses compared (%lld after the attack), largest joint difference "
               "%.3e rad\n",
               compared, compared_after_attack, worst);
  // Every status the bus received is compared (how many arrived depends on loopback multicast
  // and the load), those after the attack included: a foreign command applied moves the arm
  // off the undisturbed path from then on.
  assert_true(compared_after_attack > 0);
  ASSERT_BELOW(worst, kPathTolerance);

  // The reasons, in the nodes' logs (launch's run folder).
  const std::string run_dir = result.summary.text("run_dir");
  const std::string sim = test::read_text(run_dir + "/iiwa-sim.log");
  const std::string planner = test::read_text(run_dir + "/dmp-planner.log");
  assert_true(contains(sim, "rejected IIWA_COMMAND: not signed (mac all zeros)"));
  assert_true(contains(sim, "rejected IIWA_COMMAND: mac does not verify"));
  assert_true(contains(sim, "rejected IIWA_COMMAND: replayed or reordered"));
  assert_true(contains(sim, "rejected OBSTACLES: not signed"));
  assert_true(contains(sim, "rejected OBSTACLES: mac does not verify"));
  assert_true(contains(planner, "rejected IIWA_STATUS: not signed (mac all zeros)"));
  assert_true(contains(planner, "rejected IIWA_STATUS: mac does not verify"));
  assert_true(contains(planner, "rejected IIWA_STATUS: replayed or reordered"));
  assert_true(contains(planner, "rejected OBSTACLES: not signed"));
  assert_true(contains(planner, "rejected PLANNER_GOAL: not signed"));
  assert_true(contains(planner, "rejected PLANNER_GOAL: mac does not verify"));
  assert_false(planner.find("new goal") != std::string::npos);
}

}  // namespace

// clang-format off
DMPFIELD_TEST_MAIN(
    cmocka_unit_test(keyed_closed_loop_reaches_the_goal),
    cmocka_unit_test(unkeyed_and_wrong_key_senders_change_nothing))
// clang-format on
