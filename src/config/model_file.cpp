// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/config/model_file.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <nlohmann/json.hpp>

namespace dmpfield {
namespace {

using nlohmann::json;

constexpr const char* kQuaternionUnit = "quaternion [w, x, y, z]";
// Bounds so that a corrupt file cannot ask for unbounded memory.
constexpr int kMaxModelDimensions = 64;
constexpr long long kMaxModelSamples = 1000001;

// The unit of the position part of a model in mode.
const char* position_unit(ModelMode mode) {
  switch (mode) {
    case ModelMode::kPose:
    case ModelMode::kPosition:
      return "m";
    case ModelMode::kJoint:
      return "rad";
    case ModelMode::kNone:
      break;
  }
  return "position";
}

std::string velocity_unit(ModelMode mode) { return std::string(position_unit(mode)) + "/s"; }

// The schema: every key, in the order written. `M` is the position unit of the mode: m (pose,
// position) or rad (joint); `D` the position part's dimensions, `N` parameters.n_basis, `S` the
// demonstration's samples.
const std::vector<ModelSchemaKey> kSchema = {
    {"schema", "string", "", "\"dmpfield.model\""},
    {"version", "integer", "", "1 (a newer version is refused, naming it)"},
    {"type", "string", "", "discrete, quaternion, pose or rhythmic (version 2)"},
    {"mode", "string", "", "none, pose, position or joint (the planner's planner.mode)"},
    {"parameters", "map or null", "",
     "the DMP's parameters (dmp section of the configuration); null exactly for type rhythmic"},
    {"parameters.alpha_z", "quantity of a number", "1", "> 0"},
    {"parameters.beta_z", "quantity of a number", "1", "> 0 (written resolved)"},
    {"parameters.alpha_x", "quantity of a number", "1", "> 0"},
    {"parameters.n_basis", "quantity of an integer", "basis functions", "[2, 1000]"},
    {"parameters.forcing_scaling", "string", "", "none or goal_minus_start"},
    {"parameters.forcing_gate", "string", "", "none or after_tau"},
    {"parameters.gate_window", "quantity of a number", "fraction of tau", "> 0"},
    {"parameters.regression", "string", "", "least_squares or locally_weighted"},
    {"parameters.regularization", "quantity of a number", "1", ">= 0"},
    {"parameters.substeps", "quantity of an integer", "per step", "[1, 1000]"},
    {"parameters.time_scale", "quantity of a number", "1", "> 0 (tau = time_scale T)"},
    {"position", "map or null", "", "null exactly for types quaternion and rhythmic"},
    {"position.dimensions", "integer", "", "D in [1, 64] (3 in modes pose and position)"},
    {"position.weights", "quantity of N lists of D numbers", "M", "finite"},
    {"position.start", "quantity of D numbers", "M", "finite"},
    {"position.goal", "quantity of D numbers", "M", "finite"},
    {"position.start_velocity", "quantity of D numbers", "M/s", "finite"},
    {"position.duration", "quantity of a number", "s", "> 0 (the demonstration's T)"},
    {"orientation", "map or null", "", "null exactly for types discrete and rhythmic"},
    {"orientation.weights", "quantity of N lists of 3 numbers", "rad", "finite"},
    {"orientation.start", "quantity of 4 numbers", "quaternion [w, x, y, z]",
     "|q| within 1e-5 of 1"},
    {"orientation.goal", "quantity of 4 numbers", "quaternion [w, x, y, z]",
     "|q| within 1e-5 of 1"},
    {"orientation.start_velocity", "quantity of 3 numbers", "rad/s", "finite"},
    {"orientation.duration", "quantity of a number", "s", "> 0"},
    {"rhythmic", "map or null", "", "type rhythmic: the rhythmic DMP; else null", 2},
    {"rhythmic.parameters", "map", "", "the rhythmic DMP's parameters", 2},
    {"rhythmic.parameters.alpha_z", "quantity of a number", "1", "> 0", 2},
    {"rhythmic.parameters.beta_z", "quantity of a number", "1", "> 0 (written resolved)", 2},
    {"rhythmic.parameters.n_basis", "quantity of an integer", "basis functions", "[2, 1000]", 2},
    {"rhythmic.parameters.basis_width", "quantity of a number", "1/rad^2", "> 0 (written resolved)",
     2},
    {"rhythmic.parameters.regression", "string", "", "least_squares or locally_weighted", 2},
    {"rhythmic.parameters.regularization", "quantity of a number", "1", ">= 0", 2},
    {"rhythmic.parameters.substeps", "quantity of an integer", "per step", "[1, 1000]", 2},
    {"rhythmic.parameters.retarget_gain", "quantity of a number", "1", "> 0", 2},
    {"rhythmic.parameters.time_scale", "quantity of a number", "1", "> 0 (tau = time_scale T)", 2},
    {"rhythmic.dimensions", "integer", "", "D = 3 (the control point's position)", 2},
    {"rhythmic.weights", "quantity of N lists of D numbers", "M", "finite", 2},
    {"rhythmic.period", "quantity of a number", "s", "> 0 (the demonstration's)", 2},
    {"rhythmic.anchor", "quantity of D numbers", "M", "finite (g of the demonstration)", 2},
    {"rhythmic.start", "quantity of D numbers", "M", "finite", 2},
    {"rhythmic.start_velocity", "quantity of D numbers", "M/s", "finite", 2},
    {"demonstration", "map", "", "the samples learned from"},
    {"demonstration.t", "quantity of S numbers", "s", "3 to 1000001 increasing times"},
    {"demonstration.position", "quantity of S lists of D numbers, or null", "M",
     "null exactly for type quaternion"},
    {"demonstration.orientation", "quantity of S lists of 4 numbers, or null",
     "quaternion [w, x, y, z]",
     "null for type discrete, required for quaternion and pose, either for rhythmic (its first "
     "sample is held in pose mode); |q| within 1e-5 of 1"},
    {"robot", "map", "", "the robot learned on"},
    {"robot.urdf", "string", "", "the URDF's file name, \"\" for none"},
    {"robot.joints", "list of strings", "", "at most 64 non-empty joint names (mode joint: D)"},
    {"provenance", "map", "", "where the demonstration came from"},
    {"provenance.tool", "string", "", "non-empty: the program and version"},
    {"provenance.input", "string", "", "dmpfield, drake, csv or config"},
    {"provenance.channel", "string", "", "the LCM channel, \"\" for csv and config"},
    {"provenance.sources", "list of maps", "", "at most 1000 inputs"},
    {"provenance.sources[].path", "string", "", "non-empty"},
    {"provenance.sources[].sha256", "string", "", "64 lowercase hexadecimal digits"},
    {"provenance.segment", "integer", "", "[0, 1000000], 0: no automatic segment"},
    {"provenance.from", "quantity of a number", "s", "finite"},
    {"provenance.to", "quantity of a number", "s", ">= from"},
    {"provenance.filter", "string", "", "none or savitzky_golay"},
    {"provenance.filter_window", "quantity of an integer", "samples",
     "odd in [3, 10001]; 0 with filter none"},
    {"provenance.filter_order", "integer", "", "[0, filter_window - 1]; 0 with filter none"},
    {"provenance.rate", "quantity of a number", "Hz", ">= 0 (0: as recorded)"},
};

// The keys of the map at schema path `section` ("" the top level) in a file of `version`.
std::vector<const char*> schema_keys(const std::string& section, int version) {
  std::vector<const char*> keys;
  const std::string prefix = section.empty() ? "" : section + ".";
  for (const ModelSchemaKey& k : kSchema) {
    if (k.since > version) continue;
    const std::string key = k.key;
    if (key.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = key.substr(prefix.size());
    if (!rest.empty() && rest.find('.') == std::string::npos) keys.push_back(k.key);
  }
  return keys;
}

const ModelSchemaKey& schema_key(const std::string& path) {
  for (const ModelSchemaKey& k : kSchema) {
    if (path == k.key) return k;
  }
  throw std::logic_error("model schema: no key " + path);
}

// ---- writing -------------------------------------------------------------------------------

json quantity(json value, const std::string& unit) {
  return json{{"value", std::move(value)}, {"unit", unit}};
}

json vector_json(const Eigen::VectorXd& v) {
  json out = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v[i]);
  return out;
}

json matrix_json(const Eigen::MatrixXd& m) {
  json out = json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) out.push_back(vector_json(m.row(r).transpose()));
  return out;
}

json quaternion_json(const Eigen::Quaterniond& q) { return json{q.w(), q.x(), q.y(), q.z()}; }

json parameters_json(const DmpParameters& p, double time_scale) {
  return json{
      {"alpha_z", quantity(p.alpha_z, "1")},
      {"beta_z", quantity(p.beta(), "1")},
      {"alpha_x", quantity(p.alpha_x, "1")},
      {"n_basis", quantity(p.n_basis, "basis functions")},
      {"forcing_scaling", to_string(p.forcing_scaling)},
      {"forcing_gate", to_string(p.forcing_gate)},
      {"gate_window", quantity(p.gate_window, "fraction of tau")},
      {"regression", to_string(p.regression)},
      {"regularization", quantity(p.regularization, "1")},
      {"substeps", quantity(p.substeps, "per step")},
      {"time_scale", quantity(time_scale, "1")},
  };
}

json discrete_json(const DiscreteDmp& dmp, ModelMode mode) {
  const std::string unit = position_unit(mode);
  return json{
      {"dimensions", dmp.dimensions()},
      {"weights", quantity(matrix_json(dmp.forcing().weights()), unit)},
      {"start", quantity(vector_json(dmp.demo_start()), unit)},
      {"goal", quantity(vector_json(dmp.demo_goal()), unit)},
      {"start_velocity", quantity(vector_json(dmp.demo_start_velocity()), velocity_unit(mode))},
      {"duration", quantity(dmp.demo_duration(), "s")},
  };
}

json quaternion_dmp_json(const QuaternionDmp& dmp) {
  return json{
      {"weights", quantity(matrix_json(dmp.forcing().weights()), "rad")},
      {"start", quantity(quaternion_json(dmp.demo_start()), kQuaternionUnit)},
      {"goal", quantity(quaternion_json(dmp.demo_goal()), kQuaternionUnit)},
      {"start_velocity", quantity(vector_json(dmp.demo_start_velocity()), "rad/s")},
      {"duration", quantity(dmp.demo_duration(), "s")},
  };
}

json rhythmic_json(const RhythmicDmp& dmp, ModelMode mode, double time_scale) {
  const RhythmicParameters& p = dmp.parameters();
  const std::string unit = position_unit(mode);
  return json{
      {"parameters", json{{"alpha_z", quantity(p.alpha_z, "1")},
                          {"beta_z", quantity(p.beta(), "1")},
                          {"n_basis", quantity(p.n_basis, "basis functions")},
                          {"basis_width", quantity(p.width(), "1/rad^2")},
                          {"regression", to_string(p.regression)},
                          {"regularization", quantity(p.regularization, "1")},
                          {"substeps", quantity(p.substeps, "per step")},
                          {"retarget_gain", quantity(p.retarget_gain, "1")},
                          {"time_scale", quantity(time_scale, "1")}}},
      {"dimensions", dmp.dimensions()},
      {"weights", quantity(matrix_json(dmp.weights()), unit)},
      {"period", quantity(dmp.period(), "s")},
      {"anchor", quantity(vector_json(dmp.demo_anchor()), unit)},
      {"start", quantity(vector_json(dmp.demo_start()), unit)},
      {"start_velocity", quantity(vector_json(dmp.demo_start_velocity()), velocity_unit(mode))},
  };
}

json demonstration_json(const DmpModel& model) {
  json out;
  const Eigen::VectorXd& t =
      model.demo_position ? model.demo_position->t : model.demo_orientation->t;
  out["t"] = quantity(vector_json(t), "s");
  out["position"] = nullptr;
  out["orientation"] = nullptr;
  if (model.demo_position) {
    out["position"] = quantity(matrix_json(model.demo_position->y), position_unit(model.mode));
  }
  if (model.demo_orientation) {
    json rows = json::array();
    for (const Eigen::Quaterniond& q : model.demo_orientation->q)
      rows.push_back(quaternion_json(q));
    out["orientation"] = quantity(std::move(rows), kQuaternionUnit);
  }
  return out;
}

json provenance_json(const ModelProvenance& p) {
  json sources = json::array();
  for (const ModelSource& s : p.sources)
    sources.push_back(json{{"path", s.path}, {"sha256", s.sha256}});
  return json{
      {"tool", p.tool},
      {"input", p.input},
      {"channel", p.channel},
      {"sources", std::move(sources)},
      {"segment", p.segment},
      {"from", quantity(p.from, "s")},
      {"to", quantity(p.to, "s")},
      {"filter", p.filter},
      {"filter_window", quantity(p.filter_window, "samples")},
      {"filter_order", p.filter_order},
      {"rate", quantity(p.rate, "Hz")},
  };
}

// ---- reading -------------------------------------------------------------------------------

// A node of the document with its key path, for messages in the format of config_node.hpp:
// "file: key.path = value: expected ...".
class Node {
 public:
  Node(const json& value, std::string source, std::string path, std::string section = "",
       int version = kModelVersion)
      : value_(&value),
        source_(std::move(source)),
        path_(std::move(path)),
        section_(std::move(section)),
        version_(version) {}

