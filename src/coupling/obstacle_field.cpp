// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/coupling/obstacle_field.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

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
  if (o.semi_axes.size() != 0 && o.semi_axes.size() != dimension) {
    return fail([&o, dimension] {
      return "Obstacle.semi_axes has " + std::to_string(o.semi_axes.size()) +
             " entries, expected 0 (a sphere) or " + std::to_string(dimension) +
             " (the size of Obstacle.position)";
    });
  }
  for (Eigen::Index i = 0; i < o.semi_axes.size(); ++i) {
    if (!(std::isfinite(o.semi_axes[i]) && o.semi_axes[i] > 0.0)) {
      return fail([&o, i] {
        return value_message("semi_axes[" + std::to_string(i) + "]", o.semi_axes[i],
                             "a finite value > 0");
      });
    }
  }
  if (o.shape != ShapeKind::kSphere) {
    if (dimension != 3) {
      return fail([&o, dimension] {
        return std::string("Obstacle.shape = ") + to_string(o.shape) + " with " +
               std::to_string(dimension) + " position entries, expected 3 (shapes are 3-D)";
      });
    }
    if (o.semi_axes.size() != 0) {
      return fail([&o] {
        return std::string("Obstacle.semi_axes set with shape ") + to_string(o.shape) +
               ", expected none (semi-axes make an ellipsoid of a sphere)";
      });
    }
    if (!obstacle_shape(o).is_valid()) {
      return fail([&o] {
        return std::string("Obstacle of shape ") + to_string(o.shape) +
               ": invalid parameters, expected finite values, a rotation orthonormal with det 1, "
               "half_extents > 0 (box), radius > 0 (capsule), radius >= 0, half_length >= 0 and "
               "a unit normal (plane)";
      });
    }
  }
  const bool known_field = o.field == FieldType::kStatic || o.field == FieldType::kDynamic ||
                           o.field == FieldType::kSteering || o.field == FieldType::kVolumetric ||
                           o.field == FieldType::kModulation;
  return finite_entries(o.position, "position") && finite_entries(o.velocity, "velocity") &&
         holds(known_field, "field", static_cast<int>(o.field),
               "FieldType::kStatic (0), kDynamic (1), kSteering (2), kVolumetric (3) or "
               "kModulation (4)") &&
         holds(o.semi_axes.size() == 0 || o.field == FieldType::kVolumetric, "semi_axes.size()",
               static_cast<double>(o.semi_axes.size()),
               "0 unless field is FieldType::kVolumetric") &&
         holds(std::isfinite(o.radius) && o.radius >= 0.0, "radius", o.radius,
               "a finite value >= 0") &&
         holds(std::isfinite(o.lambda) && o.lambda >= 0.0, "lambda", o.lambda,
               "a finite value >= 0") &&
         holds(std::isfinite(o.beta) && o.beta >= 1.0, "beta", o.beta, "a finite value >= 1") &&
         holds(std::isfinite(o.eta) && o.eta >= 0.0, "eta", o.eta, "a finite value >= 0") &&
         holds(std::isfinite(o.min_distance) && o.min_distance > 0.0, "min_distance",
               o.min_distance, "a finite value > 0") &&
         holds(std::isfinite(o.influence) && o.influence > o.min_distance, "influence", o.influence,
               "a finite value > min_distance") &&
         holds(std::isfinite(o.gamma) && o.gamma >= 0.0, "gamma", o.gamma, "a finite value >= 0") &&
         holds(std::isfinite(o.steering_beta) && o.steering_beta >= 0.0, "steering_beta",
               o.steering_beta, "a finite value >= 0") &&
         holds(std::isfinite(o.steering_decay) && o.steering_decay >= 0.0, "steering_decay",
               o.steering_decay, "a finite value >= 0") &&
         holds(std::isfinite(o.volumetric_lambda) && o.volumetric_lambda >= 0.0,
               "volumetric_lambda", o.volumetric_lambda, "a finite value >= 0") &&
         holds(std::isfinite(o.volumetric_beta) && o.volumetric_beta >= 1.0, "volumetric_beta",
               o.volumetric_beta, "a finite value >= 1") &&
         holds(std::isfinite(o.volumetric_eta) && o.volumetric_eta > 0.0, "volumetric_eta",
               o.volumetric_eta, "a finite value > 0") &&
         holds(std::isfinite(o.volumetric_gain) && o.volumetric_gain >= 0.0, "volumetric_gain",
               o.volumetric_gain, "a finite value >= 0") &&
         holds(std::isfinite(o.volumetric_decay) && o.volumetric_decay >= 0.0, "volumetric_decay",
               o.volumetric_decay, "a finite value >= 0") &&
         holds(std::isfinite(o.modulation_gain) && o.modulation_gain > 0.0, "modulation_gain",
               o.modulation_gain, "a finite value > 0") &&
         holds(std::isfinite(o.modulation_tau) && o.modulation_tau > 0.0, "modulation_tau",
               o.modulation_tau, "a finite value > 0") &&
         holds(std::isfinite(o.modulation_reach) && o.modulation_reach > 1.0 + kModulationMargin,
               "modulation_reach", o.modulation_reach,
               "a finite value > 1.1 (1 + the margin, kModulationMargin)");
}

