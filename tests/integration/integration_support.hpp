// SPDX-License-Identifier: BSD-3-Clause
// Support for the closed-loop integration tests, which run inside a private network namespace
// (ctest starts each case under tools/netns-run) and talk LCM over its loopback multicast:
// - a temporary folder for generated configs, LCM logs and launch's run folders;
// - Script: tools/launch (or any program) in the background with its stdout in a file;
// - launch(): one tools/launch run to its end, its last line read as JSON, the arm's limits
//   checked (expect_within_limits);
// - planner_variant(): a config/ file with extra planner lines; avoidance_off() one without the
//   whole-arm avoidance;
// - expect_arm_avoided() and expect_arm_hit(): the whole-arm avoidance tests' judgement of a run.
// The test's own LCM endpoint is LcmTestBus (lcm_test_support.hpp). The node binaries come from
// $DMPFIELD_BIN (bin_path, ChildProcess of nodes/process.hpp), the repository from $DMPFIELD_ROOT
// (repo_path; both set by ctest).
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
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
#include "process.hpp"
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

// Set when a case failed: the temporary folder is then kept for a look at the run folders.
inline bool& keep_temp_dir() {
  static bool keep = false;
  return keep;
}

// The test process's temporary folder (created on first use, removed at exit unless a case
// failed); launch's run folders go under it too ($DMPFIELD_RUN_DIR is set per run).
inline const std::string& temp_dir() {
  static std::string dir;
  if (dir.empty()) {
    char pattern[] = "/tmp/dmpfield_integration_XXXXXX";
    assert_non_null(mkdtemp(pattern));
    dir = pattern;
    std::atexit([] {
      stop_leftover_children();
      if (keep_temp_dir()) {
        std::fprintf(stderr, "kept the test's folder %s\n", dir.c_str());
      } else {
        std::filesystem::remove_all(dir);
      }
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

// The last `count` lines of text.
inline std::string last_lines(const std::string& text, int count) {
  std::size_t start = text.size();
  for (int lines = 0; start > 0; --start) {
    if (text[start - 1] == '\n' && start != text.size() && ++lines == count) break;
  }
  std::string tail = text.substr(start);
  if (!tail.empty() && tail.back() != '\n') tail += '\n';
  return tail;
}

// Every run folder of start_launch, in start order.
inline std::vector<std::string>& run_dirs() {
  static std::vector<std::string> dirs;
  return dirs;
}

// After a failed case (test::on_failure): each run folder of the test and the last 20 lines of
// each process's log in it (<name>.log), so that the failure names its cause; the folder is kept.
inline void print_run_logs() {
  keep_temp_dir() = true;
  for (const std::string& dir : run_dirs()) {
    std::fprintf(stderr, "=== run folder %s\n", dir.c_str());
    std::vector<std::filesystem::path> logs;
    std::error_code error;
    for (const auto& entry : std::filesystem::directory_iterator(dir, error)) {
      if (entry.path().extension() == ".log") logs.push_back(entry.path());
    }
    std::sort(logs.begin(), logs.end());
    for (const auto& log : logs) {
      std::fprintf(stderr, "--- last lines of %s:\n%s", log.string().c_str(),
                   last_lines(read_text(log.string()), 20).c_str());
    }
  }
}

inline const bool g_print_run_logs_on_failure = (on_failure().push_back(print_run_logs), true);

// A predicate for LcmTestBus::wait_until: true once the file at path holds `text`; reads it at
// most every 50 ms (wait_until asks after every message).
inline std::function<bool()> file_contains(const std::string& path, const std::string& text) {
  return [path, text, next = 0.0]() mutable {
    if (wall_seconds() < next) return false;
    next = wall_seconds() + 0.05;
    return read_text(path).find(text) != std::string::npos;
  };
}

// Whether args hold arg (followed by value, when value is not empty).
inline bool has_arg(const std::vector<std::string>& args, const std::string& arg,
                    const std::string& value = "") {
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == arg && (value.empty() || (i + 1 < args.size() && args[i + 1] == value)))
      return true;
  }
  return false;
}

// config/sim.yaml with the URDF by absolute path and its lockstep_timeout (1 s of wall time)
// times time_scale(), written to temp_dir() once: under load a lockstep wait that times out makes
// the simulator step on without the planner's command, and the run no longer repeats exactly.
inline const std::string& scaled_sim_config() {
  static const std::string path = [] {
    std::string text = read_text(repo_path("config/sim.yaml"));
    const std::string urdf = "urdf: robots/iiwa14.urdf";
    const std::string wait = "lockstep_timeout: 1.0";
    if (text.find(urdf) == std::string::npos || text.find(wait) == std::string::npos) {
      std::fprintf(stderr, "config/sim.yaml: expected the lines '%s' and '%s'\n", urdf.c_str(),
                   wait.c_str());
      fail();
    }
    text.replace(text.find(urdf), urdf.size(), "urdf: " + repo_path("config/robots/iiwa14.urdf"));
    text.replace(text.find(wait), wait.size(), "lockstep_timeout: " + std::to_string(scaled(1.0)));
    return write_temp("sim_scaled.yaml", text);
  }();
  return path;
}

inline std::string planner_variant(const std::string& name, const std::string& file,
                                   const std::string& planner_lines);

// With a time_scale() above 1, a lockstep run's config/<name> gets planner.status_timeout =
// time_scale() s (at most 10): in lockstep the planner holds after max(status_timeout, 1 s) of
// wall time without a status, and a loaded machine that starves the simulator that long would
// change the run's path. Other configs (and configs that set status_timeout, or whose planner
// section is not last) are used as they are.
inline std::string scaled_planner_config(const std::string& config) {
  const std::string folder = repo_path("config/");
  if (config.rfind(folder, 0) != 0) return config;
  const std::string name = config.substr(folder.size());
  const std::string text = read_text(config);
  const std::size_t planner = text.find("\nplanner:\n");
  if (name.find('/') != std::string::npos || planner == std::string::npos ||
      text.find("status_timeout") != std::string::npos ||
      text.find("\n", planner + 1) == std::string::npos) {
    return config;
  }
  for (std::size_t at = text.find('\n', planner + 1); at + 1 < text.size();
       at = text.find('\n', at + 1)) {
    const char next = text[at + 1];
    if (next != ' ' && next != '#' && next != '\n') return config;  // planner is not last
    if (text.find('\n', at + 1) == std::string::npos) break;
  }
  return planner_variant(name, "scaled_" + name,
                         "  status_timeout: " + std::to_string(std::min(10.0, scaled(1.0))) + "\n");
}

// Starts tools/launch CONFIG args... with a run folder under temp_dir(). With a time_scale()
// above 1 the run's timeouts on the wall clock scale too, unless args set them: launch's
// --timeout (60 s with --lockstep, else 120 s), the ODE simulator's lockstep_timeout
// (scaled_sim_config()) and the planner's lockstep status timeout (scaled_planner_config()).
inline Script start_launch(const std::string& config, const std::vector<std::string>& args) {
  static int runs = 0;
  last_run_dir() = temp_dir() + "/run_" + std::to_string(++runs);
  run_dirs().push_back(last_run_dir());
  setenv("DMPFIELD_RUN_DIR", last_run_dir().c_str(), 1);
  const bool scale = time_scale() > 1.0;
  std::vector<std::string> all = {
      scale && has_arg(args, "--lockstep") ? scaled_planner_config(config) : config};
  all.insert(all.end(), args.begin(), args.end());
  if (scale) {
    if (!has_arg(args, "--timeout")) {
      all.insert(all.end(),
                 {"--timeout", std::to_string(scaled(has_arg(args, "--lockstep") ? 60.0 : 120.0))});
    }
    if (!has_arg(args, "--sim-config") && !has_arg(args, "--sim", "drake")) {
      all.insert(all.end(), {"--sim-config", scaled_sim_config()});
    }
  }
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

// The planner's line of the tick it was done: its time, goal errors (9 digits) and commands sent
// then. From its log, not from the monitor's summary: the monitor's numbers are those of the
// first PLANNER_STATE it received after the planner was done, which under load may come later
// (and the arm settles on meanwhile), so two lockstep runs that are the same tick for tick can
// differ there; this line cannot.
inline std::string done_line(const LaunchResult& run) {
  const std::string log = read_text(run.summary.text("run_dir") + "/dmp-planner.log");
  const std::size_t at = log.find("-> done (goal ");
  assert_true(at != std::string::npos);
  const std::size_t start = log.rfind('\n', at) + 1;
  return log.substr(start, log.find('\n', at) - start);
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
  // A relative `model:` file is found from the config's folder: written elsewhere, by absolute
  // path.
  for (std::size_t at = text.find("model: "); at != std::string::npos;
       at = text.find("model: ", at + 1)) {
    const std::size_t value = at + 7;
    if (value < text.size() && text[value] != '/') text.insert(value, repo_path("config/"));
  }
  if (text.back() != '\n') text += '\n';
  text += "  urdf: " + repo_path("config/robots/iiwa14.urdf") + "\n" + planner_lines;
  return write_temp(file, text);
}

// The whole-arm avoidance tests' (integration_arm, integration_shapes) judgement of one lockstep
// run of a 6-DOF motion of duration tau_s past an obstacle. Avoided: done with no contact, every
// link at least min_clearance from every obstacle, the flange within 5 mm and 0.02 rad of its
// goal by 1.7 tau, no message rejected, and the links' safety overrode the flange task in more
// than 100 ticks (PLANNER_STATE.safety_override), so the arm avoidance did act.
inline void expect_arm_avoided(const LaunchResult& run, double min_clearance, double tau_s) {
  const FlatJson& s = run.summary;
  assert_int_equal(run.exit_code, 0);
  assert_string_equal(s.text("state").c_str(), "done");
  assert_int_equal(static_cast<long long>(s.number("contacts")), 0);
  ASSERT_BELOW(min_clearance, s.number("min_arm_clearance_m"));
  ASSERT_BELOW(s.number("goal_position_error_m"), 5e-3);
  ASSERT_BELOW(s.number("goal_orientation_error_rad"), 0.02);
  ASSERT_BELOW(s.number("max_velocity_ratio"), 1.0 + 1e-9);
  ASSERT_BELOW(s.number("dmp_time_s"), 1.7 * tau_s);
  assert_int_equal(static_cast<long long>(s.number("messages_rejected")), 0);
  assert_true(s.number("safety_overrides") > 100.0);
}

// Hit: the launch failed with contacts counted by iiwa-sim, and the monitor's arm clearance below
// zero: the arm went into the obstacle.
inline void expect_arm_hit(const LaunchResult& run) {
  const FlatJson& s = run.summary;
  assert_int_equal(run.exit_code, 1);
  assert_true(s.number("contacts") > 0.0);
  ASSERT_BELOW(s.number("min_arm_clearance_m"), 0.0);
}

// config/<name> with the whole-arm avoidance switched off (the flange's fields unchanged).
inline std::string avoidance_off(const std::string& name) {
  return planner_variant(name, "off_" + name, "  arm_avoidance: {enabled: false}\n");
}

}  // namespace dmpfield::test
