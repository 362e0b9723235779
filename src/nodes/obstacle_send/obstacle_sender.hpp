// SPDX-License-Identifier: BSD-3-Clause
// obstacle-send: publishes obstacles_t messages with one entry on OBSTACLES, once or at a rate
// for a duration, moving the position by velocity * elapsed time.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <Eigen/Geometry>

#include "common/command_line.hpp"
#include "common/message_auth.hpp"
#include "dmpfield/obstacle_t.hpp"

namespace dmpfield::nodes {

struct ObstacleSendOptions {
  obstacle_t obstacle{};                  // the entry at time 0
  double rate = 0.0;                      // Hz; 0 = publish once
  double duration = 0.0;                  // s of repeated publication (with rate > 0)
  std::string lcm_url;                    // empty: LCM's default
  std::shared_ptr<const MessageKey> key;  // --key FILE: sign every message; null: unsigned
};

// Reads the options below from the command line (throws std::invalid_argument naming the flag,
// value and expectation):
//   --id N (required unless --remove-all), --position x,y,z (m, required for add/update),
//   --velocity vx,vy,vz (m/s, default 0), --radius r (m, >= 0, see --shape),
//   --field static|dynamic|steering|volumetric|modulation (default: the planner's),
//   --semi-axes a,b,c (m, each > 0, with --field volumetric: an ellipsoid; default the sphere;
//   only with --shape sphere),
//   --shape sphere|box|capsule|plane (default sphere; obstacle_t.shape) and its parameters, each
//   refused with another shape: --half-extents a,b,c (box, required, m, each > 0), --half-length
//   h (capsule, required, m, >= 0; its axis the local z), --rpy r,p,y (box, capsule; rad, fixed
//   axes x, y, z as URDF's: R = Rz(y) Ry(p) Rx(r); default the identity), --normal nx,ny,nz
//   (plane, required, nonzero, normalised; --position a point on the plane), --radius (a
//   sphere's, a capsule's (> 0), default 0.05; a box's rounding, a plane's offset, default 0),
//   --lambda L --beta B --eta E
//   --influence P (default: the planner's), --lifetime S (s, >= 0, default 0 = never expires),
//   --rate HZ (0 < HZ <= 10000) with --duration S (> 0), --remove, --remove-all, --lcm-url URL,
//   --key FILE (a key file, message_auth.hpp).
// The entry then passes check_obstacle (message_checks.hpp), the receivers' own checks.
ObstacleSendOptions parse_obstacle_send(const CommandLine& command_line);

// The obstacle_t shape code of "sphere", "box", "capsule", "plane"; nullopt for another name.
std::optional<int> shape_code(const std::string& name);

// The rotation of roll, pitch, yaw (rad) about the fixed axes x, y, z (URDF's rpy):
// Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Quaterniond quaternion_of_rpy(double roll, double pitch, double yaw);

// The entry at `elapsed` seconds: position + velocity * elapsed, other fields unchanged.
obstacle_t obstacle_at(const obstacle_t& obstacle, double elapsed);

// Flags obstacle-send accepts, for CommandLine.
const std::vector<std::string>& obstacle_send_options();
const std::vector<std::string>& obstacle_send_switches();

}  // namespace dmpfield::nodes
