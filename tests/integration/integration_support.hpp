// SPDX-License-Identifier: BSD-3-Clause
// Support for the closed-loop integration tests, which run inside a private network namespace
// (ctest starts each case under tools/netns-run) and talk LCM over its loopback multicast:
// - a temporary folder for generated configs, LCM logs and launch's run folders;
// - Script: tools/launch (or any program) in the background with its stdout in a file;
// - launch(): one tools/launch run to its end, its last line read as JSON, the arm's limits
//   checked (expect_within_limits);
// - planner_variant(): a config/ file with extra planner lines.
// The test's own LCM endpoint is LcmTestBus (lcm_test_support.hpp). The node binaries come from
// $DMPFIELD_BIN (bin_path, ChildProcess of nodes/process.hpp), the repository from $DMPFIELD_ROOT
// (repo_path; both set by ctest).
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "integration/json.hpp"
#include "nodes/process.hpp"
#include "test_support.hpp"

namespace dmpfield::test {

inline std::string read_text(const std::string& path) {
  std::ifstream file(path);
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

// How often text occurs in the file at path (0 when there is no such file).
inline int occurrences(const std::string& path, const std::string& text) {
  const std::string content = read_text(path);
  int n = 0;
  for (std::size_t at = content.find(text); at != std::string::npos;
       at = content.find(text, at + 1)) {
    ++n;
  }
  return n;
}

// Stops the test process's children that are still running at exit: a failed cmocka assertion
// jumps out of the test (skipping the destructors of Script and ChildProcess), and a leftover
// simulator would keep ctest waiting on its output. SIGTERM first (tools/launch then stops its
// own processes), SIGKILL to each child's process group after 10 s.
inline void stop_leftover_children() {
  std::vector<pid_t> children;
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string stat = read_text(entry.path().string() + "/stat");
    const std::size_t end_of_name = stat.rfind(')');
    if (end_of_name == std::string::npos) continue;
    char state = 0;
    int parent = 0;
    if (std::sscanf(stat.c_str() + end_of_name + 1, " %c %d", &state, &parent) == 2 &&
        parent == getpid()) {
      children.push_back(static_cast<pid_t>(std::stoi(name)));
    }
  }
  for (const pid_t child : children) kill(child, SIGTERM);
  const double deadline = wall_seconds() + 10.0;
  for (const pid_t child : children) {
    wait_exit(child, deadline - wall_seconds(), 10000000);
    kill(-child, SIGKILL);
    kill(child, SIGKILL);
    waitpid(child, nullptr, WNOHANG);
  }
}

inline const bool g_stop_leftover_children_at_exit = std::atexit(stop_leftover_children) == 0;

// The test process's temporary folder (created on first use, removed at exit); launch's run
// folders go under it too ($DMPFIELD_RUN_DIR is set per run).
inline const std::string& temp_dir() {
  static std::string dir;
  if (dir.empty()) {
    char pattern[] = "/tmp/dmpfield_integration_XXXXXX";
    assert_non_null(mkdtemp(pattern));
    dir = pattern;
    std::atexit([] {
      stop_leftover_children();
      std::filesystem::remove_all(dir);
    });
  }
  return dir;
}

// Writes text to temp_dir()/name; returns the path.
inline std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = temp_dir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// A program in the background, in a process group of its own, stdout into a file, stderr
// inherited (ctest shows it on failure). The destructor stops a program still running: SIGTERM
// (tools/launch then stops its processes), SIGKILL to its group after 10 s.
class Script {
 public:
  Script(const std::string& path, const std::vector<std::string>& args) {
    static int runs = 0;
    stdout_path_ = temp_dir() + "/stdout_" + std::to_string(++runs) + ".txt";
    std::vector<std::string> strings = {path};
    strings.insert(strings.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& s : strings) argv.push_back(s.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, stdout_path_.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawnattr_t attributes;
    posix_spawnattr_init(&attributes);
    posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);
    posix_spawnattr_setpgroup(&attributes, 0);
    const int error = posix_spawn(&pid_, argv[0], &actions, &attributes, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    posix_spawnattr_destroy(&attributes);
    if (error != 0) {
      std::fprintf(stderr, "cannot start %s\n", path.c_str());
      fail();
    }
  }

  ~Script() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    if (wait(10.0) == kTimedOut) {
      kill(-pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }

  Script(const Script&) = delete;
  Script& operator=(const Script&) = delete;

  static constexpr int kTimedOut = -2;

  // Waits up to timeout_s: the exit code, -1 after a signal, kTimedOut (still running).
  int wait(double timeout_s) {
    const std::optional<int> code = wait_exit(pid_, timeout_s, 5000000);
    if (!code) return kTimedOut;
    pid_ = -1;
    return *code;
  }

  // SIGTERM, then wait(timeout_s).
  int stop(double timeout_s = 10.0) {
    if (pid_ > 0) kill(pid_, SIGTERM);
    return wait(timeout_s);
  }

  std::string output() const { return read_text(stdout_path_); }
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  std::string stdout_path_;
};

// The last non-empty line of text.
inline std::string last_line(const std::string& text) {
  std::size_t end = text.find_last_not_of('\n');
  if (end == std::string::npos) return "";
  const std::size_t start = text.rfind('\n', end);
  return text.substr(start == std::string::npos ? 0 : start + 1,
                     end - (start == std::string::npos ? 0 : start + 1) + 1);
}

struct LaunchResult {
  int exit_code;
  FlatJson summary;  // launch's last line
};

// The run folder of the latest start_launch: each process's stdout and stderr in <name>.log
// (dmp-planner.log, iiwa-sim.log, ...).
inline std::string& last_run_dir() {
  static std::string dir;
  return dir;
}

// A predicate for LcmTestBus::wait_until: true once the file at path holds `text`; reads it at
// most every 50 ms (wait_until asks after every message).
inline std::function<bool()> file_contains(const std::string& path, const std::string& text) {
  return [path, text, next = 0.0]() mutable {
    if (wall_seconds() < next) return false;
    next = wall_seconds() + 0.05;
    return read_text(path).find(text) != std::string::npos;
  };
}

// Starts tools/launch CONFIG args... with a run folder under temp_dir().
inline Script start_launch(const std::string& config, const std::vector<std::string>& args) {
  static int runs = 0;
  last_run_dir() = temp_dir() + "/run_" + std::to_string(++runs);
  setenv("DMPFIELD_RUN_DIR", last_run_dir().c_str(), 1);
  std::vector<std::string> all = {config};
  all.insert(all.end(), args.begin(), args.end());
  return Script(repo_path("tools/launch"), all);
}

// The limits every run respects, whatever else it tests: in every status the monitor saw, no
// joint past its position limit (min_limit_margin_rad >= 0) and none faster than its velocity
// limit (max_velocity_ratio <= 1; dmp-monitor computes both with the URDF's limits).
inline void expect_within_limits(const FlatJson& summary) {
  if (summary.number("statuses") == 0.0) return;
  assert_false(summary.is_null("min_limit_margin_rad"));
  assert_false(summary.is_null("max_velocity_ratio"));
  ASSERT_BELOW(-1e-6, summary.number("min_limit_margin_rad"));
  ASSERT_BELOW(summary.number("max_velocity_ratio"), 1.0 + 1e-9);
}

// Waits for a launch started with start_launch (at most timeout_s) and reads its summary; the
// whole output goes to stderr for the test log. Every run is checked with expect_within_limits.
inline LaunchResult finish_launch(Script& script, double timeout_s = 120.0) {
  const int code = script.wait(timeout_s);
  const std::string output = script.output();
  std::fprintf(stderr, "--- tools/launch output (exit code %d):\n%s---\n", code, output.c_str());
  assert_true(code != Script::kTimedOut);
  const LaunchResult result{code, FlatJson(last_line(output))};
  expect_within_limits(result.summary);
  return result;
}

inline LaunchResult launch(const std::string& config, const std::vector<std::string>& args) {
  Script script = start_launch(config, args);
  return finish_launch(script);
}

// The attack tests' experiment (integration_auth, _commander, _hostile):
// config/iiwa_6dof_obstacle.yaml, whose path passes the configured sphere; the attacks start
// kAttackAt into the DMP.
constexpr double kAttackAt = 2.0;  // s of DMP time
inline const std::string& attack_config() {
  static const std::string path = repo_path("config/iiwa_6dof_obstacle.yaml");
  return path;
}

// The end of an attacked or keyed run that must change nothing: tools/launch exits 0 with the
// planner done, no contact, the flange within 5 mm of the goal.
inline void expect_goal_without_contact(const LaunchResult& run) {
  assert_int_equal(run.exit_code, 0);
  assert_string_equal(run.summary.text("state").c_str(), "done");
  assert_int_equal(static_cast<long long>(run.summary.number("contacts")), 0);
  ASSERT_BELOW(run.summary.number("goal_position_error_m"), 5e-3);
}

// A planner configuration: config/<name> with extra lines appended to its `planner` section
// (which must be the file's last section) and the URDF by absolute path, written to temp_dir().
inline std::string planner_variant(const std::string& name, const std::string& file,
                                   const std::string& planner_lines) {
  std::string text = read_text(repo_path("config/" + name));
  const std::size_t planner = text.find("\nplanner:\n");
  bool last = planner != std::string::npos;
  for (std::size_t at = planner + 1; last && (at = text.find('\n', at)) != std::string::npos;
       ++at) {
    const char next = at + 1 < text.size() ? text[at + 1] : ' ';
    last = next == ' ' || next == '#' || next == '\n';
  }
  if (!last) {
    std::fprintf(stderr, "config/%s: 'planner:' is not its last (block) section\n", name.c_str());
    fail();
  }
  if (text.back() != '\n') text += '\n';
  text += "  urdf: " + repo_path("config/robots/iiwa14.urdf") + "\n" + planner_lines;
  return write_temp(file, text);
}

}  // namespace dmpfield::test