// Norm and direction of a, computed on a scaled copy (largest entry 1) so that squaring neither
// underflows nor overflows; the direction is zero for a zero vector.
struct Polar {
  double norm = 0.0;
  FieldVector direction;
};

Polar polar(const FieldVector& a) {
  Polar out;
  if (a.size() == 3 && std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2])) {
    // The 3-D case (every position field) on scalars, the same operations as Eigen's below: the
    // largest magnitude, three divisions, the squared norm as Eigen's SSE2 reduction sums it
    // ((x0^2 + x1^2) + x2^2), one square root, three divisions. The planner's whole-arm tick calls
    // this twice per obstacle.
    const double scale = std::max(std::max(std::fabs(a[0]), std::fabs(a[1])), std::fabs(a[2]));
    out.direction.resize(3);
    if (!(scale > 0.0)) {
      out.direction.setZero();
      return out;
    }
    const double s0 = a[0] / scale, s1 = a[1] / scale, s2 = a[2] / scale;
    const double scaled_norm = std::sqrt((s0 * s0 + s1 * s1) + s2 * s2);
    out.norm = scale * scaled_norm;
    out.direction[0] = s0 / scaled_norm;
    out.direction[1] = s1 / scaled_norm;
    out.direction[2] = s2 / scaled_norm;
    return out;
  }
  out.direction = FieldVector::Zero(a.size());
  const double scale = a.cwiseAbs().maxCoeff();
  if (!(scale > 0.0)) return out;
  const FieldVector scaled = a / scale;
  const double scaled_norm = scaled.norm();
  out.norm = scale * scaled_norm;
  out.direction = scaled / scaled_norm;
  return out;
}

// polar(a).norm alone (the same arithmetic, without the direction's divisions).
double polar_norm(const FieldVector& a) {
  if (a.size() == 3 && std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2])) {
    const double scale = std::max(std::max(std::fabs(a[0]), std::fabs(a[1])), std::fabs(a[2]));
    if (!(scale > 0.0)) return 0.0;
    const double s0 = a[0] / scale, s1 = a[1] / scale, s2 = a[2] / scale;
    return scale * std::sqrt((s0 * s0 + s1 * s1) + s2 * s2);
  }
  return polar(a).norm;
}

struct Geometry {
  FieldVector n;           // outward unit normal, zero at the centre
  double centre_distance;  // |d| (a sphere's)
  double p;                // saturated surface distance
  // A box, capsule or plane: n and p from its surface, and dn/dx = curvature (I - n n^T - axis
  // axis^T) with the curvature capped at 1 / min_distance (shapes.hpp, SurfaceDistance).
  bool shaped = false;
  double curvature = 0.0;
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
};

