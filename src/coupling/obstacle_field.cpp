// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/coupling/obstacle_field.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

namespace dmpfield {
namespace {

std::string value_message(const std::string& member, double value, const char* expected) {
  char value_text[32];
  std::snprintf(value_text, sizeof(value_text), "%.17g", value);
  return "Obstacle." + member + " = " + value_text + ", expected " + expected;
}

// The checks of Obstacle::validate, in order. At the first violated one returns
// fail(message), message() building the text; true when all hold. Allocates nothing unless
// message() is called.
template <typename Fail>
bool check_obstacle(const Obstacle& o, Fail&& fail) {
  const Eigen::Index dimension = o.position.size();
  if (dimension < 1 || dimension > kMaxFieldDimension) {
    return fail([dimension] {
      return "Obstacle.position has " + std::to_string(dimension) + " entries, expected 1.." +
             std::to_string(kMaxFieldDimension);
    });
  }
  if (o.velocity.size() != dimension) {
    return fail([&o, dimension] {
      return "Obstacle.velocity has " + std::to_string(o.velocity.size()) + " entries, expected " +
             std::to_string(dimension) + " (the size of Obstacle.position)";
    });
  }
  const auto finite_entries = [&fail](const FieldVector& a, const char* member) {
    for (Eigen::Index i = 0; i < a.size(); ++i) {
      if (!std::isfinite(a[i])) {
        return fail([&a, member, i] {
          return value_message(std::string(member) + "[" + std::to_string(i) + "]", a[i],
                               "a finite value");
        });
      }
    }
    return true;
  };
  const auto holds = [&fail](bool ok, const char* member, double value, const char* expected) {
    return ok || fail([=] { return value_message(member, value, expected); });
  };
  return finite_entries(o.position, "position") && finite_entries(o.velocity, "velocity") &&
         holds(o.field == FieldType::kStatic || o.field == FieldType::kDynamic, "field",
               static_cast<int>(o.field), "FieldType::kStatic (0) or FieldType::kDynamic (1)") &&
         holds(std::isfinite(o.radius) && o.radius >= 0.0, "radius", o.radius,
               "a finite value >= 0") &&
         holds(std::isfinite(o.lambda) && o.lambda >= 0.0, "lambda", o.lambda,
               "a finite value >= 0") &&
         holds(std::isfinite(o.beta) && o.beta >= 1.0, "beta", o.beta, "a finite value >= 1") &&
         holds(std::isfinite(o.eta) && o.eta >= 0.0, "eta", o.eta, "a finite value >= 0") &&
         holds(std::isfinite(o.min_distance) && o.min_distance > 0.0, "min_distance",
               o.min_distance, "a finite value > 0") &&
         holds(std::isfinite(o.influence) && o.influence > o.min_distance, "influence", o.influence,
               "a finite value > min_distance");
}

// Norm and direction of a, computed on a scaled copy (largest entry 1) so that squaring neither
// underflows nor overflows; the direction is zero for a zero vector.
struct Polar {
  double norm = 0.0;
  FieldVector direction;
};

Polar polar(const FieldVector& a) {
  Polar out;
  out.direction = FieldVector::Zero(a.size());
  const double scale = a.cwiseAbs().maxCoeff();
  if (!(scale > 0.0)) return out;
  const FieldVector scaled = a / scale;
  const double scaled_norm = scaled.norm();
  out.norm = scale * scaled_norm;
  out.direction = scaled / scaled_norm;
  return out;
}

struct Geometry {
  FieldVector n;           // outward unit normal, zero at the centre
  double centre_distance;  // |d|
  double p;                // saturated surface distance
};

Geometry geometry(const Obstacle& obstacle, const Eigen::Ref<const Eigen::VectorXd>& x) {
  assert(x.size() == obstacle.position.size());
  const Polar d = polar(x - obstacle.position);
  return {d.direction, d.norm, std::max(d.norm - obstacle.radius, obstacle.min_distance)};
}

// The dynamic field's view of the relative motion: speed |v_rel|, direction w and
// minus_cos = -cos theta clamped to [0, 1] (0 when moving away, at rest or at the centre).
struct Approach {
  double speed;
  FieldVector w;
  double minus_cos;
};

Approach approach(const Obstacle& obstacle, const Eigen::Ref<const Eigen::VectorXd>& v,
                  const Geometry& g) {
  assert(v.size() == obstacle.velocity.size());
  const Polar rel = polar(v - obstacle.velocity);
  const double minus_cos = std::clamp(-rel.direction.dot(g.n), 0.0, 1.0);
  return {rel.norm, rel.direction, minus_cos};
}

}  // namespace

void Obstacle::validate() const {
  check_obstacle(*this,
                 [](const auto& message) -> bool { throw std::invalid_argument(message()); });
}

bool Obstacle::is_valid() const {
  return check_obstacle(*this, [](const auto&) { return false; });
}

void move_centre(Eigen::Ref<Eigen::VectorXd> position,
                 const Eigen::Ref<const Eigen::VectorXd>& velocity, double elapsed) {
  assert(velocity.size() == position.size());
  position += velocity * elapsed;
}

void Obstacle::advance(double dt) { move_centre(position, velocity, dt); }

double surface_distance(const Obstacle& obstacle, const Eigen::Ref<const Eigen::VectorXd>& x) {
  assert(x.size() == obstacle.position.size());
  return polar(x - obstacle.position).norm - obstacle.radius;
}

double potential(const Obstacle& obstacle, const Eigen::Ref<const Eigen::VectorXd>& x,
                 const Eigen::Ref<const Eigen::VectorXd>& v) {
  const Geometry g = geometry(obstacle, x);
  if (obstacle.field == FieldType::kStatic) {
    if (g.p > obstacle.influence) return 0.0;
    const double q = 1.0 / g.p - 1.0 / obstacle.influence;
    return 0.5 * obstacle.eta * q * q;
  }
  const Approach a = approach(obstacle, v, g);
  if (!(a.minus_cos > 0.0)) return 0.0;
  return obstacle.lambda * std::pow(a.minus_cos, obstacle.beta) * a.speed / g.p;
}

void add_coupling(const Obstacle& obstacle, const Eigen::Ref<const Eigen::VectorXd>& x,
                  const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> C) {
  assert(C.size() == obstacle.position.size());
  const Geometry g = geometry(obstacle, x);
  if (obstacle.field == FieldType::kStatic) {
    if (g.p > obstacle.influence) return;
    C += (obstacle.eta * (1.0 / g.p - 1.0 / obstacle.influence) / (g.p * g.p)) * g.n;
    return;
  }
  const Approach a = approach(obstacle, v, g);
  if (!(a.minus_cos > 0.0)) return;
  const double grad_cos_scale = 1.0 / std::max(g.centre_distance, obstacle.min_distance);
  const double tangential_gain =
      obstacle.beta * std::pow(a.minus_cos, obstacle.beta - 1.0) * grad_cos_scale / g.p;
  const double radial_gain = std::pow(a.minus_cos, obstacle.beta) / (g.p * g.p);
  const double gain = obstacle.lambda * a.speed;
  C += (gain * tangential_gain) * (a.w + a.minus_cos * g.n) + (gain * radial_gain) * g.n;
}

void obstacle_coupling(const Obstacle* obstacles, int count,
                       const Eigen::Ref<const Eigen::VectorXd>& x,
                       const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> C) {
  assert(count >= 0 && (count == 0 || obstacles != nullptr));
  C.setZero();
  for (int i = 0; i < count; ++i) add_coupling(obstacles[i], x, v, C);
}

double min_surface_distance(const Obstacle* obstacles, int count,
                            const Eigen::Ref<const Eigen::VectorXd>& x) {
  assert(count >= 0 && (count == 0 || obstacles != nullptr));
  double nearest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < count; ++i) nearest = std::min(nearest, surface_distance(obstacles[i], x));
  return nearest;
}

}  // namespace dmpfield
