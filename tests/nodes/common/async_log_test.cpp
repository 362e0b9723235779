// SPDX-License-Identifier: BSD-3-Clause
// AsyncLog, the non-blocking log of the nodes' loops, with its writer thread: every line printed
// is either written whole or counted as dropped, lines keep their order, and print() never waits
// for a stalled reader. Built twice: as an ordinary unit test and under ThreadSanitizer
// (async_log_tsan), which fails on any data race between the loop and the writer.
#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "common/async_log.hpp"
#include "test_support.hpp"

namespace {

using dmpfield::nodes::AsyncLog;

std::string read_all(FILE* file) {
  std::rewind(file);
  std::string text;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof(buffer), file)) > 0) text.append(buffer, n);
  return text;
}

void every_line_is_written_whole_in_order_or_counted_dropped(void**) {
  FILE* file = std::tmpfile();
  assert_non_null(file);
  constexpr int kLines = 20000;
  long long dropped = 0;
  {
    AsyncLog log;
    for (int i = 0; i < kLines; ++i) log.print(file, "line %d of the loop\n", i);
    dropped = log.dropped();
  }  // the destructor writes what is queued
  const std::string text = read_all(file);
  std::fclose(file);
  int written = 0;
  int last = -1;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    assert_true(end != std::string::npos);
    int index = -1;
    char tail[32] = {};
    assert_int_equal(std::sscanf(text.c_str() + start, "line %d of the %31s", &index, tail), 2);
    assert_string_equal(tail, "loop");
    assert_true(index > last);  // in order, none twice
    last = index;
    ++written;
    start = end + 1;
  }
  assert_int_equal(written + dropped, kLines);
  assert_true(written >= AsyncLog::kSlots);  // at least one ring's worth got through
}

void print_never_waits_for_a_stalled_reader(void**) {
  int fds[2];
  assert_int_equal(pipe(fds), 0);
  fcntl(fds[1], F_SETPIPE_SZ, 4096);
  FILE* stalled = fdopen(fds[1], "w");
  assert_non_null(stalled);
  long long dropped = 0;
  {
    AsyncLog log;
    // Nobody reads the pipe: the writer blocks in fputs once it is full, the ring fills, and
    // print() must drop instead of waiting (a wait here would hang the test until its timeout).
    for (int i = 0; i < 100000; ++i) {
      log.print(stalled, "a line nobody reads, number %d, padded to fill the pipe quickly\n", i);
    }
    dropped = log.dropped();
    assert_true(dropped > 0);
    // Unblock the writer so that the destructor can finish: drain the pipe from here.
    const int reader = fds[0];
    fcntl(reader, F_SETFL, O_NONBLOCK);
    char buffer[65536];
    for (int spin = 0; spin < 2000; ++spin) {
      while (read(reader, buffer, sizeof(buffer)) > 0) {
      }
      usleep(1000);
    }
  }
  std::fclose(stalled);
  close(fds[0]);
  assert_true(dropped < 100000);
}

}  // namespace

DMPFIELD_TEST_MAIN(cmocka_unit_test(every_line_is_written_whole_in_order_or_counted_dropped),
                   cmocka_unit_test(print_never_waits_for_a_stalled_reader))
