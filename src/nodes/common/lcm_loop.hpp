// SPDX-License-Identifier: BSD-3-Clause
// The event loop shared by the LCM nodes: a monotonic clock, SIGINT/SIGTERM handling that
// always interrupts a wait, and handling LCM messages until a deadline without ever blocking
// past it.
#pragma once

#include <poll.h>
#include <signal.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

#include <lcm/lcm-cpp.hpp>

namespace dmpfield::nodes {

// CLOCK_MONOTONIC in seconds.
double monotonic_seconds();

// When a received message arrived (us since the Unix epoch): LCM's receive time of the datagram
// (ReceiveBuffer::recv_utime, taken by LCM's receive thread when the datagram was read from the
// socket), or now when LCM gave none. A message's freshness is judged at its arrival, so one that
// queued while the node was busy (a loaded machine) is not taken for stale.
std::int64_t arrival_utime(const lcm::ReceiveBuffer* buffer);

// Runs this thread (and the threads it starts later, such as LCM's receive thread) under
// SCHED_FIFO at `priority` (1..99) with all memory locked, so that a loaded machine does not
// delay its ticks. Needs root or CAP_SYS_NICE; returns false (and changes nothing) when refused.
bool use_realtime_priority(int priority);

// Blocks SIGINT and SIGTERM in this thread (and the threads it starts later, such as LCM's)
// except inside LcmLoop's waits, so a stop request always ends a wait at once.
// Install once, first thing in main().
class StopSignals {
 public:
  StopSignals();
  static bool requested();
  const sigset_t& wait_mask() const { return wait_mask_; }

 private:
  sigset_t wait_mask_;
};

class LcmLoop {
 public:
  // Throws std::runtime_error when LCM is not good().
  LcmLoop(lcm::LCM& lcm, const StopSignals& signals);

  // Handles messages until the monotonic time `deadline` (s), a stop request or done().
  // Throws std::runtime_error when polling or LCM fails.
  template <class Done>
  void handle_until(double deadline, Done done) {
    while (!StopSignals::requested() && !done()) {
      const double remaining = deadline - monotonic_seconds();
      if (remaining <= 0.0) return;
      wait_and_handle(remaining);
    }
  }
  void handle_until(double deadline) {
    handle_until(deadline, [] { return false; });
  }

 private:
  void wait_and_handle(double seconds);

  lcm::LCM& lcm_;
  int fd_;
  const sigset_t& wait_mask_;
};

}  // namespace dmpfield::nodes
