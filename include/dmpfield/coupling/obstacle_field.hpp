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
/// For a box, capsule or plane (Obstacle::shape) every method takes the same from the solid's
/// surface instead (shapes.hpp, surface_distance): p = max(distance, min_distance), n the outward
/// normal there, and the normal's derivative dn/dx = kappa (I - n n^T - a a^T) where the dynamic
/// field needs grad n (kappa capped at 1 / min_distance); a sphere's numbers are unchanged
/// (EQUATIONS.md, "Shapes in the fields").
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

#include <array>
#include <limits>

#include <Eigen/Core>

#include "dmpfield/coupling/shapes.hpp"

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
/// kSteering: Hoffmann, Pastor, Park and Schaal 2009's steering angle (EQUATIONS.md), turns the
///   relative velocity away from the obstacle; not a gradient.
/// kVolumetric: Ginesi et al. 2019/2021's volumetric potentials on the ellipsoid's isopotential
///   (EQUATIONS.md): the dynamic one plus, with volumetric_gain > 0, the static one.
/// kModulation: rotational modulation of the velocity (after Khansari-Zadeh and Billard 2012 and
///   Huber, Billard and Slotine 2019), adapted to the DMP's second-order system (EQUATIONS.md).
enum class FieldType { kStatic, kDynamic, kSteering, kVolumetric, kModulation };

/// The configuration and message name of a field: "static", "dynamic", "steering", "volumetric".
const char* to_string(FieldType field);

/// One obstacle and the parameters of its field: a sphere (or point) in any dimension, or in 3-D
/// a box, capsule or plane (shapes.hpp; every shape is a core dilated by `radius`).
struct Obstacle {
  FieldVector position;  ///< o, centre, same space and units as the DMP state (e.g. m)
  FieldVector velocity;  ///< v_o, units per second; zero for a static obstacle
  /// r >= 0: the sphere's radius (0 = point obstacle), the capsule's (> 0), the rounding of a
  /// box's edges or the plane's offset along its normal (0: the box or plane itself).
  double radius = 0.0;
  /// The solid (shapes.hpp). Any other than kSphere needs a 3-entry position; the whole solid
  /// moves with velocity, its rotation stays.
  ShapeKind shape = ShapeKind::kSphere;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< box, capsule: local to world
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();  ///< box, each > 0
  double half_length = 0.0;                                ///< capsule, >= 0 (axis: local z)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();       ///< plane, outward unit normal
  /// Which field acts: kStatic (eq. 3.1) or kDynamic (eq. 3.3).
  FieldType field = FieldType::kDynamic;
  double lambda = 10.0;        ///< dynamic field strength, >= 0 (eq. 3.3)
  double beta = 2.0;           ///< dynamic field exponent, >= 1 (eq. 3.3)
  double eta = 1.0;            ///< static field gain, >= 0 (eq. 3.1)
  double influence = 0.5;      ///< static field influence radius p0 > min_distance (eq. 3.1)
  double min_distance = 1e-3;  ///< saturation distance > 0: p is clamped to >= this
  /// Steering (Hoffmann et al. 2009): gain gamma >= 0 (s: C has the units of the position, v of
  /// position/s), angle decay steering_beta >= 0 (1/rad) and distance decay steering_decay >= 0
  /// (1/position: C carries exp(-steering_decay p); 0 = the paper's form, no distance factor).
  /// Defaults as movement_primitives' (gamma 1000, beta 20/pi).
  double gamma = 1000.0;
  double steering_beta = 20.0 / 3.14159265358979323846;
  double steering_decay = 0.0;
  /// Volumetric (Ginesi et al.): the ellipsoid's semi-axes along the coordinate axes (position
  /// units, each > 0, as many as position); empty = the sphere of `radius`. Only with kVolumetric.
  FieldVector semi_axes;
  double volumetric_lambda = 1.0;  ///< dynamic volumetric strength lambda >= 0
  double volumetric_beta = 2.0;    ///< dynamic volumetric exponent beta >= 1 on -cos theta
  double volumetric_eta = 1.0;     ///< dynamic volumetric exponent eta > 0 on the isopotential
  double volumetric_gain = 0.0;    ///< static volumetric gain A >= 0 (0: no static part)
  double volumetric_decay = 1.0;   ///< static volumetric decay eta_s >= 0 in exp(-eta_s C)
  /// Modulation: gain k > 0 with which z tracks the modulated velocity, C = k tau_m (v_m - v)
  /// (tau_m = modulation_tau, s, > 0: the DMP's tau, as C acts on tau dz/dt).
  double modulation_gain = 200.0;
  double modulation_tau = 1.0;
  /// Modulation: Gamma = centre distance / radius (1 + surface distance / modulation_size for
  /// a box, capsule or plane) at which its influence ends (> 1; the turn fades smoothly from the
  /// whole lacking angle at the surface, Gamma 1, to none here).
  double modulation_reach = 5.0;