  // The same node read as a file of `version` (the keys of schema_keys_only).
  Node with_version(int version) const { return Node(*value_, source_, path_, section_, version); }

  [[noreturn]] void fail(const std::string& expected) const {
    std::string text = value_text();
    if (text.size() > 60) text = text.substr(0, 57) + "...";
    throw ConfigError(source_ + ": " + where() + " = " + text + ": expected " + expected);
  }
  [[noreturn]] void fail_with(const std::string& message) const {
    throw ConfigError(source_ + ": " + where() + ": " + message);
  }

  // The map's keys must be exactly those of the schema's map at this node's section.
  void schema_keys_only() const {
    std::vector<std::string> keys;
    const std::size_t skip = section_.empty() ? 0 : section_.size() + 1;
    for (const char* key : schema_keys(section_, version_)) keys.emplace_back(key + skip);
    exact_keys(keys);
  }
  void exact_keys(std::initializer_list<const char*> keys) const {
    exact_keys(std::vector<std::string>(keys.begin(), keys.end()));
  }
  // The map's keys must be exactly `keys`: a missing one and an extra one are errors.
  void exact_keys(const std::vector<std::string>& keys) const {
    if (!value_->is_object()) fail("a map");
    std::string list;
    for (const std::string& key : keys) list += (list.empty() ? "" : ", ") + key;
    for (const auto& item : value_->items()) {
      bool known = false;
      for (const std::string& key : keys) known = known || item.key() == key;
      if (!known) {
        throw ConfigError(source_ + ": " + child_path(item.key()) +
                          ": unknown key (expected one of: " + list + ")");
      }
    }
    for (const std::string& key : keys) {
      if (!value_->contains(key)) {
        throw ConfigError(source_ + ": " + child_path(key) + ": missing key (expected " + key +
                          " in " + where() + ")");
      }
    }
  }

