// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Potential-field coupling terms for obstacle avoidance: the static field of Khatib (report
/// eq. 3.1) and the dynamic field of Park, Hoffmann, Pastor and Schaal 2008 (report eqs. 3.3-3.8),
/// summed over several obstacles (report eq. 3.9). The coupling term C is added to the
/// transformation system: tau * zdot = alpha_z (beta_z (g - y) - z) + f(x) + C (report eq. 3.2).
///
/// Geometry shared by both fields, for a controlled point x and an obstacle with centre o and
/// radius r (all in the units of the DMP state, e.g. m):
///   d = x - o,  n = d / |d| (outward unit normal; n = 0 at the centre, where |d| = 0),
///   p = max(|d| - r, min_distance)   the saturated surface distance,
///   v_rel = v - v_o                  the velocity of x relative to the obstacle,
/// where v is the physical velocity of x, dy/dt = z / tau (units per second), not z.
/// Saturation: where |d| - r < min_distance (near, on or inside the sphere) p stays at
/// min_distance, so nothing divides by zero or changes sign, and C keeps pushing along +n.
/// Outside that region C == -grad_x U exactly; inside it C is the continuous extension of the
/// outside formula (see add_coupling).
///
/// Real-time use: potential, add_coupling, obstacle_coupling, surface_distance and
/// min_surface_distance allocate nothing and never throw, provided x, v and C are vectors with
/// contiguous storage (VectorXd, FieldVector, Map, contiguous blocks). Passing an expression
/// such as `a + b` for x or v makes Eigen::Ref build a heap temporary. Call Obstacle::validate()
/// once at the boundary (when obstacles are configured or received); the preconditions below are
/// then only checked with assert() in debug builds.
#pragma once

#include <limits>

#include <Eigen/Core>

namespace dmpfield {

/// Largest state dimension a field handles (3-D position up to a 6-D pose-like state).
inline constexpr int kMaxFieldDimension = 6;

/// The clearance (m) to no obstacle: +infinity, the distance to the nearest of none. One value
/// everywhere: in the library, on the LCM channels (IIWA_STATUS, PLANNER_STATE) and in the
/// Python tools; JSON, which has no infinity, writes it as null.
inline constexpr double kNoObstacle = std::numeric_limits<double>::infinity();

/// Vector of 1..kMaxFieldDimension entries with inline (stack) storage: fields never allocate.
using FieldVector =
    Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxFieldDimension, 1>;

/// kStatic: Khatib's field (eq. 3.1), depends on position only.
/// kDynamic: Park 2008's field (eq. 3.3), depends on position and relative velocity.
enum class FieldType { kStatic, kDynamic };

/// One spherical (or point) obstacle and the parameters of its field.
struct Obstacle {
  FieldVector position;  ///< o, centre, same space and units as the DMP state (e.g. m)
  FieldVector velocity;  ///< v_o, units per second; zero for a static obstacle
  double radius = 0.0;   ///< r >= 0, sphere radius; 0 = point obstacle
  /// Which field acts: kStatic (eq. 3.1) or kDynamic (eq. 3.3).
  FieldType field = FieldType::kDynamic;
  double lambda = 10.0;        ///< dynamic field strength, >= 0 (eq. 3.3)
  double beta = 2.0;           ///< dynamic field exponent, >= 1 (eq. 3.3)
  double eta = 1.0;            ///< static field gain, >= 0 (eq. 3.1)
  double influence = 0.5;      ///< static field influence radius p0 > min_distance (eq. 3.1)
  double min_distance = 1e-3;  ///< saturation distance > 0: p is clamped to >= this

  /// Throws std::invalid_argument naming the member, its value and the expected range unless:
  /// position has 1..kMaxFieldDimension entries, velocity has as many, all entries are finite,
  /// field is kStatic or kDynamic, radius >= 0, lambda >= 0, beta >= 1, eta >= 0,
  /// min_distance > 0 and influence > min_distance (all finite). Every parameter is checked
  /// whatever the field type. beta < 1 is rejected because (-cos theta)^(beta-1) in eq. 3.6
  /// is unbounded as theta -> 90 degrees.
  void validate() const;
  /// The same checks without the exception: true when validate() would not throw. Allocates
  /// nothing, for the checks on real-time paths.
  bool is_valid() const;