  /// Throws std::invalid_argument naming the member, its value and the expected range unless:
  /// position has 1..kMaxFieldDimension entries, velocity has as many, all entries are finite,
  /// field is one of FieldType, radius >= 0, lambda >= 0, beta >= 1, eta >= 0,
  /// min_distance > 0, influence > min_distance, gamma, steering_beta, steering_decay >= 0,
  /// volumetric_lambda >= 0, volumetric_beta >= 1, volumetric_eta > 0, volumetric_gain >= 0,
  /// volumetric_decay >= 0 (all finite); semi_axes empty or as many entries as position, each
  /// finite and > 0, and only with kVolumetric and a sphere (a volumetric point, radius 0 without
  /// semi_axes, is the sphere of min_distance); a shape other than kSphere only with 3 position
  /// entries and obstacle_shape(*this).is_valid() (a rotation orthonormal with det 1, a box's
  /// half-extents > 0, a capsule's radius > 0, a unit normal).
  /// Every parameter is checked whatever the field type. beta < 1 is rejected because (-cos
  /// theta)^(beta-1) in eq. 3.6 is unbounded as theta -> 90 degrees.
  void validate() const;
  /// The same checks without the exception: true when validate() would not throw. Allocates
  /// nothing, for the checks on real-time paths.
  bool is_valid() const;

  /// Moves a constant-velocity obstacle: position += velocity * dt (dt in s), by move_centre.
  void advance(double dt);
};

/// The solid of a 3-D obstacle (kind, centre = position, rotation, half_extents, radius,
/// half_length, normal), for the geometry of shapes.hpp. Precondition: position.size() == 3.
Shape obstacle_shape(const Obstacle& obstacle);

/// One scalar gain of Obstacle: its configuration key (config/README.md, `obstacles`) and member.
struct ObstacleGain {
  const char* name;
  double Obstacle::*member;
};

/// Every scalar gain of Obstacle by its configuration key, in declaration order (lambda, beta,
/// ..., modulation_reach): the one table for tools that set a gain by name (dmp-scenarios
/// --sweep, the Python bindings' keywords). Static storage.
const std::array<ObstacleGain, 16>& obstacle_gains();

/// The member of obstacle_gains() named `name`; nullptr for another name.
double Obstacle::*obstacle_gain(const char* name);

/// The one formula of a moving obstacle's centre (constant velocity): position += velocity *
/// elapsed (m, m/s, s), used by Obstacle::advance, ObstacleSet::at and obstacle-send. Precondition:
/// position.size() == velocity.size(). Allocates nothing.
void move_centre(Eigen::Ref<Eigen::VectorXd> position,
                 const Eigen::Ref<const Eigen::VectorXd>& velocity, double elapsed);

/// |x - o| - r: distance from x to the obstacle's surface, negative inside the sphere (not
/// saturated); for a box, capsule or plane its signed distance (shapes.hpp, surface_distance). For
/// an ellipsoid (semi_axes set) the distance along the ray from the centre, |d| (1 - 1/|A^-1 d|)
/// with A = diag(semi_axes): zero on the surface, negative inside, and never less than the
/// Euclidean distance outside (equal for a sphere); -min(semi_axes) at the centre. Precondition:
/// x.size() == obstacle.position.size().
double surface_distance(const Obstacle& obstacle, const Eigen::Ref<const Eigen::VectorXd>& x);