  Node operator[](const char* key) const {
    return Node(value_->at(key), source_, child_path(key),
                section_.empty() ? std::string(key) : section_ + "." + key, version_);
  }
  Node operator[](std::size_t i) const {
    return Node((*value_)[i], source_, path_ + "[" + std::to_string(i) + "]", section_ + "[]",
                version_);
  }

  bool is_null() const { return value_->is_null(); }
  bool is_array() const { return value_->is_array(); }
  std::size_t size() const { return value_->size(); }

  double number(const Range& range) const {
    if (!value_->is_number()) fail("a number" + range.describe());
    const double v = value_->get<double>();
    if (!std::isfinite(v) || !range.contains(v)) fail("a number" + range.describe());
    return v;
  }
  int integer(long long min, long long max) const {
    const std::string expected =
        "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
    if (!value_->is_number_integer()) fail(expected);
    const long long v = value_->get<long long>();
    if (v < min || v > max) fail(expected);
    return static_cast<int>(v);
  }
  std::string string(bool allow_empty = true) const {
    if (!value_->is_string()) fail(allow_empty ? "a string" : "a non-empty string");
    std::string s = value_->get<std::string>();
    if (!allow_empty && s.empty()) fail("a non-empty string");
    return s;
  }
  template <class E>
  E choice(std::initializer_list<std::pair<const char*, E>> options) const {
    std::string names;
    for (const auto& o : options) names += (names.empty() ? "" : ", ") + std::string(o.first);
    if (value_->is_string()) {
      const std::string s = value_->get<std::string>();
      for (const auto& o : options) {
        if (s == o.first) return o.second;
      }
    }
    fail("one of: " + names);
  }
  // A list of count numbers (count < 0: any length within max), each in range.
  Eigen::VectorXd vector(long long count, long long max, const Range& range) const {
    const std::string expected = count >= 0 ? "a list of " + std::to_string(count) + " numbers"
                                            : "a list of 1 to " + std::to_string(max) + " numbers";
    if (!value_->is_array()) fail(expected);
    if (count >= 0 ? static_cast<long long>(size()) != count
                   : size() < 1 || static_cast<long long>(size()) > max) {
      fail(expected);
    }
    Eigen::VectorXd v(static_cast<Eigen::Index>(size()));
    for (std::size_t i = 0; i < size(); ++i)
      v[static_cast<Eigen::Index>(i)] = (*this)[i].number(range);
    return v;
  }
  // rows lists of cols numbers each (rows < 0: 1 to max_rows of them).
  Eigen::MatrixXd matrix(long long rows, long long max_rows, long long cols) const {
    const std::string expected = (rows >= 0 ? "a list of " + std::to_string(rows)
                                            : "a list of 1 to " + std::to_string(max_rows)) +
                                 " lists of " + std::to_string(cols) + " numbers";
    if (!value_->is_array()) fail(expected);
    if (rows >= 0 ? static_cast<long long>(size()) != rows
                  : size() < 1 || static_cast<long long>(size()) > max_rows) {
      fail(expected);
    }
    Eigen::MatrixXd m(static_cast<Eigen::Index>(size()), static_cast<Eigen::Index>(cols));
    for (std::size_t r = 0; r < size(); ++r) {
      m.row(static_cast<Eigen::Index>(r)) = (*this)[r].vector(cols, cols, Range::any()).transpose();
    }
    return m;
  }
  Eigen::Quaterniond quaternion() const {
    const Eigen::VectorXd v = vector(4, 4, Range::any());
    const double norm = v.norm();
    if (std::fabs(norm - 1.0) > 1e-5) fail("a unit quaternion [w, x, y, z] (|q| within 1e-5 of 1)");
    return Eigen::Quaterniond(v[0], v[1], v[2], v[3]);
  }

