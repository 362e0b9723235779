// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Learned DMPs as files (docs/model_file.md): a JSON document with `"schema": "dmpfield.model"`
/// and `"version": 1` holding the DMP's type and parameters (each with its unit), its weights,
/// the demonstration's start, goal and duration, the samples it was learned from, the control mode,
/// the robot and where the demonstration came from. Saving and loading allocate (start-up only);
/// the loader is strict: a missing, extra or out-of-range key is a ConfigError naming the file, the
/// key, the value and what was expected.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dmpfield/config/config_node.hpp"
#include "dmpfield/config/demo_config.hpp"
#include "dmpfield/config/dmp_config.hpp"
#include "dmpfield/demo/trajectory.hpp"
#include "dmpfield/dmp/discrete_dmp.hpp"
#include "dmpfield/dmp/parameters.hpp"
#include "dmpfield/dmp/pose_dmp.hpp"
#include "dmpfield/dmp/quaternion_dmp.hpp"
#include "dmpfield/dmp/rhythmic_dmp.hpp"
#include "dmpfield/planner/planner_settings.hpp"

namespace dmpfield {

/// The `schema` value of a model file.
inline constexpr const char* kModelSchema = "dmpfield.model";
/// The newest `version` this library reads and the one it writes. Version 2 adds the `rhythmic`
/// key (type rhythmic); version 1 files (without it) still load.
inline constexpr int kModelVersion = 2;
/// The largest model file read (bytes).
inline constexpr std::uintmax_t kMaxModelFileBytes = std::uintmax_t{64} << 20;

/// `type`: which DMP the file holds.
enum class ModelType {
  kDiscrete,    ///< a D-dimensional DiscreteDmp (positions in m, or joints in rad)
  kQuaternion,  ///< a QuaternionDmp (orientation only)
  kPose,        ///< a PoseDmp: 3-D position (m) and orientation on one phase
  kRhythmic,    ///< a RhythmicDmp of the control point's position (m; version 2)
};

/// `mode`: the control mode the DMP was learned for (dmp-planner's `planner.mode`), or none.
enum class ModelMode { kNone, kPose, kPosition, kJoint };

const char* model_type_name(ModelType type);  ///< "discrete", "quaternion", "pose", "rhythmic"
const char* model_mode_name(ModelMode mode);  ///< "none", "pose", "position", "joint"
/// The model mode of a planner mode: kPose, kPosition, kJoint.
ModelMode model_mode(ControlMode mode);

/// One input the demonstration was read from.
struct ModelSource {
  std::string path;    ///< as given to the learner
  std::string sha256;  ///< 64 lowercase hex digits of the file's SHA-256
};

/// Where the demonstration came from and what was done to it (`provenance`).
struct ModelProvenance {
  std::string tool;                  ///< the program and version that wrote the file
  std::string input;                 ///< "dmpfield", "drake", "csv" or "config"
  std::string channel;               ///< the LCM channel, "" for csv and config
  std::vector<ModelSource> sources;  ///< the inputs (several: learned together)
  int segment = 0;                   ///< the automatic segment used (1-based), 0: none
  double from = 0.0;                 ///< s, the segment's start in the input's time
  double to = 0.0;                   ///< s, its end (to == from == 0: the whole input)
  std::string filter = "none";       ///< "none" or "savitzky_golay"
  int filter_window = 0;             ///< samples (odd), 0 with no filter
  int filter_order = 0;              ///< polynomial degree, 0 with no filter
  double rate = 0.0;                 ///< Hz of the resampled demonstration, 0: as recorded
};

/// A learned DMP with what it was learned from. Exactly the parts of `type` are set.
struct DmpModel {
  ModelType type = ModelType::kDiscrete;
  ModelMode mode = ModelMode::kNone;
  DmpParameters parameters;                          ///< beta_z is written resolved (beta())
  double time_scale = 1.0;                           ///< tau = time_scale * T of the demonstration
  std::shared_ptr<const DiscreteDmp> position;       ///< kDiscrete
  std::shared_ptr<const QuaternionDmp> orientation;  ///< kQuaternion
  std::shared_ptr<const PoseDmp> pose;               ///< kPose
  std::shared_ptr<const RhythmicDmp> rhythmic;       ///< kRhythmic (parameters unused)
  /// The demonstration the weights were fitted to (its positions and orientations; velocities are
  /// not stored): the planner's re-entry path and dmp-rollout's comparison.
  std::optional<Trajectory> demo_position;
  std::optional<OrientationTrajectory> demo_orientation;
  std::string urdf;                 ///< the robot's URDF file name (no folder), "" for none
  std::vector<std::string> joints;  ///< the chain's joint names, empty for none
  ModelProvenance provenance;
};

/// One key of a model file (`dmp-learn --print-schema`, config/README.md): the loader takes the
/// keys of each map from this table (a missing or extra key is refused against it) and the unit
/// of each quantity whose unit is fixed; `range` says what the loader checks.
struct ModelSchemaKey {
  const char* key;    ///< path: "parameters.alpha_z"; a list's entries: "provenance.sources[].path"
  const char* type;   ///< "string", "integer", "number", "quantity of ...", "map", "list of ..."
  const char* unit;   ///< a quantity's `unit` value ("" when the key is not a quantity)
  const char* range;  ///< the values accepted
  int since = 1;      ///< the first version with the key
};

/// Every key of a model file of version kModelVersion (`since` <= it), maps before their keys.
const std::vector<ModelSchemaKey>& model_schema();
/// model_schema() as a Markdown table (key, type, unit, range) with a line on quantities.
std::string model_schema_markdown();

/// The model's demonstration as a config's `demo` (type csv: the samples it stores), which the
/// planner uses as its re-entry path and dmp-rollout as its reference.
Demonstration model_demonstration(const DmpModel& model);

/// The model of a learned DMP and its demonstration: the type follows from the parts present (a
/// position and an orientation: pose). Throws std::invalid_argument when the parts do not match.
DmpModel make_model(const DmpParameters& parameters, double time_scale,
                    const std::optional<Trajectory>& position,
                    const std::optional<OrientationTrajectory>& orientation);

/// The model of a rhythmic DMP learned from a periodic 3-D position demonstration (period in s,
/// NaN: estimated); an orientation, if given, is stored with the demonstration (the planner holds
/// its first sample in pose mode). Throws std::invalid_argument when the learning rejects it.
DmpModel make_rhythmic_model(const RhythmicParameters& parameters, double period, double time_scale,
                             const Trajectory& position,
                             const std::optional<OrientationTrajectory>& orientation);

/// The model as a JSON document (numbers written to round-trip exactly).
std::string model_to_json(const DmpModel& model);
/// Writes model_to_json() to path; ConfigError naming the path when it cannot be written.
void save_model(const DmpModel& model, const std::string& path);

/// Reads a model file (at most kMaxModelFileBytes): ConfigError "`path`: `key`[ = value]:
/// expected ..." for a file that is not JSON, a missing, extra or out-of-range key, another
/// schema or a newer version, and for weights the DMP rejects.
DmpModel load_model(const std::string& path);
/// The same for a document in memory; source names it in the errors.
DmpModel parse_model(const std::string& text, const std::string& source);

/// The file of a configuration's `dmp.model` key (dmp_section: the `dmp` map), read with
/// load_model; its errors are ConfigError naming the configuration file and key, then the model
/// file's key.
DmpModel load_model_key(const ConfigNode& dmp_section);

/// Reads a configuration's `dmp` map (dmp_schema()) into config; with `model` the model file is
/// loaded first (load_model_key) and returned, and a rhythmic model reads the map as `type:
/// rhythmic` (the file gives the type), so that the keys of a rhythmic run (`amplitude`, `anchor`,
/// `cycles`) are taken with it. Null without `model`. ConfigError as dmp_schema() and
/// load_model_key.
std::shared_ptr<const DmpModel> read_dmp_section(const ConfigNode& dmp_section, DmpConfig& config);

/// The model's DMP type against an expected mode: "" when it fits, else why not.
std::string model_mode_mismatch(const DmpModel& model, ModelMode expected, int joints);

}  // namespace dmpfield
