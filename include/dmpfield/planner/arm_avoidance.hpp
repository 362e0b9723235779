// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Whole-arm avoidance: every link's capsule against every obstacle, as velocity-damper
/// inequalities on the closest-point distances (Faverjon and Tournassoud 1987) that take priority
/// over the flange task (EQUATIONS.md, "Whole-arm avoidance"). The planner measures once per tick
/// at the measured joints and then corrects its joint-velocity command.
/// Real-time use: every buffer is sized at construction; measure and enforce allocate nothing and
/// never throw.
#pragma once

#include <cmath>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "dmpfield/coupling/obstacle_field.hpp"
#include "dmpfield/coupling/shapes.hpp"
#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/link_capsule.hpp"
#include "dmpfield/kinematics/serial_chain.hpp"

namespace dmpfield {

/// The `planner.arm_avoidance` settings (config/README.md). Distances in m, in the world frame.
struct ArmAvoidanceSettings {
  bool enabled = true;               ///< false: measured and reported, the command not corrected
  double safety_distance = 0.03;     ///< m, d_s: below it the links are pushed away
  double influence_distance = 0.15;  ///< m, d_i > d_s: pairs further apart are ignored
  double gain = 5.0;                 ///< 1/s: approach speed allowed = gain (d - d_s)
  /// 1/s: below d_s, separation speed >= escalation_gain (d_s - d).
  double escalation_gain = 50.0;
  double joint_weight = 0.01;  ///< mu of the metric J^T J + mu I (m^2 per rad^2)

  /// Throws std::invalid_argument naming the member, its value and the expected range unless
  /// safety_distance >= 0, influence_distance > safety_distance, gain > 0, escalation_gain >= gain
  /// and joint_weight > 0 (all finite).
  void validate() const;
};

/// The whole-arm avoidance of one chain: measure() builds the inequalities at the measured pose,
/// enforce() corrects a joint-velocity command to satisfy them. Units: m, m/s, rad/s; world frame.
class ArmAvoidance {
 public:
  /// Largest number of inequalities held as equalities at once.
  static constexpr int kMaxActive = 8;

  /// For chain's capsules and at most max_obstacles obstacles; sizes every buffer (allocates here
  /// only). Throws std::invalid_argument for invalid settings or max_obstacles < 1.
  ArmAvoidance(const SerialChain& chain, const ArmAvoidanceSettings& settings, int max_obstacles);

  /// Distances of every capsule to every obstacle (true radii and shapes, at most max_obstacles
  /// are read) for the chain's pose in data (after forward_kinematics at the measured q), and one
  /// inequality n^T J_p(x) q_dot >= b per moving capsule and obstacle within influence_distance:
  ///   b = n^T v_o - gain (d - d_s)           for d >= d_s
  ///   b = n^T v_o + escalation_gain (d_s - d) for d < d_s
  /// with x the capsule axis's point closest to the obstacle's solid (capsule_shape_contact: a
  /// sphere's centre, a capsule's axis, a box, a plane) and n the solid's unit outward normal
  /// there, toward x. The links no joint moves are measured against spheres only (a box or plane
  /// may be the table or wall the base stands on, as in arm_overlap). obstacles: `count` 3-D
  /// obstacles (world frame, m, m/s; each shape valid, Obstacle::validate); chain the one given
  /// to the constructor. No allocation.
  void measure(const SerialChain& chain, const ChainData& data, const Obstacle* obstacles,
               int count);

  /// Changes q_dot as little as possible in the metric M = J^T J + mu I (J the 6 x N task
  /// Jacobian; M = I without one) so that every inequality holds: a primal active set over at
  /// most kMaxActive of them (the most violated first, dropping those whose multiplier turns
  /// negative). Joints with frozen[i] (N entries) keep their velocity (weight 1e6 in M). Returns
  /// the number of inequalities that were active; 0 leaves q_dot untouched. q_dot: N, rad/s.
  /// Precondition: measure() was called this tick. No allocation.
  int enforce(const Eigen::Matrix<double, 6, Eigen::Dynamic>* J, const std::vector<bool>& frozen,
              Eigen::Ref<Eigen::VectorXd> q_dot);

  /// The smallest capsule-to-obstacle surface distance of the last measure (m, +infinity without
  /// obstacles or capsules).
  double clearance() const { return clearance_; }
  /// The chain frame of the link at clearance(), -1 without obstacles or capsules.
  int closest_frame() const { return closest_frame_; }
  /// The smallest distance of each frame's capsules (m, num_frames entries, +infinity without
  /// capsules), of the last measure.
  const Eigen::VectorXd& frame_clearance() const { return frame_clearance_; }
  /// The number of inequalities the last measure built.
  int num_constraints() const { return rows_; }

  /// Test-only: true makes measure() compute the exact distance of every capsule and obstacle
  /// (no broad phase) and enforce() start its active set empty (no warm start), as before both
  /// existed; the reference the tests compare the fast path with. Default false.
  void set_reference(bool reference) { reference_ = reference; }
  /// The exact capsule-obstacle distances the last measure computed (the broad phase skipped
  /// the others).
  int num_exact() const { return exact_; }

