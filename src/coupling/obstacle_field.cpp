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

void check(bool ok, const std::string& member, double value, const char* expected) {
  if (ok) return;
  char value_text[32];
  std::snprintf(value_text, sizeof(value_text), "%.17g", value);
  throw std::invalid_argument("Obstacle." + member + " = " + value_text + ", expected " + expected);
}

void check_finite_entries(const FieldVector& a, const char* member) {
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    check(std::isfinite(a[i]), std::string(member) + "[" + std::to_string(i) + "]", a[i],
          "a finite value");
  }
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
  const Eigen::Index dimension = position.size();
  if (dimension < 1 || dimension > kMaxFieldDimension) {
    throw std::invalid_argument("Obstacle.position has " + std::to_string(dimension) +
                                " entries, expected 1.." + std::to_string(kMaxFieldDimension));
  }
  if (velocity.size() != dimension) {
    throw std::invalid_argument("Obstacle.velocity has " + std::to_string(velocity.size()) +
                                " entries, expected " + std::to_string(dimension) +
                                " (the size of Obstacle.position)");
  }
  check_finite_entries(position, "position");
  check_finite_entries(velocity, "velocity");
  check(field == FieldType::kStatic || field == FieldType::kDynamic, "field",
        static_cast<int>(field), "FieldType::kStatic (0) or FieldType::kDynamic (1)");
  check(std::isfinite(radius) && radius >= 0.0, "radius", radius, "a finite value >= 0");
  check(std::isfinite(lambda) && lambda >= 0.0, "lambda", lambda, "a finite value >= 0");
  check(std::isfinite(beta) && beta >= 1.0, "beta", beta, "a finite value >= 1");
  check(std::isfinite(eta) && eta >= 0.0, "eta", eta, "a finite value >= 0");
  check(std::isfinite(min_distance) && min_distance > 0.0, "min_distance", min_distance,
        "a finite value > 0");
  check(std::isfinite(influence) && influence > min_distance, "influence", influence,
        "a finite value > min_distance");
}

void Obstacle::advance(double dt) {
  assert(velocity.size() == position.size());
  position += velocity * dt;
}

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