  // A {"value": ..., "unit": the schema's unit} map: its value.
  Node quantity(const char* key) const {
    const Node q = (*this)[key];
    return quantity(key, schema_key(q.section_).unit);
  }
  // A {"value": ..., "unit": unit} map: its value.
  Node quantity(const char* key, const std::string& unit) const {
    const Node q = (*this)[key];
    q.exact_keys({"value", "unit"});
    const Node u = q["unit"];
    if (!u.value_->is_string() || u.value_->get<std::string>() != unit) fail_unit(u, unit);
    return q["value"];
  }

  // The value as JSON when it is short and flat; a nested list or map is summarised instead (no
  // recursion into a deep document).
  std::string value_text() const {
    if (value_->is_object()) return "{...} (a map of " + std::to_string(value_->size()) + " keys)";
    if (value_->is_array()) {
      bool flat = value_->size() <= 8;
      for (const json& item : *value_) flat = flat && item.is_primitive();
      if (!flat) return "[...] (a list of " + std::to_string(value_->size()) + " entries)";
    }
    return value_->dump();
  }

  const std::string& source() const { return source_; }
  std::string where() const { return path_.empty() ? "(top level)" : path_; }

 private:
  static void fail_unit(const Node& u, const std::string& unit) { u.fail("\"" + unit + "\""); }
  std::string child_path(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }

  const json* value_;
  std::string source_;
  std::string path_;
  std::string section_;  // the schema path (list indices as [])
  int version_;          // the file's version
};

DmpParameters read_parameters(const Node& n, double& time_scale) {
  n.schema_keys_only();
  DmpParameters p;
  p.alpha_z = n.quantity("alpha_z").number(Range::positive());
  p.beta_z = n.quantity("beta_z").number(Range::positive());
  p.alpha_x = n.quantity("alpha_x").number(Range::positive());
  p.n_basis = n.quantity("n_basis").integer(2, kMaxBasisFunctions);
  p.forcing_scaling = n["forcing_scaling"].choice<ForcingScaling>(
      {{"none", ForcingScaling::kNone}, {"goal_minus_start", ForcingScaling::kGoalMinusStart}});
  p.forcing_gate = n["forcing_gate"].choice<ForcingGate>(
      {{"none", ForcingGate::kNone}, {"after_tau", ForcingGate::kAfterTau}});
  p.gate_window = n.quantity("gate_window").number(Range::positive());
  p.regression =
      n["regression"].choice<Regression>({{"least_squares", Regression::kLeastSquares},
                                          {"locally_weighted", Regression::kLocallyWeighted}});
  p.regularization = n.quantity("regularization").number(Range::non_negative());
  p.substeps = n.quantity("substeps").integer(1, 1000);
  time_scale = n.quantity("time_scale").number(Range::positive());
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    n.fail_with(e.what());
  }
  return p;
}

