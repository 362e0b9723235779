// SPDX-License-Identifier: BSD-3-Clause
// Log lines from a real-time loop without blocking it on I/O: print() formats into a fixed ring
// of line slots (no allocation) and a background thread writes them to stdout or stderr. When
// the ring is full (the reader of the output stalls) lines are dropped and counted, never waited
// for. One producer thread (the loop and the LCM handlers it calls) and the writer thread.
#pragma once

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdarg>
#include <cstdio>
#include <mutex>
#include <thread>

namespace dmpfield::nodes {

class AsyncLog {
 public:
  static constexpr int kSlots = 256;
  static constexpr int kLineBytes = 320;

  AsyncLog();
  ~AsyncLog();  // writes what is queued, then stops the writer
  AsyncLog(const AsyncLog&) = delete;
  AsyncLog& operator=(const AsyncLog&) = delete;

  // printf-style; a line longer than kLineBytes - 1 is cut. Never blocks, never allocates.
  __attribute__((format(printf, 3, 4))) void print(FILE* stream, const char* format, ...);

  long long dropped() const { return dropped_.load(); }

 private:
  struct Slot {
    FILE* stream = nullptr;
    char text[kLineBytes];
  };
  void write_loop();

  std::array<Slot, kSlots> slots_;
  std::atomic<long long> head_{0};  // next slot to fill (producer)
  std::atomic<long long> tail_{0};  // next slot to write (writer)
  std::atomic<long long> dropped_{0};
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::condition_variable wake_;
  std::thread writer_;
};

}  // namespace dmpfield::nodes
