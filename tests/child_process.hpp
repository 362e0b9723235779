// SPDX-License-Identifier: BSD-3-Clause
// A child process of a test: start a program of $DMPFIELD_BIN (or any path) in the background,
// wait until it catches a signal, stop it with SIGTERM (to that process only), wait for its exit
// with a timeout that scales with $DMPFIELD_TEST_TIME_SCALE (test_support.hpp).
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace dmpfield::test {

// Monotonic wall time (s).
inline double wall_seconds() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Polls the child pid every pause_ns until it exits: its exit code (-1 after a signal), or nullopt
// when it still runs after timeout_s (times time_scale()).
inline std::optional<int> wait_exit(pid_t pid, double timeout_s, long pause_ns) {
  const double deadline = wall_seconds() + scaled(timeout_s);
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (wall_seconds() > deadline) return std::nullopt;
    const timespec pause{0, pause_ns};
    nanosleep(&pause, nullptr);
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline std::string bin_path(const std::string& name) {
  const char* bin = std::getenv("DMPFIELD_BIN");
  assert_non_null(bin);
  return std::string(bin) + "/" + name;
}

class ChildProcess {
 public:
  // Starts bin_path(name) (name itself when it holds a '/') with args, in the folder cwd (the
  // test's when empty); its stderr goes to a pipe when capture_stderr, else it is inherited.
  // stdout is inherited.
  ChildProcess(const std::string& name, const std::vector<std::string>& args, bool capture_stderr,
               const std::string& cwd = "") {
    std::vector<std::string> argv_strings = {name.find('/') == std::string::npos ? bin_path(name)
                                                                                 : name};
    argv_strings.insert(argv_strings.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& arg : argv_strings) argv.push_back(arg.data());
    argv.push_back(nullptr);
    int pipe_fds[2] = {-1, -1};
    if (capture_stderr) assert_int_equal(pipe(pipe_fds), 0);
    pid_ = fork();
    assert_true(pid_ >= 0);
    if (pid_ == 0) {
      // A failed assertion ends the test by longjmp, skipping destructors: the kernel stops the
      // child when the test process exits.
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (capture_stderr) {
        dup2(pipe_fds[1], STDERR_FILENO);
        close(pipe_fds[0]);
        close(pipe_fds[1]);
      }
      if (!cwd.empty() && chdir(cwd.c_str()) != 0) {
        std::fprintf(stderr, "cannot enter %s\n", cwd.c_str());
        _exit(127);
      }
      execv(argv[0], argv.data());
      std::fprintf(stderr, "cannot start %s\n", argv[0]);
      _exit(127);
    }
    if (capture_stderr) {
      close(pipe_fds[1]);
      stderr_fd_ = pipe_fds[0];
    }
  }

  ~ChildProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    if (stderr_fd_ >= 0) close(stderr_fd_);
  }

  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // Waits up to timeout_s (times time_scale()) for the exit; returns the exit code, -1 after a
  // signal or a timeout (the child is then killed).
  int wait(double timeout_s) {
    const std::optional<int> code = wait_exit(pid_, timeout_s, 2000000);
    if (!code) {
      std::fprintf(stderr, "child %d did not exit within %g s\n", static_cast<int>(pid_),
                   scaled(timeout_s));
      kill(pid_, SIGKILL);  // as documented: so that read_stderr() sees the pipe's end
      waitpid(pid_, nullptr, 0);
      pid_ = -1;
      return -1;
    }
    pid_ = -1;
    return *code;
  }

  // Waits up to timeout_s (times time_scale()) until the child catches signal (its /proc status
  // lists it in SigCgt).
  bool catches(int signal, double timeout_s) {
    const double deadline = wall_seconds() + scaled(timeout_s);
    const std::string path = "/proc/" + std::to_string(pid_) + "/status";
    while (wall_seconds() < deadline) {
      std::FILE* file = std::fopen(path.c_str(), "r");
      if (file == nullptr) return false;
      char line[256];
      unsigned long long caught = 0;
      while (std::fgets(line, sizeof(line), file) != nullptr) {
        if (std::sscanf(line, "SigCgt: %llx", &caught) == 1) break;
      }
      std::fclose(file);
      if ((caught >> (signal - 1)) & 1ULL) return true;
      const timespec pause{0, 2000000};
      nanosleep(&pause, nullptr);
    }
    return false;
  }

  // SIGTERM, then wait().
  int stop(double timeout_s = 10.0) {
    kill(pid_, SIGTERM);
    return wait(timeout_s);
  }

  // Everything the child wrote to stderr (capture_stderr; call after it exited).
  std::string read_stderr() {
    std::string text;
    char buffer[4096];
    ssize_t count = 0;
    while ((count = read(stderr_fd_, buffer, sizeof(buffer))) > 0) {
      text.append(buffer, static_cast<std::size_t>(count));
    }
    return text;
  }

 private:
  pid_t pid_ = -1;
  int stderr_fd_ = -1;
};

}  // namespace dmpfield::test