template <class Make>
auto checked(const Node& n, Make&& make) {
  try {
    return make();
  } catch (const std::invalid_argument& e) {
    n.fail_with(e.what());
  }
}

DiscreteDmp read_discrete(const Node& n, const DmpParameters& p, ModelMode mode, int& dimensions) {
  n.schema_keys_only();
  dimensions = n["dimensions"].integer(1, kMaxModelDimensions);
  const std::string unit = position_unit(mode);
  const Eigen::MatrixXd w = n.quantity("weights", unit).matrix(p.n_basis, p.n_basis, dimensions);
  const Eigen::VectorXd start =
      n.quantity("start", unit).vector(dimensions, dimensions, Range::any());
  const Eigen::VectorXd goal =
      n.quantity("goal", unit).vector(dimensions, dimensions, Range::any());
  const Eigen::VectorXd v0 = n.quantity("start_velocity", velocity_unit(mode))
                                 .vector(dimensions, dimensions, Range::any());
  const double duration = n.quantity("duration").number(Range::positive());
  return checked(n, [&] { return DiscreteDmp(p, w, start, goal, v0, duration); });
}

QuaternionDmp read_quaternion(const Node& n, const DmpParameters& p) {
  n.schema_keys_only();
  const Eigen::MatrixXd w = n.quantity("weights").matrix(p.n_basis, p.n_basis, 3);
  const Eigen::Quaterniond start = n.quantity("start").quaternion();
  const Eigen::Quaterniond goal = n.quantity("goal").quaternion();
  const Eigen::Vector3d v0 = n.quantity("start_velocity").vector(3, 3, Range::any());
  const double duration = n.quantity("duration").number(Range::positive());
  return checked(n, [&] { return QuaternionDmp(p, w, start, goal, v0, duration); });
}

std::shared_ptr<const RhythmicDmp> read_rhythmic(const Node& n, ModelMode mode, double& time_scale,
                                                 int& dimensions) {
  n.schema_keys_only();
  const Node pn = n["parameters"];
  pn.schema_keys_only();
  RhythmicParameters p;
  p.alpha_z = pn.quantity("alpha_z").number(Range::positive());
  p.beta_z = pn.quantity("beta_z").number(Range::positive());
  p.n_basis = pn.quantity("n_basis").integer(2, kMaxBasisFunctions);
  p.basis_width = pn.quantity("basis_width").number(Range::positive());
  p.regression =
      pn["regression"].choice<Regression>({{"least_squares", Regression::kLeastSquares},
                                           {"locally_weighted", Regression::kLocallyWeighted}});
  p.regularization = pn.quantity("regularization").number(Range::non_negative());
  p.substeps = pn.quantity("substeps").integer(1, 1000);
  p.retarget_gain = pn.quantity("retarget_gain").number(Range::positive());
  time_scale = pn.quantity("time_scale").number(Range::positive());
  dimensions = n["dimensions"].integer(1, kMaxModelDimensions);
  const std::string unit = position_unit(mode);
  const Eigen::MatrixXd w = n.quantity("weights", unit).matrix(p.n_basis, p.n_basis, dimensions);
  const double period = n.quantity("period").number(Range::positive());
  const Eigen::VectorXd anchor =
      n.quantity("anchor", unit).vector(dimensions, dimensions, Range::any());
  const Eigen::VectorXd start =
      n.quantity("start", unit).vector(dimensions, dimensions, Range::any());
  const Eigen::VectorXd v0 = n.quantity("start_velocity", velocity_unit(mode))
                                 .vector(dimensions, dimensions, Range::any());
  return checked(
      n, [&] { return std::make_shared<const RhythmicDmp>(p, w, period, anchor, start, v0); });
}

void read_demonstration(const Node& n, DmpModel& m, int dimensions) {
  n.schema_keys_only();
  const Node t_node = n.quantity("t");
  const Eigen::VectorXd t = t_node.vector(-1, kMaxModelSamples, Range::any());
  if (t.size() < 3) t_node.fail("at least 3 sample times");
  for (Eigen::Index i = 1; i < t.size(); ++i) {
    if (!(t[i] > t[i - 1])) t_node[static_cast<std::size_t>(i)].fail("a time after the one before");
  }
  const long long samples = t.size();
  const bool with_position = m.type != ModelType::kQuaternion;
  // A rhythmic model may store the demonstration's orientation (held in pose mode) or not.
  const bool with_orientation =
      m.type == ModelType::kRhythmic ? !n["orientation"].is_null() : m.type != ModelType::kDiscrete;
  if (with_position) {
    Trajectory demo;
    demo.t = t;
    demo.y = n.quantity("position", position_unit(m.mode)).matrix(samples, samples, dimensions);
    m.demo_position = std::move(demo);
  } else if (!n["position"].is_null()) {
    n["position"].fail("null (a quaternion DMP has no position part)");
  }
  if (with_orientation) {
    const Node rows = n.quantity("orientation");
    if (!rows.is_null() && rows.size() != static_cast<std::size_t>(samples)) {
      rows.fail("a list of " + std::to_string(samples) + " quaternions (one per time in t)");
    }
    OrientationTrajectory demo;
    demo.t = t;
    const Eigen::MatrixXd q = rows.matrix(samples, samples, 4);
    for (Eigen::Index r = 0; r < q.rows(); ++r) {
      const Eigen::Quaterniond quat(q(r, 0), q(r, 1), q(r, 2), q(r, 3));
      if (std::fabs(quat.norm() - 1.0) > 1e-5) {
        rows[static_cast<std::size_t>(r)].fail("a unit quaternion [w, x, y, z] (to 1e-5)");
      }
      demo.q.push_back(quat);
    }
    m.demo_orientation = std::move(demo);
  } else if (!n["orientation"].is_null()) {
    n["orientation"].fail("null (a discrete DMP has no orientation part)");
  }
}

