// SPDX-License-Identifier: BSD-3-Clause
// obstacle-send: publishes an obstacle on OBSTACLES (see obstacle_sender.hpp).
#include <time.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "common/channels.hpp"
#include "common/command_line.hpp"
#include "common/message_auth.hpp"
#include "common/program_version.hpp"
#include "common/sender.hpp"
#include "dmpfield/obstacles_t.hpp"
#include "obstacle_send/obstacle_sender.hpp"

namespace {

constexpr char kUsage[] =
    "usage: obstacle-send --id N --position x,y,z [--velocity vx,vy,vz] [--radius r]\n"
    "                     [--shape sphere|box|capsule|plane] [--half-extents a,b,c]\n"
    "                     [--half-length h] [--rpy r,p,y] [--normal nx,ny,nz]\n"
    "                     [--field static|dynamic|steering|volumetric|modulation]\n"
    "                     [--semi-axes a,b,c] [--lambda L --beta B --eta E --influence P]\n"
    "                     [--lifetime S] [--rate HZ --duration S] [--remove | --remove-all]\n"
    "                     [--key FILE] [--lcm-url URL]\n"
    "Publishes one obstacles_t on OBSTACLES, or one every 1/HZ s for S s with the position moved\n"
    "by velocity * elapsed time. Units: m, m/s, s, rad. Unset gains mean the planner's defaults.\n"
    "--shape (default sphere; include/dmpfield/EQUATIONS.md, \"Shapes\"): every shape is a core\n"
    "dilated by --radius, and the whole solid moves with --velocity:\n"
    "  sphere   --position its centre, --radius r >= 0 (default 0.05);\n"
    "  box      --half-extents a,b,c (each > 0, required) about --position, turned by --rpy;\n"
    "           --radius rounds its edges (default 0);\n"
    "  capsule  the segment --position -/+ --half-length h (>= 0, required) along its local z,\n"
    "           turned by --rpy; --radius r > 0 (default 0.05);\n"
    "  plane    the half-space behind the plane through --position with the outward --normal\n"
    "           (required, normalised); --radius moves it out by that much (default 0).\n"
    "--rpy r,p,y: roll, pitch, yaw about the fixed x, y, z axes (URDF's), default 0,0,0. An "
    "option\n"
    "of another shape is refused. The receivers refuse a solid that overlaps the arm, and one\n"
    "outside their obstacle_bounds (docs/security.md).\n"
    "--field: the obstacle's coupling method (include/dmpfield/EQUATIONS.md; obstacle_t.field\n"
    "codes 1-5); unset: the planner's planner.obstacle_defaults.field. --semi-axes a,b,c (m, each\n"
    "> 0, with --field volumetric and a sphere): an ellipsoid along the world's x, y, z; unset: "
    "the\n"
    "sphere of --radius. The gains of steering, volumetric and modulation are the planner's\n"
    "defaults.\n"
    "--key FILE: sign every message with the shared key of the nodes (docs/security.md,\n"
    "\"Who may command the arm\"). Exit codes: 0 sent, 2 bad command line or key file, 1 LCM\n"
    "failure.\n";

double seconds(clockid_t clock) {
  timespec now{};
  clock_gettime(clock, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

void sleep_until(double deadline) {
  timespec target{};
  target.tv_sec = static_cast<time_t>(deadline);
  target.tv_nsec = static_cast<long>((deadline - static_cast<double>(target.tv_sec)) * 1e9);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &target, nullptr) == EINTR) {
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (dmpfield::nodes::print_version(argc, argv, "obstacle-send")) return 0;
  using namespace dmpfield;
  nodes::ObstacleSendOptions options;
  try {
    const nodes::CommandLine command_line(argc, argv, nodes::obstacle_send_options(),
                                          nodes::obstacle_send_switches());
    if (command_line.has("--help")) {
      std::fputs(kUsage, stdout);
      return 0;
    }
    options = nodes::parse_obstacle_send(command_line);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s\n",
                 nodes::usage_error_line("obstacle-send", e.what(), kUsage).c_str());
    return 2;
  }

  lcm::LCM lcm(options.lcm_url);
  if (!lcm.good()) {
    std::fprintf(stderr, "obstacle-send: LCM failed to start with URL '%s'\n",
                 options.lcm_url.c_str());
    return 1;
  }
  obstacles_t message{};
  nodes::SenderStamp stamp;  // one sender id for the run, sequence 1, 2, ...
  message.num_obstacles = 1;
  message.obstacles.resize(1);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(message.getEncodedSize()));
  const double start = seconds(CLOCK_MONOTONIC);
  const long long count =
      options.rate > 0.0 ? static_cast<long long>(std::floor(options.duration * options.rate)) + 1
                         : 1;
  for (long long i = 0; i < count; ++i) {
    const double elapsed = options.rate > 0.0 ? static_cast<double>(i) / options.rate : 0.0;
    sleep_until(start + elapsed);
    message.utime = static_cast<std::int64_t>(std::llround(seconds(CLOCK_REALTIME) * 1e6));
    message.obstacles[0] = nodes::obstacle_at(options.obstacle, elapsed);
    stamp.stamp(message);
    const int size =
        nodes::encode_signed(message, bytes.data(), static_cast<int>(bytes.size()),
                             nodes::kObstaclesChannel, options.key.get(), message.utime);
    if (size < 0 || lcm.publish(nodes::kObstaclesChannel, bytes.data(), size) != 0) {
      std::fprintf(stderr, "obstacle-send: publishing %s failed\n", nodes::kObstaclesChannel);
      return 1;
    }
  }
  return 0;
}
