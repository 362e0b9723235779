// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Demonstrations from CSV files.
#pragma once

#include <string>

#include "dmpfield/demo/trajectory.hpp"

namespace dmpfield {

/// Reads `t, y1, ..., yD` rows (comma separated, an optional header row of names, '#' comments).
/// Derivatives are left empty (DMP learning takes them by finite differences). Throws
/// std::runtime_error naming the file, the line and what was expected.
Trajectory load_trajectory_csv(const std::string& path);

/// Reads `t, qw, qx, qy, qz` rows; quaternions are normalised (each must be unit to 1e-3).
OrientationTrajectory load_orientation_csv(const std::string& path);

}  // namespace dmpfield