/// The potential U at x (eq. 3.1 for kStatic, eq. 3.3 for kDynamic), with the saturated p:
///   static:  U = eta/2 (1/p - 1/p0)^2 for p <= p0, else 0                       (eq. 3.1)
///   dynamic: cos theta = v_rel . n / |v_rel|                                    (eq. 3.4)
///            U = lambda (-cos theta)^beta |v_rel| / p for cos theta < 0, else 0 (eq. 3.3)
///   volumetric (K = the isopotential, Kc = max(K, 2 min_distance / min semi-axis), g = grad K,
///            cos theta = v_rel . g / (|v_rel| |g|)):
///            U = A exp(-eta_s Kc) / Kc + lambda (-cos theta)^beta |v_rel| / Kc^eta
///            (a box, capsule or plane: its own K and K_min, theta against the surface normal;
///            volumetric_isopotential, EQUATIONS.md)
///   steering: 0 (the steering term is not a gradient field).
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
/// volumetric: C += -grad_x U (EQUATIONS.md gives the gradient), along +g in the saturated
///   region, zero at the centre.
/// modulation: this obstacle's modulation alone, C += k tau (v_m - v) (EQUATIONS.md): v - v_o
///   turned out of the cone of half-angle (pi/2) h(Gamma) around -n, and within the margin its
///   outward normal speed raised to the push speed; zero beyond modulation_reach. For a box,
///   capsule or plane n is its surface normal and the turn leans away from its centre
///   (EQUATIONS.md, "Rotational modulation", shapes).
/// steering: C += gamma |v_rel| phi exp(-steering_beta phi) exp(-steering_decay p) s, phi the
///   angle between v_rel and o - x, s the unit vector normal to v_rel away from the obstacle
///   (Hoffmann's R v / |v|), for phi < 90 degrees, else 0; phi is held at >= kSteeringHeadOn
///   and s is head_on_escape(v_rel) when o - x is parallel to v_rel; 0 in 1-D (EQUATIONS.md).
/// Preconditions: x.size() == v.size() == C.size() == obstacle.position.size(); finite inputs.
void add_coupling(const Obstacle& obstacle, const Eigen::Ref<const Eigen::VectorXd>& x,
                  const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> C);

/// C = sum over the obstacles of add_coupling (eq. 3.9), except that the kModulation obstacles act
/// together, as one modulation of the velocity (nearest last; EQUATIONS.md, "Rotational
/// modulation"), not as a sum: overwrites C (C = 0 when count == 0).
/// obstacles points at `count` contiguous obstacles (array, std::vector::data(), std::array);
/// it may be null when count == 0. Preconditions: count >= 0; every obstacle has the dimension
/// of x, v and C.
void obstacle_coupling(const Obstacle* obstacles, int count,
                       const Eigen::Ref<const Eigen::VectorXd>& x,
                       const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> C);

/// As above, with the DMP's goal: the modulation then also turns around clusters of touching
/// still spheres as one body, their enclosing sphere, while neither x nor the goal lies in it
/// (EQUATIONS.md, "Rotational modulation", step 0), which takes it out of a pocket the spheres
/// form. goal.size() == x.size().
void obstacle_coupling(const Obstacle* obstacles, int count,
                       const Eigen::Ref<const Eigen::VectorXd>& x,
                       const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> C,
                       const Eigen::Ref<const Eigen::VectorXd>& goal);

/// Which obstacles add_modulation takes: all, only those with a velocity (moving) or only those
/// without one (still).
enum class ObstacleMotion { kAll, kMoving, kStill };

/// C += the one modulation of the kModulation obstacles among `obstacles` (EQUATIONS.md,
/// "Rotational modulation"), of those that `which` takes; the other fields are left out.
/// obstacle_coupling calls it with kAll; the planner after tau with kMoving and kStill, as it
/// gates the still obstacles' field. Allocates nothing; preconditions as obstacle_coupling's.
void add_modulation(const Obstacle* obstacles, int count,
                    const Eigen::Ref<const Eigen::VectorXd>& x,
                    const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> C,
                    ObstacleMotion which = ObstacleMotion::kAll);

