// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// The `dmp` section of a configuration: the parameters shared by every DMP and the temporal
/// scale (config/README.md's table is generated from dmp_schema()).
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "dmpfield/config/config_node.hpp"
#include "dmpfield/config/schema.hpp"
#include "dmpfield/dmp/parameters.hpp"
#include "dmpfield/dmp/rhythmic_dmp.hpp"

namespace dmpfield {

/// `dmp.type`: a discrete DMP (to a goal) or a rhythmic one (a periodic motion around an anchor).
enum class DmpType { kDiscrete, kRhythmic };

/// The keys of `dmp` that only `type: rhythmic` allows (include/dmpfield/dmp/rhythmic_dmp.hpp).
struct RhythmicKeys {
  double period = std::numeric_limits<double>::quiet_NaN();       ///< s, NaN: estimated
  double basis_width = std::numeric_limits<double>::quiet_NaN();  ///< h, NaN: 2.5 N
  double amplitude = 1.0;  ///< factor on the demonstration's oscillation, >= 0
  /// Centre of the oscillation (position units); empty: the demonstration's mean. Inline storage
  /// of at most kMaxDemoDimensions (16) numbers.
  Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, 16, 1> anchor;
  double cycles = 5.0;         ///< how many periods dmp-rollout rolls out, > 0
  double retarget_gain = 2.0;  ///< alpha_g of the anchor and amplitude filters, > 0
};

/// The `dmp` section as read.
struct DmpConfig {
  DmpType type = DmpType::kDiscrete;  ///< `type`
  DmpParameters parameters;  ///< shared by every DMP of the experiment (the discrete ones' all)
  RhythmicKeys rhythmic;     ///< with type rhythmic
  double time_scale = 1.0;   ///< tau = time_scale * T, T the demonstration's duration (s); > 0
  /// The "no progress" detector (coupling/progress.hpp); NaN = the default relative to the
  /// motion: 2 % of |g - y0| / tau, 0.1 tau and 1 % of |g - y0|.
  double stall_speed = std::numeric_limits<double>::quiet_NaN();     ///< position/s, > 0
  double stall_time = std::numeric_limits<double>::quiet_NaN();      ///< s, > 0
  double goal_tolerance = std::numeric_limits<double>::quiet_NaN();  ///< position, > 0
  /// A learned DMP file (model_file.hpp, docs/model_file.md), resolved; empty: learn from `demo`.
  /// With it, the learning keys (gains, basis, regression) come from the file and may not be given.
  std::string model;
};

/// The keys of `dmp` that a model file fixes (they may not be given with `model`).
const std::vector<std::string>& dmp_learning_keys();

/// The keys of the `dmp` map (each optional, defaults as in DmpParameters), validated with
/// DmpParameters::validate after reading.
const Schema<DmpConfig>& dmp_schema();

/// The parameters of a rhythmic DMP of the section: alpha_z, beta_z, n_basis, regression,
/// regularization and substeps from `parameters`, the width and gain from `rhythmic`.
RhythmicParameters rhythmic_parameters(const DmpConfig& config);

/// Reads the `dmp` map with dmp_schema(). A null or absent section gives the defaults.
/// Throws ConfigError naming the file, the key, the value and the expected range.
DmpConfig parse_dmp(const ConfigNode& section);

}  // namespace dmpfield
