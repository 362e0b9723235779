#include "dmpfield/config/bounds_config.hpp"

#include <cstdio>

namespace dmpfield {
namespace {

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", value);
  return text;
}

std::string box_text(const WorkspaceBox& box) {
  std::string text;
  for (int i = 0; i < 3; ++i) {
    text += (i > 0 ? " x " : "") + ("[" + number(box.min[i]) + ", " + number(box.max[i]) + "]");
  }
  return text;
}

void check_box(const ConfigNode& section, const WorkspaceBox& box, const char* min_key,
               const char* max_key) {
  for (int i = 0; i < 3; ++i) {
    if (!(box.min[i] < box.max[i])) {
      const ConfigNode at = section.has(max_key) ? section[max_key] : section[min_key];
      at.fail("each " + std::string(min_key) + " entry below the " + max_key + " one (axis " +
              std::to_string(i) + ": " + number(box.min[i]) + " is not below " +
              number(box.max[i]) + ")");
    }
  }
}

}  // namespace

WorkspaceBox parse_workspace_box(const ConfigNode& section, const WorkspaceBox& defaults) {
  WorkspaceBox box = defaults;
  if (!section.defined()) return box;
  section.reject_unknown_keys({"min", "max"});
  if (section.has("min")) box.min = section["min"].as_vector(3);
  if (section.has("max")) box.max = section["max"].as_vector(3);
  check_box(section, box, "min", "max");
  return box;
}

ObstacleBounds parse_obstacle_bounds(const ConfigNode& section) {
  ObstacleBounds bounds;
  if (!section.defined()) return bounds;
  section.reject_unknown_keys({"max_radius", "workspace_min", "workspace_max", "max_speed"});
  bounds.max_radius = section.number("max_radius", bounds.max_radius, Range::positive());
  if (section.has("workspace_min")) bounds.workspace.min = section["workspace_min"].as_vector(3);
  if (section.has("workspace_max")) bounds.workspace.max = section["workspace_max"].as_vector(3);
  check_box(section, bounds.workspace, "workspace_min", "workspace_max");
  bounds.max_speed = section.number("max_speed", bounds.max_speed, Range::positive());
  return bounds;
}

void check_configured_obstacles(const ConfigNode& list, const std::vector<Obstacle>& obstacles,
                                const ObstacleBounds& bounds, const std::string& bounds_key) {
  if (!list.defined()) return;
  const std::vector<ConfigNode> entries = list.elements();
  for (std::size_t i = 0; i < obstacles.size() && i < entries.size(); ++i) {
    const Obstacle& o = obstacles[i];
    const ConfigNode& entry = entries[i];
    if (o.radius > bounds.max_radius) {
      entry["radius"].fail("a radius of at most " + number(bounds.max_radius) + " m (" +
                           bounds_key + ".max_radius)");
    }
    if (o.position.size() == 3 && !bounds.workspace.contains(o.position)) {
      entry["position"].fail("a centre inside the workspace box " + box_text(bounds.workspace) +
                             " m (" + bounds_key + ".workspace_min, workspace_max)");
    }
    if (o.velocity.size() > 0 && o.velocity.norm() > bounds.max_speed) {
      entry["velocity"].fail("a speed of at most " + number(bounds.max_speed) +
                             " m/s (|velocity| " + number(o.velocity.norm()) + "; " + bounds_key +
                             ".max_speed)");
    }
  }
}

}  // namespace dmpfield
