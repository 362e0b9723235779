/// @file
/// The `dmp` section of a configuration: the parameters shared by every DMP and the temporal
/// scale (config/README.md documents every key).
#pragma once

#include "dmpfield/config/config_node.hpp"
#include "dmpfield/dmp/parameters.hpp"

namespace dmpfield {

struct DmpConfig {
  DmpParameters parameters;
  double time_scale = 1.0;  // tau = time_scale * T, T the demonstration's duration (s)
};

// Reads the `dmp` map (keys alpha_z, beta_z, alpha_x, n_basis, time_scale, forcing_scaling,
// forcing_gate, gate_window, regression, regularization, substeps; each optional, defaults as in
// DmpParameters) and validates it. A null or absent section gives the defaults.
// Throws ConfigError naming the file, the key, the value and the expected range.
DmpConfig parse_dmp(const ConfigNode& section);

}  // namespace dmpfield