Geometry geometry(const Obstacle& obstacle, const Eigen::Ref<const Eigen::VectorXd>& x) {
  assert(x.size() == obstacle.position.size());
  if (obstacle.shape == ShapeKind::kSphere) {
    const Polar d = polar(x - obstacle.position);
    return {d.direction, d.norm, std::max(d.norm - obstacle.radius, obstacle.min_distance)};
  }
  const Eigen::Vector3d at = x;
  const SurfaceDistance s = surface_distance(obstacle_shape(obstacle), at);
  Geometry g{FieldVector(s.normal), 0.0, std::max(s.distance, obstacle.min_distance)};
  g.shaped = true;
  g.curvature = std::min(s.curvature, 1.0 / obstacle.min_distance);
  g.axis = s.axis;
  return g;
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

// The ellipsoid of a volumetric obstacle: its inverse semi-axes (1/r for a sphere; a point,
// r = 0, is the sphere of min_distance).
FieldVector inverse_axes(const Obstacle& o) {
  if (o.semi_axes.size() != 0) return o.semi_axes.cwiseInverse();
  return FieldVector::Constant(o.position.size(), 1.0 / std::max(o.radius, o.min_distance));
}

double smallest_axis(const Obstacle& o) {
  return o.semi_axes.size() != 0 ? o.semi_axes.minCoeff() : std::max(o.radius, o.min_distance);
}

// The volumetric field of a box, capsule or plane (below).
double volumetric_solid(const Obstacle& o, const Eigen::Ref<const Eigen::VectorXd>& x,
                        const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd>* C);

// Ginesi's volumetric potentials on the isopotential K = |A^-1 d|^2 - 1, g = grad K = 2 A^-2 d,
// H = 2 A^-2; Kc = max(K, k_min), k_min = 2 min_distance / a_min (K of a sphere at the surface
// distance min_distance, to first order). Returns U and adds -grad U to C when C is given.
double volumetric(const Obstacle& o, const Eigen::Ref<const Eigen::VectorXd>& x,
                  const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd>* C) {
  if (o.shape != ShapeKind::kSphere) return volumetric_solid(o, x, v, C);
  const FieldVector inv = inverse_axes(o);
  const FieldVector d = x - o.position;
  const FieldVector scaled = d.cwiseProduct(inv);
  const double K = scaled.squaredNorm() - 1.0;
  const double k_min = 2.0 * o.min_distance / smallest_axis(o);
  const double Kc = std::max(K, k_min);
  const FieldVector h = 2.0 * inv.cwiseProduct(inv);  // diagonal of the Hessian of K
  const FieldVector g = h.cwiseProduct(d);
  const Polar gp = polar(g);
  if (!(gp.norm > 0.0)) return 0.0;  // the centre: no direction
  double U = 0.0;
  if (o.volumetric_gain > 0.0) {
    const double e = std::exp(-o.volumetric_decay * Kc);
    U += o.volumetric_gain * e / Kc;
    if (C != nullptr) {
      *C += (o.volumetric_gain * e * (o.volumetric_decay / Kc + 1.0 / (Kc * Kc))) * g;
    }
  }
  const Polar rel = polar(v - o.velocity);
  const double minus_cos = std::clamp(-rel.direction.dot(gp.direction), 0.0, 1.0);
  if (o.volumetric_lambda > 0.0 && minus_cos > 0.0) {
    const double power = std::pow(Kc, o.volumetric_eta);
    const double gain = o.volumetric_lambda * rel.norm;
    U += gain * std::pow(minus_cos, o.volumetric_beta) / power;
    if (C != nullptr) {
      // grad cos = H (w - cos g_hat) / |g|, cos = -minus_cos; |g| floored as |d| is elsewhere.
      const double g_floor = 2.0 * o.min_distance * inv.maxCoeff() * inv.maxCoeff();
      const FieldVector grad_cos =
          h.cwiseProduct(rel.direction + minus_cos * gp.direction) / std::max(gp.norm, g_floor);
      *C += (gain * o.volumetric_beta * std::pow(minus_cos, o.volumetric_beta - 1.0) / power) *
                grad_cos +
            (gain * o.volumetric_eta * std::pow(minus_cos, o.volumetric_beta) / (power * Kc)) * g;
    }
  }
  return U;
}

// The isopotential of a box, capsule or plane (EQUATIONS.md, "Volumetric potentials"): K and its
// gradient g at x (world frame), the saturation k_min (K at min_distance outside the
// isopotential, to first order, along its smallest axis), and the solid's surface geometry at x,
// against whose normal n the dynamic part measures its angle (for a capsule and a plane g/|g| is
// n; for a box n keeps the angle's gradient tangent to the surface, EQUATIONS.md).
struct SolidIsopotential {
  double K = 0.0;
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  double k_min = 0.0;
  SurfaceDistance surface;
};

SolidIsopotential solid_isopotential(const Obstacle& o, const Eigen::Vector3d& x) {
  SolidIsopotential iso;
  iso.surface = surface_distance(obstacle_shape(o), x);
  const SurfaceDistance& s = iso.surface;
  switch (o.shape) {
    case ShapeKind::kBox: {
      // K = sum_i s_i^(2m) - 1, s_i = |q_i| / a_i, dK/dq_i = 2m sign(q_i) s_i^(2m-1) / a_i.
      constexpr int two_m = 2 * kBoxSuperquadricM;
      const Eigen::Vector3d a =
          kBoxEnclosure * (o.half_extents + Eigen::Vector3d::Constant(o.radius));
      const Eigen::Vector3d q = o.rotation.transpose() * (x - o.position.head<3>());
      Eigen::Vector3d g_local;
      double sum = 0.0;
      for (int i = 0; i < 3; ++i) {
        const double si = std::abs(q[i]) / a[i];
        double power = 1.0;  // s_i^(2m-1)
        for (int k = 0; k < two_m - 1; ++k) power *= si;
        sum += power * si;
        g_local[i] = std::copysign(two_m * power / a[i], q[i]);
      }
      iso.K = sum - 1.0;
      iso.g = o.rotation * g_local;
      iso.k_min = two_m * o.min_distance / a.minCoeff();
      break;
    }
    case ShapeKind::kCapsule: {
      // The sphere's K about the nearest point of the axis segment: K = rho^2 / r^2 - 1,
      // g = 2 rho n / r^2.
      const double rho = std::max(s.distance + o.radius, 0.0);
      const double inv2 = 1.0 / (o.radius * o.radius);
      iso.K = rho * rho * inv2 - 1.0;
      iso.g = (2.0 * rho * inv2) * s.normal;
      iso.k_min = 2.0 * o.min_distance / o.radius;
      break;
    }
    case ShapeKind::kPlane:
      // K = 2 distance / L: linear, g = 2 n / L.
      iso.K = 2.0 * s.distance / kPlaneReference;
      iso.g = (2.0 / kPlaneReference) * s.normal;
      iso.k_min = 2.0 * o.min_distance / kPlaneReference;
      break;
    case ShapeKind::kSphere:
      break;  // the ellipsoid's, in volumetric()
  }
  return iso;
}

// volumetric() for a box, capsule or plane: the same potentials on its isopotential K, the angle
// theta between v_rel and the surface normal n, grad(c) = kappa (w - c n - (axis . w) axis) with
// the normal's curvature kappa capped at 1 / min_distance (for a capsule this is Ginesi's
// H (w - c g/|g|) / |g| with |g| floored as a sphere's).
double volumetric_solid(const Obstacle& o, const Eigen::Ref<const Eigen::VectorXd>& x,
                        const Eigen::Ref<const Eigen::VectorXd>& v,
                        Eigen::Ref<Eigen::VectorXd>* C) {
  const Eigen::Vector3d at = x;
  const SolidIsopotential iso = solid_isopotential(o, at);
  if (!std::isfinite(iso.K) || !iso.g.allFinite()) return 0.0;  // so far away that U underflows
  if (!(iso.g.squaredNorm() > 0.0)) return 0.0;  // a box's centre, a capsule's axis: no direction
  const double Kc = std::max(iso.K, iso.k_min);
  const FieldVector g = iso.g;
  const FieldVector n = iso.surface.normal;
  double U = 0.0;
  if (o.volumetric_gain > 0.0) {
    const double e = std::exp(-o.volumetric_decay * Kc);
    U += o.volumetric_gain * e / Kc;
    if (C != nullptr) {
      *C += (o.volumetric_gain * e * (o.volumetric_decay / Kc + 1.0 / (Kc * Kc))) * g;
    }
  }
  const Polar rel = polar(v - o.velocity);
  const double minus_cos = std::clamp(-rel.direction.dot(n), 0.0, 1.0);
  if (o.volumetric_lambda > 0.0 && minus_cos > 0.0) {
    const double power = std::pow(Kc, o.volumetric_eta);
    const double gain = o.volumetric_lambda * rel.norm;
    U += gain * std::pow(minus_cos, o.volumetric_beta) / power;
    if (C != nullptr) {
      const Eigen::Vector3d& axis = iso.surface.axis;
      FieldVector grad_cos = rel.direction + minus_cos * n;
      grad_cos -= FieldVector(axis.dot(rel.direction.head<3>()) * axis);
      grad_cos *= std::min(iso.surface.curvature, 1.0 / o.min_distance);
      *C += (gain * o.volumetric_beta * std::pow(minus_cos, o.volumetric_beta - 1.0) / power) *
                grad_cos +
            (gain * o.volumetric_eta * std::pow(minus_cos, o.volumetric_beta) / (power * Kc)) * g;
    }
  }
  return U;
}

// Hoffmann et al. 2009: C += gamma |v_rel| phi exp(-beta phi) exp(-k p) s (see add_coupling).
void steering(const Obstacle& o, const Eigen::Ref<const Eigen::VectorXd>& v, const Geometry& g,
              Eigen::Ref<Eigen::VectorXd> C) {
  if (o.position.size() < 2) return;
  const Polar rel = polar(v - o.velocity);
  if (!(rel.norm > 0.0) || !(g.shaped || g.centre_distance > 0.0)) return;
  const double along = -g.n.dot(rel.direction);  // cos phi, phi the angle to o - x
  if (!(along > 0.0)) return;                    // moving away or sideways: no steering
  // s = the part of n = (x - o)/|x - o| normal to v_rel: Hoffmann's R v / |v|. For a shape n is
  // its surface normal: the direction to the obstacle is the nearest surface point minus x, -n.
  const FieldVector normal = g.n + along * rel.direction;
  const Polar side = polar(normal);
  const double phi = std::atan2(side.norm, along);
  FieldVector s = side.direction;
  if (!(side.norm > 1e-12)) s = head_on_escape(rel.direction);
  const double angle = std::max(phi, kSteeringHeadOn);
  const double gain = o.gamma * rel.norm * angle * std::exp(-o.steering_beta * angle) *
                      std::exp(-o.steering_decay * g.p);
  C += gain * s;
}

// Rotational modulation (EQUATIONS.md). Each modulation obstacle i within its reach holds the
// relative velocity v - v_o,i out of the cone of half-angle theta_i = (pi/2) h(Gamma_i) around its
// inward normal -n_i: an approaching velocity inside the cone is turned, at its speed, onto the
// cone's surface in the plane of -n_i and itself (a projection onto the cone: idempotent). The
// obstacles act in turn, the farthest (largest Gamma) first and the nearest last, on one velocity
// (a product of modulations, Khansari-Zadeh and Billard 2012); z tracks the result with the gain
// of the nearest: C += k tau (v_m - v).
double modulation_reach_weight(double gamma, double reach) {
  const double inner = 1.0 + kModulationMargin;  // the margin's outer edge: the half space
  const double u = std::clamp((gamma - inner) / (reach - inner), 0.0, 1.0);
  return (1.0 - u) * (1.0 - u) * (1.0 + 2.0 * u);
}

// What the modulation turns the velocity around: one modulation obstacle, or the enclosing
// sphere of a cluster of touching still ones (EQUATIONS.md, "Rotational modulation", step 0).
// `gains` gives the reach, tau_m and k.
struct Body {
  FieldVector centre;
  FieldVector velocity;
  double radius = 0.0;  // > 0: the obstacle's radius floored at its min_distance (modulation_size)
  const Obstacle* gains = nullptr;
  const Obstacle* solid = nullptr;  // a box, capsule or plane: Gamma from its surface
};

// Where x is for body b: Gamma, the outward normal n and the surface distance (a sphere's
// |x - o| - r). False at a sphere's centre, where there is no normal.
struct BodyPoint {
  double gamma = 1.0;
  FieldVector n;
  double distance = 0.0;
};

bool body_point(const Body& b, const Eigen::Ref<const Eigen::VectorXd>& x, BodyPoint& at) {
  if (b.solid != nullptr) {
    const Eigen::Vector3d point = x;
    const SurfaceDistance s = surface_distance(obstacle_shape(*b.solid), point);
    at.gamma = std::max(1.0 + s.distance / b.radius, 1.0);
    at.n = s.normal;
    at.distance = s.distance;
    return true;
  }
  const Polar d = polar(x - b.centre);
  if (!(d.norm > 0.0)) return false;  // at the centre: no normal
  at.gamma = std::max(d.norm / b.radius, 1.0);
  at.n = d.direction;
  at.distance = d.norm - b.radius;
  return true;
}

double body_gamma(const Body& b, const Eigen::Ref<const Eigen::VectorXd>& x) {
  if (b.solid != nullptr) {
    const Eigen::Vector3d point = x;
    return std::max(1.0 + surface_distance(obstacle_shape(*b.solid), point).distance / b.radius,
                    1.0);
  }
  return std::max(polar(x - b.centre).norm / b.radius, 1.0);
}

// Within the margin of a box, capsule or plane the outward normal speed is held at >= the push
// speed (EQUATIONS.md), as a sphere's in modulate_one.
void margin_push(const Body& b, const BodyPoint& at, FieldVector& v) {
  const double depth = kModulationMargin * b.radius - at.distance;
  if (depth > 0.0) {
    const double push = kModulationPush / b.gains->modulation_tau * depth;
    const double outward = (v - b.velocity).dot(at.n);
    if (outward < push) v += (push - outward) * at.n;
  }
}

// Turns v (in place) out of body b's cone and, within its margin, pushes it out.
void modulate_one(const Body& b, const Eigen::Ref<const Eigen::VectorXd>& x, FieldVector& v) {
  BodyPoint at;
  if (!body_point(b, x, at)) return;
  const FieldVector& n = at.n;
  const double h = modulation_reach_weight(at.gamma, b.gains->modulation_reach);
  if (!(h > 0.0)) return;
  const Polar rel = polar(v - b.velocity);
  const double along = -n.dot(rel.direction);            // cos psi, psi the angle to -n
  const double cone = 0.5 * 3.14159265358979323846 * h;  // theta, the cone's half-angle
  if (b.solid != nullptr) {
    // A box, capsule or plane (EQUATIONS.md, "Rotational modulation", shapes): an approaching w
    // keeps its angle max(psi, theta) to -n and turns, in the tangent plane, toward
    // w_t + h (cos psi / (r . n)) r_t, r = (x - o)/|x - o| from the solid's centre (Huber et al.'s
    // reference direction; a plane has none), which leads off a flat face away from the centre.
    if (!(rel.norm > 0.0 && along > 0.0)) return margin_push(b, at, v);
    FieldVector tangential = rel.direction + along * n;  // w's part normal to n, / |w|
    if (b.solid->shape != ShapeKind::kPlane) {
      const Polar r = polar(x - b.centre);
      const double rn = r.direction.dot(n);
      if (rn > 0.0) tangential += (h * along / rn) * (r.direction - rn * n);
    }
    const Polar side = polar(tangential);
    FieldVector t = side.direction;
    if (!(side.norm > 1e-12)) t = head_on_escape(n);
    const double c = std::min(along, std::cos(cone));  // cos max(psi, theta)
    v = b.velocity + rel.norm * (-c * n + std::sqrt(std::max(0.0, 1.0 - c * c)) * t);
    return margin_push(b, at, v);
  }
  if (rel.norm > 0.0 && along > std::cos(cone)) {  // psi < theta: inside the cone, turned onto it
    const Polar side = polar(rel.direction + along * n);  // the part normal to n
    FieldVector t = side.direction;
    if (!(side.norm > 1e-12)) t = head_on_escape(n);
    v = b.velocity + rel.norm * (-std::cos(cone) * n + std::sin(cone) * t);
  }
  // Within the margin the outward normal speed is held at >= the push speed (EQUATIONS.md).
  const double depth = kModulationMargin * b.radius - at.distance;
  if (depth > 0.0) {
    const double push = kModulationPush / b.gains->modulation_tau * depth;
    const double outward = (v - b.velocity).dot(n);
    if (outward < push) v += (push - outward) * n;
  }
}

bool takes(const Obstacle& o, ObstacleMotion which) {
  if (o.field != FieldType::kModulation) return false;
  if (which == ObstacleMotion::kAll) return true;
  return (o.velocity.squaredNorm() > 0.0) == (which == ObstacleMotion::kMoving);
}

Body body_of(const Obstacle& o) {
  if (o.shape != ShapeKind::kSphere) return {o.position, o.velocity, modulation_size(o), &o, &o};
  return {o.position, o.velocity, std::max(o.radius, o.min_distance), &o};
}

// The most obstacles the modulation looks at, and the most it holds within reach.
constexpr int kTaken = 64;
constexpr int kHeld = 32;
constexpr int kEnclosingSteps = 16;

// The sphere enclosing cluster r (the obstacles index[j] with cluster[j] == r, of `taken`): from
// the middle of their bounding box, Badoiu and Clarkson's iteration (each step moves the centre
// 1/(k+1) of the way to the farthest surface point), the smallest radius seen kept. Its gains
// are those of obstacle index[r].
Body enclosing_sphere(const Obstacle* obstacles, const int* index, const int* cluster, int taken,
                      int r) {
  const Obstacle& first = obstacles[index[r]];
  const Eigen::Index d = first.position.size();
  FieldVector lo = FieldVector::Constant(d, std::numeric_limits<double>::infinity());
  FieldVector hi = -lo;
  for (int j = 0; j < taken; ++j) {
    if (cluster[j] != r) continue;
    const Body m = body_of(obstacles[index[j]]);
    lo = lo.cwiseMin(m.centre - FieldVector::Constant(d, m.radius));
    hi = hi.cwiseMax(m.centre + FieldVector::Constant(d, m.radius));
  }
  // The farthest member's reach from c (its centre distance plus its radius), and which it is.
  const auto farthest = [&](const FieldVector& c, int* which) {
    double reach = -1.0;
    for (int j = 0; j < taken; ++j) {
      if (cluster[j] != r) continue;
      const Obstacle& m = obstacles[index[j]];
      const double here = (m.position - c).norm() + std::max(m.radius, m.min_distance);
      if (here > reach) {
        reach = here;
        *which = j;
      }
    }
    return reach;
  };
  int far = r;
  Body hull{0.5 * (lo + hi), FieldVector::Zero(d), 0.0, &first};
  hull.radius = farthest(hull.centre, &far);
  FieldVector c = hull.centre;
  for (int step = 1; step <= kEnclosingSteps; ++step) {  // far: the farthest member from c
    const Obstacle& m = obstacles[index[far]];
    const Polar to = polar(m.position - c);
    const FieldVector point = m.position + std::max(m.radius, m.min_distance) * to.direction;
    c += (point - c) / (step + 1.0);
    const double radius = farthest(c, &far);
    if (radius < hull.radius) {
      hull.radius = radius;
      hull.centre = c;
    }
  }
  return hull;
}

// The bodies the modulation turns around (at most kTaken): each taken obstacle, except that a
// cluster of >= 2 still spheres that touch (a chain of pairs with |o_i - o_j| <= r_i + r_j) is
// one body, its enclosing sphere (centre the middle of the spheres' bounding box, radius the
// farthest sphere's reach from it), when neither x nor the goal lies within that sphere's
// margin. Without a goal there are no clusters.
int gather_bodies(const Obstacle* obstacles, int count, const Eigen::Ref<const Eigen::VectorXd>& x,
                  const double* goal, ObstacleMotion which, std::array<Body, kTaken>& bodies,
                  int& next) {
  std::array<int, kTaken> index;
  int taken = 0;
  next = 0;
  for (; next < count && taken < kTaken; ++next) {
    if (takes(obstacles[next], which)) index[taken++] = next;
  }
  // Union-find over the still ones that touch; parent[k] == k for a root.
  std::array<int, kTaken> parent;
  for (int k = 0; k < taken; ++k) parent[k] = k;
  const auto root = [&parent](int k) {
    while (parent[k] != k) k = parent[k] = parent[parent[k]];
    return k;
  };
  // Clusters are of still spheres only: a box, capsule or plane acts alone.
  const auto still = [&](int k) {
    const Obstacle& o = obstacles[index[k]];
    return o.shape == ShapeKind::kSphere && !(o.velocity.squaredNorm() > 0.0);
  };
  if (goal != nullptr) {
    for (int a = 0; a < taken; ++a) {
      if (!still(a)) continue;
      const Obstacle& oa = obstacles[index[a]];
      for (int b = a + 1; b < taken; ++b) {
        if (!still(b)) continue;
        const Obstacle& ob = obstacles[index[b]];
        const double reach =
            std::max(oa.radius, oa.min_distance) + std::max(ob.radius, ob.min_distance);
        if ((oa.position - ob.position).squaredNorm() <= reach * reach) parent[root(b)] = root(a);
      }
    }
  }
  // Each taken obstacle's cluster (its root) and the clusters' sizes, once.
  std::array<int, kTaken> cluster;
  std::array<int, kTaken> members{};
  for (int k = 0; k < taken; ++k) ++members[cluster[k] = root(k)];
  int out = 0;
  for (int k = 0; k < taken; ++k) {
    const Obstacle& o = obstacles[index[k]];
    if (members[cluster[k]] == 1) {
      bodies[out++] = body_of(o);
      continue;
    }
    if (cluster[k] != k) continue;  // a cluster is gathered once, at its root's turn
    const Body hull = enclosing_sphere(obstacles, index.data(), cluster.data(), taken, k);
    const double outside = (1.0 + kModulationMargin) * hull.radius;
    const Eigen::Map<const Eigen::VectorXd> g(goal, o.position.size());
    if ((x - hull.centre).norm() > outside && (g - hull.centre).norm() > outside) {
      bodies[out++] = hull;
      continue;
    }
    for (int j = 0; j < taken; ++j) {
      if (cluster[j] == k) bodies[out++] = body_of(obstacles[index[j]]);
    }
  }
  return out;
}

void modulation_union(const Obstacle* obstacles, int count,
                      const Eigen::Ref<const Eigen::VectorXd>& x,
                      const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> C,
                      ObstacleMotion which = ObstacleMotion::kAll, const double* goal = nullptr) {
  if (x.size() < 2) return;
  // No obstacle of this field (the usual case): nothing to turn, and the body arrays below are
  // not built.
  bool any = false;
  for (int i = 0; i < count && !any; ++i) any = takes(obstacles[i], which);
  if (!any) return;
  // The bodies of the first kTaken modulation obstacles (clusters among them), then every
  // further obstacle alone; of them those within reach, nearest (smallest Gamma) first; beyond
  // kHeld of them the farthest are left out.
  std::array<Body, kTaken> bodies;
  int next = 0;
  const int n = gather_bodies(obstacles, count, x, goal, which, bodies, next);
  std::array<std::pair<double, Body>, kHeld> near;
  int held = 0;
  const auto consider = [&](const Body& b) {
    const double gamma = body_gamma(b, x);
    if (!(gamma < b.gains->modulation_reach)) return;
    int at = std::min(held, kHeld - 1);
    if (held == kHeld && !(gamma < near[at].first)) return;
    while (at > 0 && gamma < near[at - 1].first) {
      near[at] = near[at - 1];
      --at;
    }
    near[at] = {gamma, b};
    held = std::min(held + 1, kHeld);
  };
  for (int i = 0; i < n; ++i) consider(bodies[i]);
  for (int i = next; i < count; ++i) {
    if (takes(obstacles[i], which)) consider(body_of(obstacles[i]));
  }
  if (held == 0) return;
  FieldVector v_m = v;
  for (int k = held - 1; k >= 0; --k) modulate_one(near[k].second, x, v_m);
  const Obstacle& nearest = *near[0].second.gains;
  C += (nearest.modulation_gain * nearest.modulation_tau) * (v_m - v);
}

}  // namespace