void read_robot(const Node& n, DmpModel& m) {
  n.schema_keys_only();
  m.urdf = n["urdf"].string();
  const Node joints = n["joints"];
  if (!joints.is_array() || joints.size() > static_cast<std::size_t>(kMaxModelDimensions)) {
    joints.fail("a list of at most " + std::to_string(kMaxModelDimensions) + " joint names");
  }
  for (std::size_t i = 0; i < joints.size(); ++i) m.joints.push_back(joints[i].string(false));
}

bool is_hex_digest(const std::string& s) {
  if (s.size() != 64) return false;
  for (char c : s) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

void read_provenance(const Node& n, ModelProvenance& p) {
  n.schema_keys_only();
  p.tool = n["tool"].string(false);
  p.input = n["input"].string(false);
  if (p.input != "dmpfield" && p.input != "drake" && p.input != "csv" && p.input != "config") {
    n["input"].fail("one of: dmpfield, drake, csv, config");
  }
  p.channel = n["channel"].string();
  const Node sources = n["sources"];
  if (!sources.is_array() || sources.size() > 1000) sources.fail("a list of at most 1000 sources");
  for (std::size_t i = 0; i < sources.size(); ++i) {
    const Node s = sources[i];
    s.schema_keys_only();
    ModelSource source;
    source.path = s["path"].string(false);
    source.sha256 = s["sha256"].string(false);
    if (!is_hex_digest(source.sha256)) s["sha256"].fail("64 lowercase hexadecimal digits");
    p.sources.push_back(std::move(source));
  }
  p.segment = n["segment"].integer(0, 1000000);
  p.from = n.quantity("from").number(Range::any());
  p.to = n.quantity("to").number(Range::at_least(p.from));
  p.filter = n["filter"].string(false);
  if (p.filter != "none" && p.filter != "savitzky_golay") {
    n["filter"].fail("one of: none, savitzky_golay");
  }
  const bool filtered = p.filter != "none";
  p.filter_window = n.quantity("filter_window").integer(filtered ? 3 : 0, filtered ? 10001 : 0);
  if (filtered && p.filter_window % 2 == 0) n["filter_window"].fail("an odd number of samples");
  p.filter_order = n["filter_order"].integer(0, filtered ? p.filter_window - 1 : 0);
  p.rate = n.quantity("rate").number(Range::non_negative());
}

DmpModel read_model(const Node& root) {
  // schema and version first, so that a newer file is refused for its version and not for the
  // keys it adds.
  {
    const Node schema = root["schema"];
    if (schema.string() != kModelSchema) schema.fail("\"" + std::string(kModelSchema) + "\"");
    const Node version = root["version"];
    if (!version.is_null()) {
      const int v = version.integer(1, 1000000);
      if (v > kModelVersion) {
        version.fail_with("version " + std::to_string(v) + " is newer than this program reads (" +
                          std::to_string(kModelVersion) +
                          "): upgrade dmpfield or learn the model again");
      }
    }
  }
  const int file_version = root["version"].integer(1, kModelVersion);
  const Node top = root.with_version(file_version);
  top.schema_keys_only();
  DmpModel m;
  m.type = file_version >= 2
               ? top["type"].choice<ModelType>({{"discrete", ModelType::kDiscrete},
                                                {"quaternion", ModelType::kQuaternion},
                                                {"pose", ModelType::kPose},
                                                {"rhythmic", ModelType::kRhythmic}})
               : top["type"].choice<ModelType>({{"discrete", ModelType::kDiscrete},
                                                {"quaternion", ModelType::kQuaternion},
                                                {"pose", ModelType::kPose}});
  m.mode = top["mode"].choice<ModelMode>({{"none", ModelMode::kNone},
                                          {"pose", ModelMode::kPose},
                                          {"position", ModelMode::kPosition},
                                          {"joint", ModelMode::kJoint}});
  const bool rhythmic = m.type == ModelType::kRhythmic;
  if (rhythmic) {
    if (!top["parameters"].is_null()) top["parameters"].fail("null (type rhythmic)");
  } else {
    m.parameters = read_parameters(top["parameters"], m.time_scale);
  }
  if (file_version >= 2 && !rhythmic && !top["rhythmic"].is_null()) {
    top["rhythmic"].fail("null (type " + std::string(model_type_name(m.type)) + ")");
  }
  int dimensions = 0;
  std::optional<DiscreteDmp> position;
  std::optional<QuaternionDmp> orientation;
  if (m.type == ModelType::kQuaternion || rhythmic) {
    if (!top["position"].is_null()) {
      top["position"].fail("null (type " + std::string(model_type_name(m.type)) + ")");
    }
  } else {
    position.emplace(read_discrete(top["position"], m.parameters, m.mode, dimensions));
  }
  if (m.type == ModelType::kDiscrete || rhythmic) {
    if (!top["orientation"].is_null()) {
      top["orientation"].fail("null (type " + std::string(model_type_name(m.type)) + ")");
    }
  } else {
    orientation.emplace(read_quaternion(top["orientation"], m.parameters));
  }
  if (rhythmic) m.rhythmic = read_rhythmic(top["rhythmic"], m.mode, m.time_scale, dimensions);
  read_demonstration(top["demonstration"], m, dimensions);
  read_robot(top["robot"], m);
  read_provenance(top["provenance"], m.provenance);
  switch (m.type) {
    case ModelType::kDiscrete:
      m.position = std::make_shared<const DiscreteDmp>(std::move(*position));
      break;
    case ModelType::kQuaternion:
      m.orientation = std::make_shared<const QuaternionDmp>(std::move(*orientation));
      break;
    case ModelType::kPose:
      m.pose = checked(top["position"], [&] {
        return std::make_shared<const PoseDmp>(std::move(*position), std::move(*orientation));
      });
      break;
    case ModelType::kRhythmic:
      break;
  }
  const std::string mismatch = model_mode_mismatch(m, m.mode, static_cast<int>(m.joints.size()));
  if (!mismatch.empty()) top["mode"].fail_with(mismatch);
  return m;
}

}  // namespace

