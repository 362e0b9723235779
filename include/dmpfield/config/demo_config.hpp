// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// The `demo` section of a configuration: the demonstration a DMP learns from (report 1.2, 2.2;
/// config/README.md's tables are generated from demo_schema()).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dmpfield/config/config_node.hpp"
#include "dmpfield/config/schema.hpp"
#include "dmpfield/demo/generators.hpp"
#include "dmpfield/demo/trajectory.hpp"

namespace dmpfield {

/// The `demo.type` key: how the demonstration is made.
enum class DemoType {
  kMinAccel,  ///< cubic per dimension (report eq. 2.2), optionally with a SLERP orientation
  kSine,      ///< offset + amplitude sin(2 pi frequency t + phase) per dimension
  kSlerp,     ///< orientation only: SLERP between two quaternions (report eq. 2.8)
  kCsv,       ///< files: `t, y1..yD` (path) and/or `t, qw, qx, qy, qz` (orientation_path)
};

/// The name of type as the `demo.type` key spells it ("min_accel", "sine", "slerp", "csv").
const char* demo_type_name(DemoType type);

/// Bounds on what a demonstration may ask for, so that a typo cannot exhaust memory or time: the
/// position part's dimensions D (this one), the samples (kMaxDemoSamples) and the size of a csv
/// file (kMaxDemoFileBytes).
inline constexpr int kMaxDemoDimensions = 16;
/// Most samples of a demonstration: round(T / dt) + 1 generated, or rows of a csv file (1000 s at
/// 1 kHz).
inline constexpr long long kMaxDemoSamples = 1000001;
/// Largest csv demonstration file read (bytes).
inline constexpr std::uintmax_t kMaxDemoFileBytes = std::uintmax_t{64} << 20;

/// A position part (D >= 1 dimensions), an orientation part, or both (then D == 3 and both span
/// the same duration): one DiscreteDmp, QuaternionDmp or PoseDmp learns it.
struct Demonstration {
  DemoType type = DemoType::kMinAccel;  ///< the `demo.type` it was made with
  std::optional<Trajectory> position;   ///< samples of y(t), D dimensions (e.g. m), if any
  /// Orientation samples (unit quaternions, w, x, y, z in the files), if any.
  std::optional<OrientationTrajectory> orientation;

  /// D of the position part, 0 without one.
  int dimensions() const { return position ? position->dimensions() : 0; }
  /// T (s): the duration of either part. Precondition: at least one part is present.
  double duration() const { return position ? position->duration() : orientation->duration(); }
};

/// The `demo` map as written: `type` and the keys of that type (the other types' members stay
/// unset). Lists are empty and quaternions unset when absent; paths are resolved.
struct DemoKeys {
  DemoType type = DemoType::kMinAccel;  ///< `type`
  /// min_accel: start and goal (position units) and their velocities (units/s), D values each.
  Eigen::VectorXd start, goal, start_velocity, goal_velocity;
  /// sine: amplitude (position units), frequency (Hz), phase (rad), offset (position units).
  Eigen::VectorXd amplitude, frequency, phase, offset;
  /// min_accel, slerp: the orientations [w, x, y, z] at 0 and T (normalised).
  std::optional<Eigen::Quaterniond> start_orientation, goal_orientation;
  SlerpTimeLaw time_law = SlerpTimeLaw::kLinear;  ///< min_accel, slerp: the SLERP's time law
  double duration = 0.0;                          ///< s, T (required)
  double dt = 0.001;                              ///< s, sample spacing
  std::string path, orientation_path;             ///< csv: the files, resolved
};

/// The keys of the `demo` map: `type` (a choice) and, for each type, its own keys (allowed only
/// with that type), with the cross-key checks (a pose needs D = 3 and both orientations, the
/// duration covers 3 to kMaxDemoSamples samples, csv needs a file).
const Schema<DemoKeys>& demo_schema();

/// demo_schema()'s tables: "demo" (the `type` key) and one per type, "demo:type=min_accel", ...
std::vector<TableDoc> demo_tables();

/// Reads the `demo` map with demo_schema() and generates or loads the demonstration; csv paths are
/// relative to the configuration file, and name regular files of at most kMaxDemoFileBytes. D, the
/// number of samples are checked against the bounds above. Every part is validated
/// (Trajectory::validate); errors of the generators and csv readers become ConfigError naming the
/// file and the key. Start-up only (allocates, reads files).
Demonstration parse_demonstration(const ConfigNode& section);

}  // namespace dmpfield