const std::array<ObstacleGain, 16>& obstacle_gains() {
  static const std::array<ObstacleGain, 16> table = {{
      {"lambda", &Obstacle::lambda},
      {"beta", &Obstacle::beta},
      {"eta", &Obstacle::eta},
      {"influence", &Obstacle::influence},
      {"min_distance", &Obstacle::min_distance},
      {"gamma", &Obstacle::gamma},
      {"steering_beta", &Obstacle::steering_beta},
      {"steering_decay", &Obstacle::steering_decay},
      {"volumetric_lambda", &Obstacle::volumetric_lambda},
      {"volumetric_beta", &Obstacle::volumetric_beta},
      {"volumetric_eta", &Obstacle::volumetric_eta},
      {"volumetric_gain", &Obstacle::volumetric_gain},
      {"volumetric_decay", &Obstacle::volumetric_decay},
      {"modulation_gain", &Obstacle::modulation_gain},
      {"modulation_tau", &Obstacle::modulation_tau},
      {"modulation_reach", &Obstacle::modulation_reach},
  }};
  return table;
}

double Obstacle::*obstacle_gain(const char* name) {
  for (const ObstacleGain& gain : obstacle_gains()) {
    if (std::string(name) == gain.name) return gain.member;
  }
  return nullptr;
}