 private:
  // lambda and q_dot_ = q0_ + X lambda for the first `active` of active_ (X's columns set).
  void solve(int active);
  // S = A_W M^-1 A_W^T + reg I and r = b_W - A_W q0 of the active set W, one slot at a time:
  // the entries of slot `slot` (the others are kept), and slot `from` moved to `to` (the first
  // `active` slots are kept).
  void add_to_system(int slot);
  void move_in_system(int from, int to, int active);
  // The fast path of enforce for chains of at most kMaxActive joints, in builds whose Eigen
  // kernels it models (x86-64, SSE2 without AVX or FMA, Eigen 3.4.0; after M_llt_ is computed,
  // with `first` the most violated inequality at q0): the same active set iterations on plain
  // arrays, each kernel the arithmetic of the Eigen 3.4 kernel the reference path calls, in the
  // same order (the commands agree bit for bit, also where S is near singular), and S's Cholesky
  // factor kept from one iteration to the next (a row appended per added inequality, the rows
  // from a dropped one's slot on refactored). Returns the number of active inequalities.
  int enforce_small(int first);
  // The rows of S's Cholesky factor from `from` to active - 1 (L_); ok_rows_ counts the leading
  // rows that factored (the rest: not positive definite, as LLT's NumericalIssue).
  void factor_rows(int from, int active);
  // lambda_small_, then q_dot_ from it, for the first `active` of active_ (solve's numbers).
  void solve_multipliers(int active);
  void velocity_from_multipliers(int active);
  // The most violated inequality at v that is not among the first `active`, -1 when none is
  // (most_violated's numbers: b - A v as Eigen's column-major matrix-vector product).
  int most_violated_small(const double* v, int active);

  // measure's fast path for capsule i (segment a-b in W): the contacts of the pairs the broad
  // phase kept (candidates_), then the clearances and rows in the reference's order.
  void measure_candidates(const SerialChain& chain, int i, const Eigen::Vector3d& a,
                          const Eigen::Vector3d& b, const Obstacle* obstacles, int candidate_count);
  // A pair's distance d for frame `frame`: the frame's clearance, the arm's and its closest frame
  // (the smallest, strictly smaller replacing).
  void keep_clearance(int frame, double d);
  // Row rows_ (its n^T J_p already in A_) of a pair at distance d whose obstacle comes closer at
  // `approach` (m/s): its bound in b_, its pair's key, and rows_ moved on.
  void close_row(double d, double approach, int key);
  // The row n^T J_p(p) of the first `joints` joints (0 for the others), written with stride.
  void joint_row(const double* p, const double* n, int joints, double* out,
                 Eigen::Index stride) const;

  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxActive, kMaxActive>;
  using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxActive, 1>;

  // The broad phase: one bounding sphere per capsule, centre in the capsule's frame, radius
  // |b - a| / 2 + capsule radius; no point of the capsule is further from the centre.
  struct Bound {
    Eigen::Vector3d centre;
    double radius;
  };
  // Per obstacle of the last measure: its solid (for shapes other than a sphere) and the radius
  // about its centre that holds the whole solid (a sphere's radius, a box's |h| + rounding, a
  // capsule's half length + radius; a plane has none and is bounded by its signed distance).
  std::vector<Shape> shapes_;
  std::vector<double> solid_radius_;

  ArmAvoidanceSettings settings_;
  bool reference_ = false;
  bool avx_ = false;  // most_violated_small's AVX kernel (no FMA: the same bits as SSE2)
  int exact_ = 0;
  std::vector<Bound> bounds_;  // per capsule of the chain
  int n_;
  int max_obstacles_;
  int first_moving_frame_;
  double clearance_ = INFINITY;
  int closest_frame_ = -1;
  Eigen::VectorXd frame_clearance_;
  int rows_ = 0;
  Eigen::MatrixXd A_;  // rows: n^T J_p (capsules x max_obstacles, N)
  Eigen::VectorXd b_;
  Eigen::MatrixXd M_;  // N x N metric
  Eigen::LLT<Eigen::MatrixXd> M_llt_;
  Eigen::MatrixXd X_;  // N x kMaxActive: M^-1 A_active^T
  Small S_;
  Eigen::LLT<Small> S_llt_;
  Eigen::Matrix<double, kMaxActive, kMaxActive> S_full_;
  Eigen::Matrix<double, kMaxActive, 1> r_full_;
  SmallVector lambda_;
  // enforce_small's: S's Cholesky factor (lower triangle), the multipliers, A v per row.
  Eigen::Matrix<double, kMaxActive, kMaxActive> L_;
  int ok_rows_ = 0;
  double lambda_small_[kMaxActive] = {};
  // L^-1 r of the first ok_rows_ slots (lower_solve's numbers), and whether each entry was
  // nonzero before its division (lower_solve's test).
  double forward_[kMaxActive] = {};
  bool forward_nonzero_[kMaxActive] = {};
  // Per row of the last measure its pair's key (capsule i * max_obstacles + obstacle k), and the
  // row of each key (-1: none); the keys the last enforce added, and this enforce's early
  // columns M^-1 a^T of their rows (early_of_row_: the column of a row, -1 when none).
  static constexpr int kMaxAdded = 4 * kMaxActive;
  std::vector<int> row_key_;
  std::vector<int> row_of_key_;
  int added_keys_[kMaxAdded] = {};
  int added_ = 0;
  std::vector<int> early_of_row_;
  int early_rows_[kMaxAdded] = {};
  Eigen::MatrixXd early_X_;
  int active_[kMaxActive] = {};
  Eigen::VectorXd q0_;
  Eigen::VectorXd q_dot_;
  // The first kJointLanes joints' origins (x, y, z) and axes (x, y, z) in W, one array each.
  static constexpr int kJointLanes = 8;
  alignas(16) double joint_soa_[6][kJointLanes] = {};
  std::vector<int> candidates_;                 // measure: the broad phase's pairs of a capsule
  std::vector<CapsuleSphereContact> contacts_;  // and their contacts
  Eigen::Matrix3Xd axes_;                       // joint axes in W, after measure
  Eigen::Matrix3Xd origins_;                    // joint origins in W
  Eigen::VectorXd violation_;                   // b - A q_dot of every inequality
};

}  // namespace dmpfield
