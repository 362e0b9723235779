#include "common/sim_config.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace dmpfield::nodes {
namespace {

namespace fs = std::filesystem;

std::string one_line(const YAML::Node& node) {
  if (node.IsScalar()) return node.Scalar();
  YAML::Emitter emitter;
  emitter << YAML::Flow << node;
  return emitter.c_str();
}

class Reader {
 public:
  Reader(const std::string& source, const std::string& key, const YAML::Node& node)
      : source_(source), key_(key), node_(node) {}

  ConfigError error(const std::string& expected) const {
    return config_error(source_, key_, one_line(node_), expected);
  }

  double number(double min, double max) const {
    const std::string expected = "a number in [" + format(min) + ", " + format(max) + "]";
    double value = 0.0;
    if (!node_.IsScalar() || !YAML::convert<double>::decode(node_, value) ||
        !std::isfinite(value) || value < min || value > max) {
      throw error(expected);
    }
    return value;
  }

  int integer(int min, int max) const {
    const std::string expected =
        "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
    int value = 0;
    if (!node_.IsScalar() || !YAML::convert<int>::decode(node_, value) || value < min ||
        value > max) {
      throw error(expected);
    }
    return value;
  }

  bool boolean() const {
    bool value = false;
    if (!node_.IsScalar() || !YAML::convert<bool>::decode(node_, value)) {
      throw error("true or false");
    }
    return value;
  }

  std::string text() const {
    if (!node_.IsScalar() || node_.Scalar().empty()) throw error("a non-empty string");
    return node_.Scalar();
  }

  std::vector<double> numbers() const {
    if (!node_.IsSequence() || node_.size() == 0) throw error("a list of finite numbers");
    std::vector<double> values;
    for (const YAML::Node& item : node_) {
      double value = 0.0;
      if (!item.IsScalar() || !YAML::convert<double>::decode(item, value) ||
          !std::isfinite(value)) {
        throw error("a list of finite numbers");
      }
      values.push_back(value);
    }
    return values;
  }

 private:
  static std::string format(double value) {
    std::ostringstream out;
    out << value;
    return out.str();
  }

  const std::string& source_;
  const std::string& key_;
  const YAML::Node& node_;
};

std::string resolve_file(const Reader& reader, const std::string& path,
                         const std::string& config_dir, const std::string& repo_root) {
  const fs::path given(path);
  std::vector<fs::path> candidates;
  if (given.is_absolute()) {
    candidates.push_back(given);
  } else {
    candidates.push_back(fs::path(config_dir) / given);
    if (!repo_root.empty()) candidates.push_back(fs::path(repo_root) / given);
  }
  std::string tried;
  for (const fs::path& candidate : candidates) {
    std::error_code ignored;
    if (fs::is_regular_file(candidate, ignored)) return candidate.lexically_normal().string();
    tried += (tried.empty() ? "" : ", ") + candidate.string();
  }
  throw reader.error("an existing file (tried " + tried + ")");
}

}  // namespace

ConfigError config_error(const std::string& source, const std::string& key,
                         const std::string& value, const std::string& expected) {
  return ConfigError(source + ": key '" + key + "' = '" + value + "': expected " + expected);
}

SimConfig parse_sim_config(const std::string& yaml, const std::string& source,
                           const std::string& config_dir, const std::string& repo_root) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap()) throw ConfigError(source + ": expected a mapping of keys to values");

  SimConfig config;
  config.source = source;
  bool has_urdf = false;
  for (const auto& entry : root) {
    const std::string key = entry.first.as<std::string>();
    const Reader reader(source, key, entry.second);
    if (key == "urdf") {
      config.urdf = resolve_file(reader, reader.text(), config_dir, repo_root);
      has_urdf = true;
    } else if (key == "base_link") {
      config.base_link = reader.text();
    } else if (key == "tip_link") {
      config.tip_link = reader.text();
    } else if (key == "initial_q") {
      config.initial_q = reader.numbers();
    } else if (key == "physics_rate") {
      config.physics_rate = reader.number(10.0, 100000.0);
    } else if (key == "status_every_n_steps") {
      config.status_every_n_steps = reader.integer(1, 1000000);
    } else if (key == "watchdog_timeout") {
      config.watchdog_timeout = reader.number(1e-4, 60.0);
    } else if (key == "lockstep_timeout") {
      config.lockstep_timeout = reader.number(1e-3, 3600.0);
    } else if (key == "collision_response") {
      config.collision_response = reader.boolean();
    } else if (key == "contact_friction") {
      config.contact_friction = reader.number(0.0, 100.0);
    } else if (key == "contact_stiffness") {
      config.contact_stiffness = reader.number(1.0, 1e9);
    } else if (key == "contact_damping") {
      config.contact_damping = reader.number(0.0, 1e9);
    } else if (key == "stepper") {
      const std::string name = reader.text();
      if (name == "step") {
        config.stepper = Stepper::kStep;
      } else if (name == "quickstep") {
        config.stepper = Stepper::kQuickStep;
      } else {
        throw reader.error("step or quickstep");
      }
    } else {
      throw reader.error(
          "a known key (urdf, base_link, tip_link, initial_q, physics_rate, "
          "status_every_n_steps, watchdog_timeout, lockstep_timeout, collision_response, "
          "contact_friction, contact_stiffness, contact_damping, stepper)");
    }
  }
  if (!has_urdf) throw ConfigError(source + ": key 'urdf' is missing, expected a URDF path");
  return config;
}

SimConfig load_sim_config(const std::string& path, const std::string& repo_root) {
  std::ifstream file(path);
  if (!file) throw ConfigError(path + ": cannot read the configuration file");
  std::ostringstream text;
  text << file.rdbuf();
  const std::string config_dir = fs::path(path).parent_path().string();
  return parse_sim_config(text.str(), path, config_dir.empty() ? "." : config_dir, repo_root);
}

std::string find_repo_root() {
  if (const char* root = std::getenv("DMPFIELD_ROOT"); root != nullptr && root[0] != '\0') {
    return root;
  }
  std::error_code error;
  const fs::path exe = fs::read_symlink("/proc/self/exe", error);
  if (error) return "";
  return exe.parent_path().parent_path().parent_path().string();
}

}  // namespace dmpfield::nodes