const char* to_string(FieldType field) {
  switch (field) {
    case FieldType::kStatic:
      return "static";
    case FieldType::kDynamic:
      return "dynamic";
    case FieldType::kSteering:
      return "steering";
    case FieldType::kVolumetric:
      return "volumetric";
    case FieldType::kModulation:
      return "modulation";
  }
  return "?";
}

FieldVector head_on_escape(const Eigen::Ref<const Eigen::VectorXd>& v) {
  FieldVector e = FieldVector::Zero(v.size());
  if (v.size() < 2) return e;
  const Polar p = polar(v);
  if (!(p.norm > 0.0)) return e;
  const FieldVector& u = p.direction;
  Eigen::Index best = 0;
  double best_norm = -1.0;
  for (Eigen::Index k = 0; k + 1 < u.size(); ++k) {
    const double norm = std::hypot(u[k], u[k + 1]);
    if (norm > best_norm) {
      best_norm = norm;
      best = k;
    }
  }
  e[best] = -u[best + 1];
  e[best + 1] = u[best];
  return e / e.norm();
}

double modulation_size(const Obstacle& obstacle) {
  switch (obstacle.shape) {
    case ShapeKind::kBox:
      return std::max(obstacle.half_extents.minCoeff() + obstacle.radius, obstacle.min_distance);
    case ShapeKind::kPlane:
      return kPlaneReference;
    case ShapeKind::kSphere:
    case ShapeKind::kCapsule:
      break;
  }
  return std::max(obstacle.radius, obstacle.min_distance);
}