/// As above, with the DMP's goal, for the clusters (see obstacle_coupling with a goal).
void add_modulation(const Obstacle* obstacles, int count,
                    const Eigen::Ref<const Eigen::VectorXd>& x,
                    const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> C,
                    ObstacleMotion which, const Eigen::Ref<const Eigen::VectorXd>& goal);

/// Smallest angle (rad) the steering field uses: near head-on, phi exp(-beta phi) is held at its
/// value at this angle so that the exact head-on case, where Hoffmann's formula is zero, pushes.
inline constexpr double kSteeringHeadOn = 0.01;

/// The modulation's margin, a fraction of the radius: within kModulationMargin r of the surface
/// (and inside) the outward normal speed relative to the obstacle is held at >= kModulationPush
/// / modulation_tau times the depth into the margin (EQUATIONS.md, "Rotational modulation").
inline constexpr double kModulationMargin = 0.1;
inline constexpr double kModulationPush = 200.0;

/// The deterministic sideways direction of the head-on case: unit, normal to v, v turned by +90
/// degrees in the coordinate plane (k, k+1) that holds the largest part of v (the lowest k on a
/// tie); in 2-D (-v_y, v_x) / |v|. Zero for v = 0 or a 1-D v. Allocates nothing.
FieldVector head_on_escape(const Eigen::Ref<const Eigen::VectorXd>& v);

/// The ellipsoid's isopotential K(x) = |A^-1 (x - o)|^2 - 1 of Ginesi et al. (superquadric with
/// exponents 1), A = diag(semi_axes) or r I: 0 on the surface, > 0 outside, -1 at the centre.
/// For the other shapes (EQUATIONS.md, "Volumetric potentials"): a box's superquadric
/// K = sum_i (|q_i| / a_i)^(2 kBoxSuperquadricM) - 1, q = R^T (x - o), a_i = kBoxEnclosure
/// (h_i + r), which encloses the (rounded) box; a capsule's K = rho^2 / r^2 - 1, rho the distance
/// to its axis segment; a plane's K = 2 distance / kPlaneReference.
double volumetric_isopotential(const Obstacle& obstacle,
                               const Eigen::Ref<const Eigen::VectorXd>& x);

/// The box's superquadric exponent is 2 m with m = kBoxSuperquadricM = 4 (Ginesi et al. 2021's
/// generalised superquadric; m = 1 is the ellipsoid), and its semi-axes a_i = kBoxEnclosure
/// (h_i + r), kBoxEnclosure = 3^(1 / (2 m)), so that the isopotential K = 0 passes through the
/// box's corners and holds the whole box (its faces 14.7 % of a half-extent further out).
inline constexpr int kBoxSuperquadricM = 4;
inline constexpr double kBoxEnclosure = 1.1472026904398771;  // 3^(1/8)

/// The reference size (m) of a plane, which has none of its own: the modulation's Gamma =
/// 1 + distance / kPlaneReference and the volumetric K = 2 distance / kPlaneReference.
inline constexpr double kPlaneReference = 0.1;

/// The modulation's reference size R of an obstacle (Gamma = 1 + surface distance / R, margin
/// kModulationMargin R): a sphere's radius (at least min_distance), a box's smallest half-extent
/// plus its radius, a capsule's radius, kPlaneReference for a plane.
double modulation_size(const Obstacle& obstacle);

/// The modulation's Gamma of the obstacle at x: |x - o| / R for a sphere, 1 + surface distance /
/// R for another shape (R = modulation_size), held at >= 1. Precondition as surface_distance.
double modulation_gamma(const Obstacle& obstacle, const Eigen::Ref<const Eigen::VectorXd>& x);

/// Index of the obstacle with the smallest surface_distance to x (-1 when count == 0).
int nearest_obstacle(const Obstacle* obstacles, int count,
                     const Eigen::Ref<const Eigen::VectorXd>& x);

/// Smallest surface_distance over the obstacles; +infinity when count == 0.
double min_surface_distance(const Obstacle* obstacles, int count,
                            const Eigen::Ref<const Eigen::VectorXd>& x);

}  // namespace dmpfield
