// SPDX-License-Identifier: BSD-3-Clause
#include "common/lcm_loop.hpp"

#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <time.h>

#include <csignal>

namespace dmpfield::nodes {
namespace {

volatile std::sig_atomic_t g_stop = 0;

void on_stop_signal(int) { g_stop = 1; }

}  // namespace

bool use_realtime_priority(int priority) {
  sched_param parameters{};
  parameters.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &parameters) != 0) return false;
  mlockall(MCL_CURRENT | MCL_FUTURE);
  return true;
}

double monotonic_seconds() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

std::int64_t arrival_utime(const lcm::ReceiveBuffer* buffer) {
  if (buffer->recv_utime > 0) return buffer->recv_utime;
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1000000 + now.tv_nsec / 1000;
}

StopSignals::StopSignals() {
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, &wait_mask_);
  sigdelset(&wait_mask_, SIGINT);
  sigdelset(&wait_mask_, SIGTERM);
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool StopSignals::requested() { return g_stop != 0; }

LcmLoop::LcmLoop(lcm::LCM& lcm, const StopSignals& signals)
    : lcm_(lcm), fd_(lcm.good() ? lcm.getFileno() : -1), wait_mask_(signals.wait_mask()) {
  if (!lcm.good()) throw std::runtime_error("LCM is not available (check --lcm-url and the route)");
  // Wake at the deadline, not up to 50 us after it (Linux's default timer slack).
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
}

void LcmLoop::wait_and_handle(double seconds) {
  timespec timeout{};
  timeout.tv_sec = static_cast<time_t>(seconds);
  timeout.tv_nsec = static_cast<long>((seconds - static_cast<double>(timeout.tv_sec)) * 1e9);
  pollfd descriptor{fd_, POLLIN, 0};
  const int ready = ppoll(&descriptor, 1, &timeout, &wait_mask_);
  if (ready < 0 && errno != EINTR) {
    throw std::runtime_error(std::string("ppoll on the LCM socket failed: ") +
                             std::strerror(errno));
  }
  if (ready > 0 && lcm_.handle() != 0) throw std::runtime_error("LCM handle() failed");
}

}  // namespace dmpfield::nodes