double modulation_gamma(const Obstacle& obstacle, const Eigen::Ref<const Eigen::VectorXd>& x) {
  return body_gamma(body_of(obstacle), x);
}

double volumetric_isopotential(const Obstacle& obstacle,
                               const Eigen::Ref<const Eigen::VectorXd>& x) {
  if (obstacle.shape != ShapeKind::kSphere) {
    const Eigen::Vector3d at = x;
    return solid_isopotential(obstacle, at).K;
  }
  return (x - obstacle.position).cwiseProduct(inverse_axes(obstacle)).squaredNorm() - 1.0;
}

int nearest_obstacle(const Obstacle* obstacles, int count,
                     const Eigen::Ref<const Eigen::VectorXd>& x) {
  int nearest = -1;
  double distance = std::numeric_limits<double>::infinity();
  for (int i = 0; i < count; ++i) {
    const double d = surface_distance(obstacles[i], x);
    if (nearest < 0 || d < distance) {
      nearest = i;
      distance = d;
    }
  }
  return nearest;
}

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

Shape obstacle_shape(const Obstacle& obstacle) {
  assert(obstacle.position.size() == 3);
  Shape shape;
  shape.kind = obstacle.shape;
  shape.centre = obstacle.position.head<3>();
  shape.rotation = obstacle.rotation;
  shape.half_extents = obstacle.half_extents;
  shape.radius = obstacle.radius;
  shape.half_length = obstacle.half_length;
  shape.normal = obstacle.normal;
  return shape;
}

