// SPDX-License-Identifier: BSD-3-Clause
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

// min below max on every axis, else an error at the max key (the min key when max is absent).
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

Schema<ObstacleBounds> make_obstacle_bounds_schema() {
  using B = ObstacleBounds;
  Schema<B> s("obstacle_bounds");
  s.number("max_radius", &B::max_radius, "m", Range::positive(), "largest obstacle radius");
  s.list("workspace_min", field(&B::workspace, &WorkspaceBox::min), ListSize::of(3),
         "m, world frame", Range::any(),
         "lower corner of the box an obstacle's centre must lie in");
  s.list("workspace_max", field(&B::workspace, &WorkspaceBox::max), ListSize::of(3),
         "m, world frame", Range::any(), "upper corner of that box")
      .range_text("above `workspace_min` on each axis");
  s.number("max_speed", &B::max_speed, "m/s", Range::positive(),
           "largest obstacle speed \\|velocity\\|");
  s.validate([](const ConfigNode& section, B& b) {
    check_box(section, b.workspace, "workspace_min", "workspace_max");
  });
  return s;
}

Schema<WorkspaceBox> make_workspace_box_schema() {
  using W = WorkspaceBox;
  Schema<W> s("workspace_box");
  s.list("min", &W::min, ListSize::of(3), "m, world frame", Range::any(),
         "lower corner of the box");
  s.list("max", &W::max, ListSize::of(3), "m, world frame", Range::any(), "upper corner of the box")
      .range_text("above `min` on each axis");
  s.validate([](const ConfigNode& section, W& w) { check_box(section, w, "min", "max"); });
  return s;
}

}  // namespace

const Schema<ObstacleBounds>& obstacle_bounds_schema() {
  static const Schema<ObstacleBounds> schema = make_obstacle_bounds_schema();
  return schema;
}

const Schema<WorkspaceBox>& workspace_box_schema() {
  static const Schema<WorkspaceBox> schema = make_workspace_box_schema();
  return schema;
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
    // A box's or capsule's extent: the radius of the sphere about its centre that holds it.
    const double extent = o.shape == ShapeKind::kBox       ? o.half_extents.norm() + o.radius
                          : o.shape == ShapeKind::kCapsule ? o.half_length + o.radius
                                                           : 0.0;
    if (extent > bounds.max_radius) {
      const char* key = o.shape == ShapeKind::kBox ? "half_extents" : "half_length";
      entry[key].fail(
          std::string("a ") + to_string(o.shape) + " within " + number(bounds.max_radius) +
          " m of its centre (" +
          (o.shape == ShapeKind::kBox ? "|half_extents| + radius = " : "half_length + radius = ") +
          number(extent) + " m; " + bounds_key + ".max_radius)");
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
