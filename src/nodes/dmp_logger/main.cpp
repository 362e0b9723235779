// SPDX-License-Identifier: BSD-3-Clause
// dmp-logger: records the messages of an LCM network into an LCM log file, in LCM's own log
// format (lcm-logplayer, tools/replay, tools/plot and tools/view read it), until SIGINT or SIGTERM.
//
// Why not lcm-logger: LCM keeps at most 30 received messages per subscription that its handler
// has not taken yet and drops the rest without a word; lcm-logger keeps that default. A lockstep
// run, faster than real time, sends about 12 000 messages/s, and lcm-logger lost up to a third
// of a run's statuses here, which left tools/replay nothing to compare after the first loss.
// dmp-logger raises the subscription's queue to kQueueMessages and asks for the nodes' kernel
// receive buffer (with_receive_buffer). Events are written as they are handled (stdio-buffered)
// and flushed to the file every 100 ms and at exit.
#include <signal.h>
#include <time.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

#include <lcm/lcm-cpp.hpp>

#include "common/command_line.hpp"
#include "common/program_version.hpp"

namespace {

constexpr char kUsage[] =
    "usage: dmp-logger --log FILE [--channel REGEX] [--lcm-url URL]\n"
    "Records every message on the LCM network (the channels matching REGEX, default .*) into\n"
    "FILE (LCM's log format; an existing file is replaced) until SIGINT or SIGTERM, then prints\n"
    "the number of events and bytes written. --lcm-url: as for the nodes (default\n"
    "$LCM_DEFAULT_URL or LCM's multicast default, with the nodes' receive buffer).\n"
    "Exit codes: 0 after SIGINT or SIGTERM, 2 for a bad command line or a FILE that cannot be\n"
    "created, 1 when writing fails or LCM cannot start.\n";

// Received-but-unhandled messages LCM may hold for the subscription before it drops one (LCM's
// default, which lcm-logger keeps, is 30): a second and more of a lockstep run's traffic.
constexpr int kQueueMessages = 100000;
constexpr double kFlushPeriod = 0.1;  // s

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

double monotonic_seconds() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

class Recorder {
 public:
  explicit Recorder(lcm::LogFile& log) : log_(log) {}

  void handle(const lcm::ReceiveBuffer* buffer, const std::string& channel) {
    if (failed_) return;
    lcm::LogEvent event{};
    event.timestamp = buffer->recv_utime;
    event.channel = channel;
    event.datalen = static_cast<int32_t>(buffer->data_size);
    event.data = buffer->data;
    if (log_.writeEvent(&event) != 0) {
      failed_ = true;
      return;
    }
    ++events_;
    bytes_ += static_cast<long long>(buffer->data_size);
  }

  bool flush() { return !failed_ && std::fflush(log_.getFilePtr()) == 0; }
  bool failed() const { return failed_; }
  long long events() const { return events_; }
  long long bytes() const { return bytes_; }

 private:
  lcm::LogFile& log_;
  bool failed_ = false;
  long long events_ = 0;
  long long bytes_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  if (dmpfield::nodes::print_version(argc, argv, "dmp-logger")) return 0;
  using namespace dmpfield;
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  std::string path;
  std::string channel;
  std::string url;
  try {
    const nodes::CommandLine command_line(argc, argv, {"--log", "--channel", "--lcm-url"},
                                          {"--help"});
    if (command_line.has("--help")) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    path = command_line.text("--log", "");
    if (path.empty()) throw std::invalid_argument("--log: missing, expected the log file to write");
    channel = command_line.text("--channel", ".*");
    url = nodes::lcm_url(command_line);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s\n", nodes::usage_error_line("dmp-logger", e.what(), kUsage).c_str());
    return 2;
  }
  lcm::LogFile log(path, "w");
  if (!log.good()) {
    std::fprintf(stderr, "dmp-logger: --log %s: cannot create it (%s)\n", path.c_str(),
                 std::strerror(errno));
    return 2;
  }
  lcm::LCM lcm(url);
  if (!lcm.good()) {
    std::fprintf(stderr, "dmp-logger: LCM could not start on '%s'\n", url.c_str());
    return 1;
  }
  Recorder recorder(log);
  lcm::Subscription* subscription = lcm.subscribe(channel, &Recorder::handle, &recorder);
  if (subscription == nullptr || subscription->setQueueCapacity(kQueueMessages) != 0) {
    std::fprintf(stderr, "dmp-logger: cannot subscribe to '%s'\n", channel.c_str());
    return 1;
  }
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  std::printf("dmp-logger: recording '%s' from %s into %s\n", channel.c_str(), url.c_str(),
              path.c_str());
  double next_flush = monotonic_seconds() + kFlushPeriod;
  while (!g_stop && !recorder.failed()) {
    lcm.handleTimeout(static_cast<int>(kFlushPeriod * 1000));
    if (monotonic_seconds() >= next_flush) {
      recorder.flush();
      next_flush += kFlushPeriod;
    }
  }
  while (!recorder.failed() && lcm.handleTimeout(0) > 0) {
  }  // what LCM received before the signal
  if (!recorder.flush()) {
    std::fprintf(stderr, "dmp-logger: writing %s failed (%s) after %lld events\n", path.c_str(),
                 std::strerror(errno), recorder.events());
    return 1;
  }
  std::printf("dmp-logger: %lld events, %lld bytes of messages written to %s\n", recorder.events(),
              recorder.bytes(), path.c_str());
  return 0;
}