  /// Moves a constant-velocity obstacle: position += velocity * dt (dt in s), by move_centre.
  void advance(double dt);
};

/// The one formula of a moving obstacle's centre (constant velocity): position += velocity *
/// elapsed (m, m/s, s), used by Obstacle::advance, ObstacleSet::at and obstacle-send. Precondition:
/// position.size() == velocity.size(). Allocates nothing.
void move_centre(Eigen::Ref<Eigen::VectorXd> position,
                 const Eigen::Ref<const Eigen::VectorXd>& velocity, double elapsed);

/// |x - o| - r: distance from x to the obstacle's surface, negative inside the sphere (not
/// saturated). Precondition: x.size() == obstacle.position.size().
double surface_distance(const Obstacle& obstacle, const Eigen::Ref<const Eigen::VectorXd>& x);

/// The potential U at x (eq. 3.1 for kStatic, eq. 3.3 for kDynamic), with the saturated p:
///   static:  U = eta/2 (1/p - 1/p0)^2 for p <= p0, else 0                       (eq. 3.1)
///   dynamic: cos theta = v_rel . n / |v_rel|                                    (eq. 3.4)
///            U = lambda (-cos theta)^beta |v_rel| / p for cos theta < 0, else 0 (eq. 3.3)
/// v is the velocity of x (ignored by the static field). U = 0 for the dynamic field when
/// v_rel = 0 or x is exactly at the centre (n = 0).
/// Preconditions: x.size() == v.size() == obstacle.position.size(); finite inputs.
double potential(const Obstacle& obstacle, const Eigen::Ref<const Eigen::VectorXd>& x,
                 const Eigen::Ref<const Eigen::VectorXd>& v);

/// C += -grad_x U for this obstacle (x-gradient at fixed v):
///   static:  C += eta (1/p - 1/p0) / p^2 * n for p <= p0                       (eq. 3.1)
///   dynamic, for cos theta < 0 (eqs. 3.5-3.8, with c = cos theta, w = v_rel / |v_rel|):
///            C += lambda |v_rel| [ beta (-c)^(beta-1) grad c / p + (-c)^beta n / p^2 ],
///            grad c = (w - c n) / max(|d|, min_distance).
/// For r = 0 and |d| >= min_distance this is eq. 3.6 exactly. The gradient of n involves |d|,
/// not p; the clamp on |d| only acts in the saturated region. In that region the n / p^2 term
/// is kept (the true gradient of the clamped p is zero there) so that C . n >= 0: C points
/// outward or is zero, never inward. C is zero at the centre, for v_rel = 0 and when moving
/// away (c >= 0), and tends to 0 continuously as |v_rel| -> 0 (every term carries |v_rel|).
/// The result is finite for all finite inputs: norms and directions are computed with scaling,
/// so |v_rel| = 1e-300 or |d| = 1e-300 neither underflow nor divide by zero. For beta = 1 the
/// dynamic C jumps at theta = 90 degrees; for beta > 1 it is continuous.
/// Preconditions: x.size() == v.size() == C.size() == obstacle.position.size(); finite inputs.
void add_coupling(const Obstacle& obstacle, const Eigen::Ref<const Eigen::VectorXd>& x,
                  const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> C);

/// C = sum over the obstacles of add_coupling (eq. 3.9): overwrites C (C = 0 when count == 0).
/// obstacles points at `count` contiguous obstacles (array, std::vector::data(), std::array);
/// it may be null when count == 0. Preconditions: count >= 0; every obstacle has the dimension
/// of x, v and C.
void obstacle_coupling(const Obstacle* obstacles, int count,
                       const Eigen::Ref<const Eigen::VectorXd>& x,
                       const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> C);

/// Smallest surface_distance over the obstacles; +infinity when count == 0.
double min_surface_distance(const Obstacle* obstacles, int count,
                            const Eigen::Ref<const Eigen::VectorXd>& x);

}  // namespace dmpfield
