// SPDX-License-Identifier: BSD-3-Clause
// An offline experiment of dmp-rollout: the sections of one configuration file (dmp, demo,
// rollout, obstacles; config/README.md) and the DMP learned from its demonstration.
#pragma once

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dmp_rollout/rollout_config.hpp"
#include "dmpfield/config/config_node.hpp"
#include "dmpfield/config/demo_config.hpp"
#include "dmpfield/config/dmp_config.hpp"
#include "dmpfield/config/model_file.hpp"
#include "dmpfield/config/schema_doc.hpp"
#include "dmpfield/coupling/obstacle_field.hpp"
#include "dmpfield/dmp/discrete_dmp.hpp"
#include "dmpfield/dmp/pose_dmp.hpp"
#include "dmpfield/dmp/quaternion_dmp.hpp"
#include "dmpfield/dmp/rhythmic_dmp.hpp"

namespace dmpfield::rollout {

struct Experiment {
  ConfigNode root;  // the file, for messages about its sections
  DmpConfig dmp;
  Demonstration demo;
  RolloutConfig rollout;
  std::vector<Obstacle> obstacles;  // act on the position part, D entries each
  // dmp.type rhythmic: the demonstration's period (s), dmp.period or estimated; NaN otherwise.
  double period = std::numeric_limits<double>::quiet_NaN();
  // dmp.model: the learned DMP read from the file (then demo is its demonstration), else null.
  std::shared_ptr<const DmpModel> model;
};

// Reads and checks a configuration file. The top level holds the sections dmp, demo (required),
// rollout and obstacles; any other key is an error. Throws ConfigError.
Experiment load_experiment(const std::string& path);
Experiment parse_experiment(const ConfigNode& root);

// The tables of every key dmp-rollout reads (`dmp-rollout --print-schema`, config/README.md).
std::vector<TableDoc> schema_tables();

// The DMP learned from the demonstration: a DiscreteDmp for a position part alone, a QuaternionDmp
// for an orientation part alone, a PoseDmp for both, a RhythmicDmp with dmp.type rhythmic (exactly
// one is set).
struct LearnedDmp {
  std::optional<RhythmicDmp> rhythmic;
  std::optional<DiscreteDmp> position;
  std::optional<QuaternionDmp> orientation;
  std::optional<PoseDmp> pose;
};

// Learns with the dmp section's parameters; a demonstration the DMP cannot learn from is a
// ConfigError naming the file and the demo section.
LearnedDmp learn(const Experiment& experiment);

}  // namespace dmpfield::rollout