double surface_distance(const Obstacle& obstacle, const Eigen::Ref<const Eigen::VectorXd>& x) {
  assert(x.size() == obstacle.position.size());
  if (obstacle.shape != ShapeKind::kSphere) {
    const Eigen::Vector3d at = x;
    return surface_distance(obstacle_shape(obstacle), at).distance;
  }
  if (obstacle.semi_axes.size() == 0) return polar_norm(x - obstacle.position) - obstacle.radius;
  const Polar d = polar(x - obstacle.position);
  if (!(d.norm > 0.0)) return -obstacle.semi_axes.minCoeff();
  // The ellipsoid's radius along the ray from the centre through x.
  const double along = 1.0 / d.direction.cwiseQuotient(obstacle.semi_axes).norm();
  return d.norm - along;
}

double potential(const Obstacle& obstacle, const Eigen::Ref<const Eigen::VectorXd>& x,
                 const Eigen::Ref<const Eigen::VectorXd>& v) {
  if (obstacle.field == FieldType::kSteering || obstacle.field == FieldType::kModulation) {
    return 0.0;
  }
  if (obstacle.field == FieldType::kVolumetric) return volumetric(obstacle, x, v, nullptr);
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
  if (obstacle.field == FieldType::kVolumetric) {
    volumetric(obstacle, x, v, &C);
    return;
  }
  const Geometry g = geometry(obstacle, x);
  if (obstacle.field == FieldType::kSteering) {
    steering(obstacle, v, g, C);
    return;
  }
  if (obstacle.field == FieldType::kModulation) {
    modulation_union(&obstacle, 1, x, v, C);
    return;
  }
  if (obstacle.field == FieldType::kStatic) {
    if (g.p > obstacle.influence) return;
    C += (obstacle.eta * (1.0 / g.p - 1.0 / obstacle.influence) / (g.p * g.p)) * g.n;
    return;
  }
  const Approach a = approach(obstacle, v, g);
  if (!(a.minus_cos > 0.0)) return;
  if (g.shaped) {
    // grad c = (dn/dx)^T w = curvature (w - c n - (axis . w) axis), c = -minus_cos.
    FieldVector t = a.w + a.minus_cos * g.n;
    t -= FieldVector(g.axis.dot(a.w.head<3>()) * g.axis);
    const double tangential_gain =
        obstacle.beta * std::pow(a.minus_cos, obstacle.beta - 1.0) * g.curvature / g.p;
    const double radial_gain = std::pow(a.minus_cos, obstacle.beta) / (g.p * g.p);
    const double gain = obstacle.lambda * a.speed;
    C += (gain * tangential_gain) * t + (gain * radial_gain) * g.n;
    return;
  }
  const double grad_cos_scale = 1.0 / std::max(g.centre_distance, obstacle.min_distance);
  const double tangential_gain =
      obstacle.beta * std::pow(a.minus_cos, obstacle.beta - 1.0) * grad_cos_scale / g.p;
  const double radial_gain = std::pow(a.minus_cos, obstacle.beta) / (g.p * g.p);
  const double gain = obstacle.lambda * a.speed;
  C += (gain * tangential_gain) * (a.w + a.minus_cos * g.n) + (gain * radial_gain) * g.n;
}