const std::vector<ModelSchemaKey>& model_schema() { return kSchema; }

std::string model_schema_markdown() {
  std::string text =
      "A model file is one JSON map (schema dmpfield.model, version " +
      std::to_string(kModelVersion) +
      "). A *quantity* is a map {\"value\": ..., \"unit\": UNIT} whose unit must be the one "
      "below. M is the mode's position unit (m in modes pose and position, rad in mode joint), "
      "D the position dimensions, N parameters.n_basis (rhythmic.parameters.n_basis), S the "
      "demonstration's samples. Every key is required (a key since version 2 only in version 2 "
      "files: version 1 files, without them, still load); any other key is refused.\n\n"
      "| key | type | unit | range |\n|---|---|---|---|\n";
  for (const ModelSchemaKey& k : kSchema) {
    text += std::string("| `") + k.key + "` | " + k.type + " | " + (*k.unit ? k.unit : "-") +
            " | " + k.range +
            (k.since > 1 ? " (since version " + std::to_string(k.since) + ")" : std::string()) +
            " |\n";
  }
  return text;
}

const char* model_type_name(ModelType type) {
  switch (type) {
    case ModelType::kDiscrete:
      return "discrete";
    case ModelType::kQuaternion:
      return "quaternion";
    case ModelType::kPose:
      return "pose";
    case ModelType::kRhythmic:
      return "rhythmic";
  }
  return "";
}

Demonstration model_demonstration(const DmpModel& model) {
  Demonstration demo;
  demo.type = DemoType::kCsv;
  demo.position = model.demo_position;
  demo.orientation = model.demo_orientation;
  return demo;
}

ModelMode model_mode(ControlMode mode) {
  switch (mode) {
    case ControlMode::kPose:
      return ModelMode::kPose;
    case ControlMode::kPosition:
      return ModelMode::kPosition;
    case ControlMode::kJoint:
      break;
  }
  return ModelMode::kJoint;
}

const char* model_mode_name(ModelMode mode) {
  switch (mode) {
    case ModelMode::kNone:
      return "none";
    case ModelMode::kPose:
      return "pose";
    case ModelMode::kPosition:
      return "position";
    case ModelMode::kJoint:
      return "joint";
  }
  return "";
}

DmpModel make_model(const DmpParameters& parameters, double time_scale,
                    const std::optional<Trajectory>& position,
                    const std::optional<OrientationTrajectory>& orientation) {
  if (!position && !orientation) throw std::invalid_argument("model: no demonstration");
  DmpModel m;
  m.parameters = parameters;
  m.parameters.beta_z = parameters.beta();
  m.time_scale = time_scale;
  m.demo_position = position;
  m.demo_orientation = orientation;
  if (position && orientation) {
    m.type = ModelType::kPose;
    m.pose = std::make_shared<const PoseDmp>(m.parameters, *position, *orientation);
  } else if (position) {
    m.type = ModelType::kDiscrete;
    m.position = std::make_shared<const DiscreteDmp>(m.parameters, *position);
  } else {
    m.type = ModelType::kQuaternion;
    m.orientation = std::make_shared<const QuaternionDmp>(m.parameters, *orientation);
  }
  return m;
}

DmpModel make_rhythmic_model(const RhythmicParameters& parameters, double period, double time_scale,
                             const Trajectory& position,
                             const std::optional<OrientationTrajectory>& orientation) {
  DmpModel m;
  m.type = ModelType::kRhythmic;
  m.time_scale = time_scale;
  m.rhythmic = std::make_shared<const RhythmicDmp>(parameters, position, period);
  Trajectory samples;
  samples.t = position.t;
  samples.y = position.y;
  m.demo_position = std::move(samples);
  if (orientation) {
    OrientationTrajectory held;
    held.t = position.t;
    for (Eigen::Index k = 0; k < position.t.size(); ++k) {
      held.q.push_back(orientation->q[std::min<std::size_t>(static_cast<std::size_t>(k),
                                                            orientation->q.size() - 1)]);
    }
    m.demo_orientation = std::move(held);
  }
  return m;
}

