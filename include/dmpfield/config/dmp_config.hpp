// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// The `dmp` section of a configuration: the parameters shared by every DMP and the temporal
/// scale (config/README.md's table is generated from dmp_schema()).
#pragma once

#include <limits>

#include "dmpfield/config/config_node.hpp"
#include "dmpfield/config/schema.hpp"
#include "dmpfield/dmp/parameters.hpp"

namespace dmpfield {

/// The `dmp` section as read.
struct DmpConfig {
  DmpParameters parameters;  ///< shared by every DMP of the experiment
  double time_scale = 1.0;   ///< tau = time_scale * T, T the demonstration's duration (s); > 0
  /// The "no progress" detector (coupling/progress.hpp); NaN = the default relative to the
  /// motion: 2 % of |g - y0| / tau, 0.1 tau and 1 % of |g - y0|.
  double stall_speed = std::numeric_limits<double>::quiet_NaN();     ///< position/s, > 0
  double stall_time = std::numeric_limits<double>::quiet_NaN();      ///< s, > 0
  double goal_tolerance = std::numeric_limits<double>::quiet_NaN();  ///< position, > 0
};

/// The keys of the `dmp` map (each optional, defaults as in DmpParameters), validated with
/// DmpParameters::validate after reading.
const Schema<DmpConfig>& dmp_schema();

/// Reads the `dmp` map with dmp_schema(). A null or absent section gives the defaults.
/// Throws ConfigError naming the file, the key, the value and the expected range.
DmpConfig parse_dmp(const ConfigNode& section);

}  // namespace dmpfield