void add_modulation(const Obstacle* obstacles, int count,
                    const Eigen::Ref<const Eigen::VectorXd>& x,
                    const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> C,
                    ObstacleMotion which) {
  assert(count >= 0 && (count == 0 || obstacles != nullptr));
  modulation_union(obstacles, count, x, v, C, which);
}

void add_modulation(const Obstacle* obstacles, int count,
                    const Eigen::Ref<const Eigen::VectorXd>& x,
                    const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> C,
                    ObstacleMotion which, const Eigen::Ref<const Eigen::VectorXd>& goal) {
  assert(count >= 0 && (count == 0 || obstacles != nullptr));
  assert(goal.size() == x.size());
  modulation_union(obstacles, count, x, v, C, which, goal.data());
}

void obstacle_coupling(const Obstacle* obstacles, int count,
                       const Eigen::Ref<const Eigen::VectorXd>& x,
                       const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> C) {
  assert(count >= 0 && (count == 0 || obstacles != nullptr));
  C.setZero();
  for (int i = 0; i < count; ++i) {
    if (obstacles[i].field != FieldType::kModulation) add_coupling(obstacles[i], x, v, C);
  }
  modulation_union(obstacles, count, x, v, C);
}

void obstacle_coupling(const Obstacle* obstacles, int count,
                       const Eigen::Ref<const Eigen::VectorXd>& x,
                       const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> C,
                       const Eigen::Ref<const Eigen::VectorXd>& goal) {
  assert(count >= 0 && (count == 0 || obstacles != nullptr));
  assert(goal.size() == x.size());
  C.setZero();
  for (int i = 0; i < count; ++i) {
    if (obstacles[i].field != FieldType::kModulation) add_coupling(obstacles[i], x, v, C);
  }
  modulation_union(obstacles, count, x, v, C, ObstacleMotion::kAll, goal.data());
}

double min_surface_distance(const Obstacle* obstacles, int count,
                            const Eigen::Ref<const Eigen::VectorXd>& x) {
  assert(count >= 0 && (count == 0 || obstacles != nullptr));
  double nearest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < count; ++i) nearest = std::min(nearest, surface_distance(obstacles[i], x));
  return nearest;
}

}  // namespace dmpfield