std::string model_to_json(const DmpModel& m) {
  json doc;
  doc["schema"] = kModelSchema;
  doc["version"] = kModelVersion;
  doc["type"] = model_type_name(m.type);
  doc["mode"] = model_mode_name(m.mode);
  doc["parameters"] = nullptr;
  if (m.type != ModelType::kRhythmic)
    doc["parameters"] = parameters_json(m.parameters, m.time_scale);
  doc["position"] = nullptr;
  doc["orientation"] = nullptr;
  doc["rhythmic"] = nullptr;
  switch (m.type) {
    case ModelType::kDiscrete:
      doc["position"] = discrete_json(*m.position, m.mode);
      break;
    case ModelType::kQuaternion:
      doc["orientation"] = quaternion_dmp_json(*m.orientation);
      break;
    case ModelType::kPose:
      doc["position"] = discrete_json(m.pose->position(), m.mode);
      doc["orientation"] = quaternion_dmp_json(m.pose->orientation());
      break;
    case ModelType::kRhythmic:
      doc["rhythmic"] = rhythmic_json(*m.rhythmic, m.mode, m.time_scale);
      break;
  }
  doc["demonstration"] = demonstration_json(m);
  doc["robot"] = json{{"urdf", m.urdf}, {"joints", m.joints}};
  doc["provenance"] = provenance_json(m.provenance);
  return doc.dump(1) + "\n";
}

void save_model(const DmpModel& model, const std::string& path) {
  const std::string text = model_to_json(model);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw ConfigError(path + ": cannot write the model file");
}

DmpModel parse_model(const std::string& text, const std::string& source) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    throw ConfigError(source + ": not a JSON document (" + std::string(e.what()) +
                      "), expected a dmpfield.model file");
  }
  if (!doc.is_object()) {
    throw ConfigError(source + ": (top level): expected a map with \"schema\": \"" +
                      std::string(kModelSchema) + "\"");
  }
  for (const char* key : {"schema", "version"}) {
    if (!doc.contains(key)) {
      throw ConfigError(source + ": " + key +
                        ": missing key (expected a dmpfield.model file with "
                        "\"schema\": \"dmpfield.model\" and \"version\": 1)");
    }
  }
  return read_model(Node(doc, source, ""));
}

DmpModel load_model(const std::string& path) {
  std::error_code error;
  const auto size = std::filesystem::file_size(path, error);
  if (error || !std::filesystem::is_regular_file(path, error)) {
    throw ConfigError(path + ": cannot read the model file (expected a regular file)");
  }
  if (size > kMaxModelFileBytes) {
    throw ConfigError(path + ": " + std::to_string(size) +
                      " bytes, expected a model file of at most " +
                      std::to_string(kMaxModelFileBytes) + " bytes");
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) throw ConfigError(path + ": cannot read the model file");
  return parse_model(text.str(), path);
}

DmpModel load_model_key(const ConfigNode& dmp_section) {
  const std::string path = dmp_section.input_file("model", kMaxModelFileBytes);
  try {
    return load_model(path);
  } catch (const ConfigError& e) {
    dmp_section["model"].fail_with(e.what());
  }
}

std::shared_ptr<const DmpModel> read_dmp_section(const ConfigNode& dmp_section, DmpConfig& config) {
  std::shared_ptr<const DmpModel> model;
  if (dmp_section.defined() && dmp_section.is_map() && dmp_section.has("model")) {
    model = std::make_shared<const DmpModel>(load_model_key(dmp_section));
    if (model->type == ModelType::kRhythmic) config.type = DmpType::kRhythmic;
  }
  dmp_schema().read(dmp_section, config);
  return model;
}

std::string model_mode_mismatch(const DmpModel& model, ModelMode expected, int joints) {
  const std::string type = model_type_name(model.type);
  const int dims = model.position   ? model.position->dimensions()
                   : model.pose     ? 3
                   : model.rhythmic ? model.rhythmic->dimensions()
                                    : 0;
  if (model.type == ModelType::kRhythmic && expected != ModelMode::kNone) {
    if (expected == ModelMode::kJoint)
      return "mode joint takes no rhythmic model (pose or position)";
    if (dims != 3) {
      return "a rhythmic model needs 3 dimensions (the control point's position), the file holds " +
             std::to_string(dims);
    }
    return "";
  }
  switch (expected) {
    case ModelMode::kNone:
      return "";
    case ModelMode::kPose:
      if (model.type != ModelType::kPose)
        return "mode pose needs a pose model, the file holds a " + type + " DMP";
      return "";
    case ModelMode::kPosition:
      if (model.type != ModelType::kDiscrete || dims != 3) {
        return "mode position needs a 3-D discrete model, the file holds a " + type + " DMP of " +
               std::to_string(dims) + " dimensions";
      }
      return "";
    case ModelMode::kJoint:
      if (model.type != ModelType::kDiscrete || dims != joints) {
        return "mode joint needs a discrete model of " + std::to_string(joints) +
               " joints, the file holds a " + type + " DMP of " + std::to_string(dims) +
               " dimensions";
      }
      return "";
  }
  return "";
}

}  // namespace dmpfield
