// SPDX-License-Identifier: BSD-3-Clause
#include "common/async_log.hpp"

namespace dmpfield::nodes {

AsyncLog::AsyncLog() : writer_([this] { write_loop(); }) {}

AsyncLog::~AsyncLog() {
  stop_.store(true);
  wake_.notify_one();
  writer_.join();
}

void AsyncLog::print(FILE* stream, const char* format, ...) {
  const long long head = head_.load(std::memory_order_relaxed);
  if (head - tail_.load(std::memory_order_acquire) >= kSlots) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  Slot& slot = slots_[head % kSlots];
  slot.stream = stream;
  va_list arguments;
  va_start(arguments, format);
  std::vsnprintf(slot.text, kLineBytes, format, arguments);
  va_end(arguments);
  head_.store(head + 1, std::memory_order_release);
  wake_.notify_one();
}

void AsyncLog::write_loop() {
  for (;;) {
    long long tail = tail_.load(std::memory_order_relaxed);
    while (tail == head_.load(std::memory_order_acquire)) {
      if (stop_.load()) return;
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait_for(lock, std::chrono::milliseconds(50));
    }
    const Slot& slot = slots_[tail % kSlots];
    std::fputs(slot.text, slot.stream);
    std::fflush(slot.stream);
    tail_.store(tail + 1, std::memory_order_release);
  }
}

}  // namespace dmpfield::nodes
