// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/planner/arm_avoidance.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#if defined(__x86_64__) && defined(__SSE2__)
#include <immintrin.h>
#define DMPFIELD_ARM_AVOIDANCE_X86 1
#endif

#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/kinematics/link_capsule.hpp"

namespace dmpfield {
namespace {

// enforce_small's kernels model Eigen 3.4.0's on x86-64 with SSE2 packets and no FMA (the
// project's flags). Built otherwise (-march with AVX or FMA, another Eigen, no vectorisation,
// another architecture) Eigen's arithmetic differs, and enforce keeps Eigen's calls throughout.
#if defined(__x86_64__) && defined(__SSE2__) && !defined(__AVX__) && !defined(__FMA__) &&     \
    !defined(EIGEN_DONT_VECTORIZE) && EIGEN_WORLD_VERSION == 3 && EIGEN_MAJOR_VERSION == 4 && \
    EIGEN_MINOR_VERSION == 0
constexpr bool kEigenKernelsModelled = true;
#else
constexpr bool kEigenKernelsModelled = false;
#endif

constexpr double kFrozenWeight = 1e6;
constexpr double kViolationTolerance = 1e-9;  // m/s
constexpr double kRegularization = 1e-9;      // added to A M^-1 A^T, (m/s)^2 scale

// The kernels of enforce_small: the arithmetic of the Eigen 3.4 kernels the reference path calls
// (SSE2 packets of two doubles, no fused multiply-add: this build's flags), operation for operation
// and in the same order, so that the results agree bit for bit; for at most 8 unknowns (Eigen's
// triangular panel width: no matrix-vector product inside the solves). Matrices column-major.
//
// The sum of a[i] b[i], i < k (k >= 1), as Eigen's vectorised sum of a contiguous product: two
// packet accumulators of two lanes each, then the lanes, then the odd tail.
inline double packet_sum_of_products(const double* a, const double* b, int k) {
  if (k < 2) return a[0] * b[0];
  const int aligned2 = (k / 4) * 4;
  const int aligned = (k / 2) * 2;
  double p0 = a[0] * b[0], p1 = a[1] * b[1];
  if (aligned > 2) {
    double q0 = a[2] * b[2], q1 = a[3] * b[3];
    for (int i = 4; i < aligned2; i += 4) {
      p0 = p0 + a[i] * b[i];
      p1 = p1 + a[i + 1] * b[i + 1];
      q0 = q0 + a[i + 2] * b[i + 2];
      q1 = q1 + a[i + 3] * b[i + 3];
    }
    p0 = p0 + q0;
    p1 = p1 + q1;
    if (aligned > aligned2) {
      p0 = p0 + a[aligned2] * b[aligned2];
      p1 = p1 + a[aligned2 + 1] * b[aligned2 + 1];
    }
  }
  double sum = p0 + p1;
  for (int i = aligned; i < k; ++i) sum = sum + a[i] * b[i];
  return sum;
}
// L x = b in place (LLT::matrixL().solveInPlace: the column-major lower triangular kernel).
inline void lower_solve(const double* L, Eigen::Index stride, double* x, int n) {
  for (int i = 0; i < n; ++i) {
    if (x[i] != 0.0) {
      x[i] /= L[i + i * stride];
      const double xi = x[i];
      for (int j = i + 1; j < n; ++j) x[j] -= xi * L[j + i * stride];
    }
  }
}
// L^T x = y in place (LLT::matrixU().solveInPlace: the row-major upper kernel on L's storage).
inline void upper_solve(const double* L, Eigen::Index stride, double* x, int n) {
  for (int k = 0; k < n; ++k) {
    const int i = n - k - 1;
    if (k > 0) x[i] -= packet_sum_of_products(L + (i + 1) + i * stride, x + i + 1, k);
    if (x[i] != 0.0) x[i] /= L[i + i * stride];
  }
}
// lower_solve and upper_solve of `count` right-hand sides (columns of x, n apart) side by side:
// each column's arithmetic exactly as alone, the columns' chains interleaved.
inline void lower_solve_many(const double* L, Eigen::Index stride, double* x, int n, int count) {
  for (int i = 0; i < n; ++i) {
    const double diagonal = L[i + i * stride];
    for (int c = 0; c < count; ++c) {
      double* column = x + c * n;
      if (column[i] != 0.0) {
        column[i] /= diagonal;
        const double xi = column[i];
        for (int j = i + 1; j < n; ++j) column[j] -= xi * L[j + i * stride];
      }
    }
  }
}
inline void upper_solve_many(const double* L, Eigen::Index stride, double* x, int n, int count) {
  for (int k = 0; k < n; ++k) {
    const int i = n - k - 1;
    for (int c = 0; c < count; ++c) {
      double* column = x + c * n;
      if (k > 0) column[i] -= packet_sum_of_products(L + (i + 1) + i * stride, column + i + 1, k);
      if (column[i] != 0.0) column[i] /= L[i + i * stride];
    }
  }
}
// Row k of S's Cholesky factor L (lower triangle of S read), as Eigen's unblocked LLT computes
// its entries column by column: L(k, j) = (S(k, j) - sum_m<j L(k, m) L(j, m)) / L(j, j), the sum
// from 0 (the matrix-vector product), and L(k, k) = sqrt(S(k, k) - sum_m<k L(k, m)^2). Rows
// before k final. false when S is not positive definite there (LLT's NumericalIssue).
inline bool factor_row(const double* S, Eigen::Index s_stride, double* L, Eigen::Index stride,
                       int k) {
  for (int j = 0; j < k; ++j) {
    double v = S[k + j * s_stride];
    if (j > 0) {
      double c = 0.0;
      for (int m = 0; m < j; ++m) c = c + L[k + m * stride] * L[j + m * stride];
      v = v + c * -1.0;
    }
    L[k + j * stride] = v / L[j + j * stride];
  }
  double x = S[k + k * s_stride];
  if (k > 0) {
    double sq = L[k] * L[k];
    for (int m = 1; m < k; ++m) sq = sq + L[k + m * stride] * L[k + m * stride];
    x -= sq;
  }
  if (x <= 0.0) return false;
  L[k + k * stride] = std::sqrt(x);
  return true;
}

// violation = b - A v for rows 0..rows-1 as Eigen's column-major matrix-vector product computes
// it: per row 0 + A(r, 0) v_0 + A(r, 1) v_1 + ..., then b - that. Blocks of rows side by side in
// vector registers (each lane one row, its sum in the same order: the same bits as the scalar
// loop, and no chain of additions waits on the one before); SSE2, or AVX (no FMA) where the CPU
// has it.
inline void violations_scalar(const double* A, Eigen::Index stride, const double* b,
                              const double* v, int n, int from, int rows, double* violation) {
  for (int r = from; r < rows; ++r) {
    double c = 0.0;
    for (int j = 0; j < n; ++j) c = c + A[j * stride + r] * v[j];
    violation[r] = b[r] - c;
  }
}
#if defined(DMPFIELD_ARM_AVOIDANCE_X86)
void violations_sse2(const double* A, Eigen::Index stride, const double* b, const double* v, int n,
                     int rows, double* violation) {
  int r = 0;
  for (; r + 8 <= rows; r += 8) {
    __m128d c0 = _mm_setzero_pd(), c1 = c0, c2 = c0, c3 = c0;
    for (int j = 0; j < n; ++j) {
      const double* column = A + j * stride + r;
      const __m128d w = _mm_set1_pd(v[j]);
      c0 = _mm_add_pd(c0, _mm_mul_pd(_mm_loadu_pd(column), w));
      c1 = _mm_add_pd(c1, _mm_mul_pd(_mm_loadu_pd(column + 2), w));
      c2 = _mm_add_pd(c2, _mm_mul_pd(_mm_loadu_pd(column + 4), w));
      c3 = _mm_add_pd(c3, _mm_mul_pd(_mm_loadu_pd(column + 6), w));
    }
    _mm_storeu_pd(violation + r, _mm_sub_pd(_mm_loadu_pd(b + r), c0));
    _mm_storeu_pd(violation + r + 2, _mm_sub_pd(_mm_loadu_pd(b + r + 2), c1));
    _mm_storeu_pd(violation + r + 4, _mm_sub_pd(_mm_loadu_pd(b + r + 4), c2));
    _mm_storeu_pd(violation + r + 6, _mm_sub_pd(_mm_loadu_pd(b + r + 6), c3));
  }
  violations_scalar(A, stride, b, v, n, r, rows, violation);
}
__attribute__((target("avx"))) void violations_avx(const double* A, Eigen::Index stride,
                                                   const double* b, const double* v, int n,
                                                   int rows, double* violation) {
  int r = 0;
  for (; r + 16 <= rows; r += 16) {
    __m256d c0 = _mm256_setzero_pd(), c1 = c0, c2 = c0, c3 = c0;
    for (int j = 0; j < n; ++j) {
      const double* column = A + j * stride + r;
      const __m256d w = _mm256_set1_pd(v[j]);
      c0 = _mm256_add_pd(c0, _mm256_mul_pd(_mm256_loadu_pd(column), w));
      c1 = _mm256_add_pd(c1, _mm256_mul_pd(_mm256_loadu_pd(column + 4), w));
      c2 = _mm256_add_pd(c2, _mm256_mul_pd(_mm256_loadu_pd(column + 8), w));
      c3 = _mm256_add_pd(c3, _mm256_mul_pd(_mm256_loadu_pd(column + 12), w));
    }
    _mm256_storeu_pd(violation + r, _mm256_sub_pd(_mm256_loadu_pd(b + r), c0));
    _mm256_storeu_pd(violation + r + 4, _mm256_sub_pd(_mm256_loadu_pd(b + r + 4), c1));
    _mm256_storeu_pd(violation + r + 8, _mm256_sub_pd(_mm256_loadu_pd(b + r + 8), c2));
    _mm256_storeu_pd(violation + r + 12, _mm256_sub_pd(_mm256_loadu_pd(b + r + 12), c3));
  }
  for (; r + 4 <= rows; r += 4) {
    __m256d c = _mm256_setzero_pd();
    for (int j = 0; j < n; ++j) {
      c = _mm256_add_pd(c,
                        _mm256_mul_pd(_mm256_loadu_pd(A + j * stride + r), _mm256_set1_pd(v[j])));
    }
    _mm256_storeu_pd(violation + r, _mm256_sub_pd(_mm256_loadu_pd(b + r), c));
  }
  violations_scalar(A, stride, b, v, n, r, rows, violation);
}
#else
void violations_sse2(const double* A, Eigen::Index stride, const double* b, const double* v, int n,
                     int rows, double* violation) {
  violations_scalar(A, stride, b, v, n, 0, rows, violation);
}
void violations_avx(const double* A, Eigen::Index stride, const double* b, const double* v, int n,
                    int rows, double* violation) {
  violations_scalar(A, stride, b, v, n, 0, rows, violation);
}
#endif

void check(bool ok, const char* member, double value, const char* expected) {
  if (ok && std::isfinite(value)) return;
  std::ostringstream message;
  message << "arm_avoidance." << member << " = " << value << "; expected " << expected;
  throw std::invalid_argument(message.str());
}

}  // namespace

void ArmAvoidanceSettings::validate() const {
  check(safety_distance >= 0.0, "safety_distance", safety_distance, ">= 0 (m)");
  check(influence_distance > safety_distance, "influence_distance", influence_distance,
        "> safety_distance (m)");
  check(gain > 0.0, "gain", gain, "> 0 (1/s)");
  check(escalation_gain >= gain, "escalation_gain", escalation_gain, ">= gain (1/s)");
  check(joint_weight > 0.0, "joint_weight", joint_weight, "> 0");
}

ArmAvoidance::ArmAvoidance(const SerialChain& chain, const ArmAvoidanceSettings& settings,
                           int max_obstacles)
    : settings_(settings),
      n_(chain.num_joints()),
      max_obstacles_(max_obstacles),
      first_moving_frame_(chain.joint_frame(0)),
      frame_clearance_(Eigen::VectorXd::Constant(chain.num_frames(), INFINITY)),
      M_(n_, n_),
      M_llt_(n_),
      X_(n_, kMaxActive),
      q0_(n_),
      q_dot_(n_),
      axes_(3, n_),
      origins_(3, n_) {
  settings_.validate();
  if (max_obstacles < 1) {
    throw std::invalid_argument("ArmAvoidance: max_obstacles = " + std::to_string(max_obstacles) +
                                "; expected >= 1");
  }
  const int capsules = static_cast<int>(chain.capsules().size());
  for (const LinkCapsule& capsule : chain.capsules()) {
    bounds_.push_back(
        {0.5 * (capsule.a + capsule.b), 0.5 * (capsule.b - capsule.a).norm() + capsule.radius});
  }
  shapes_.resize(max_obstacles);
  solid_radius_.resize(max_obstacles);
  // + 8: a column stride off the multiples of 4 KiB (a row's stores would alias).
  A_ = Eigen::MatrixXd::Zero(std::max(1, capsules * max_obstacles) + 8, n_);
  b_ = Eigen::VectorXd::Zero(A_.rows());
  violation_ = Eigen::VectorXd::Zero(A_.rows());
  row_key_.assign(A_.rows(), -1);
  row_of_key_.assign(std::max(1, capsules * max_obstacles), -1);
  early_of_row_.assign(A_.rows(), -1);
  early_X_ = Eigen::MatrixXd::Zero(n_, kMaxAdded);
  candidates_.assign(max_obstacles, 0);
  contacts_.resize(max_obstacles);
#if defined(DMPFIELD_ARM_AVOIDANCE_X86)
  avx_ = __builtin_cpu_supports("avx");
#endif
}

void ArmAvoidance::measure(const SerialChain& chain, const ChainData& data,
                           const Obstacle* obstacles, int count) {
  count = std::min(count, max_obstacles_);
  for (int r = 0; r < rows_; ++r) row_of_key_[row_key_[r]] = -1;
  rows_ = 0;
  clearance_ = INFINITY;
  closest_frame_ = -1;
  frame_clearance_.setConstant(INFINITY);
  for (int j = 0; j < n_; ++j) {
    const Eigen::Isometry3d& X_WJ = frame_pose(data, chain.joint_frame(j));
    axes_.col(j) = X_WJ.linear() * chain.joint_axis(j);
    origins_.col(j) = X_WJ.translation();
    if (j < kJointLanes) {
      for (int e = 0; e < 3; ++e) {
        joint_soa_[e][j] = origins_(e, j);
        joint_soa_[3 + e][j] = axes_(e, j);
      }
    }
  }
  exact_ = 0;
  // Each obstacle's solid and bounding radius, once per measure (not once per capsule).
  for (int k = 0; k < count; ++k) {
    const Obstacle& obstacle = obstacles[k];
    switch (obstacle.shape) {
      case ShapeKind::kSphere:
        solid_radius_[k] = obstacle.radius;
        continue;  // the sphere's own path below: capsule_sphere_contact, as before shapes
      case ShapeKind::kBox:
        solid_radius_[k] = obstacle.half_extents.norm() + obstacle.radius;
        break;
      case ShapeKind::kCapsule:
        solid_radius_[k] = obstacle.half_length + obstacle.radius;
        break;
      case ShapeKind::kPlane:
        solid_radius_[k] = INFINITY;  // not used: the plane's bound is its signed distance
        break;
    }
    shapes_[k] = obstacle_shape(obstacle);
  }
  const int capsules = static_cast<int>(chain.capsules().size());
  for (int i = 0; i < capsules; ++i) {
    const LinkCapsule& capsule = chain.capsules()[i];
    const Eigen::Isometry3d& X_WL = frame_pose(data, capsule.frame);
    const Eigen::Vector3d a = X_WL * capsule.a;
    const Eigen::Vector3d b = X_WL * capsule.b;
    const Eigen::Vector3d centre = X_WL * bounds_[i].centre;
    const bool moving = capsule.frame >= first_moving_frame_;
    // The exact distance d matters only below the influence distance (an inequality, moving
    // links only) or below the frame's clearance so far (clearance() and frame_clearance() keep
    // the smallest d, strictly smaller replacing). With `centre` and `bound` the link's bounding
    // sphere: d >= |c - centre| - bound - R (the triangle inequality; R the solid's bounding
    // radius about its centre c; also for a negative d: the depth inside a convex solid is at
    // most R - |x - c|), and for a plane (point c, normal n, offset r) d >= n . (centre - c) - r
    // - bound. A pair whose lower bound reaches both is skipped: same rows in the same order,
    // same clearances. kBroadMargin (m) covers the rounding of the bound.
    constexpr double kBroadMargin = 1e-9;
    // The fast path computes the kept pairs' distances after this loop (measure_candidates), so
    // the frame's clearance so far is not known here: `running` stands for it, the smallest upper
    // bound of the kept pairs' distances (plus the margin) and the frame's clearance before this
    // capsule. The point `centre` is on the segment, so d <= the signed distance of `centre` to the
    // solid - capsule radius <= |c - centre| - r - capsule radius for a sphere, box or capsule
    // (c inside the solid's core, r its rounding), n . (centre - c) - r - capsule radius for a
    // plane. A pair skipped against `running` has d above the frame's smallest distance (and
    // above the influence distance when moving): the same rows in the same order, the same
    // clearances, as the loop that knows the clearance so far; a few more exact distances.
    double running = frame_clearance_[capsule.frame];
    int candidate_count = 0;
    for (int k = 0; k < count; ++k) {
      const Obstacle& obstacle = obstacles[k];
      const bool sphere = obstacle.shape == ShapeKind::kSphere;
      if (!sphere && !moving) continue;  // the base on its table (arm_overlap's rule)
      const Eigen::Vector3d c = obstacle.position.head<3>();
      if (!reference_) {
        const double needed = moving ? std::max(settings_.influence_distance, running) : running;
        if (obstacle.shape == ShapeKind::kPlane) {
          const Shape& plane = shapes_[k];
          const double lower =
              plane.normal.dot(centre - plane.centre) - plane.radius - bounds_[i].radius;
          if (lower - kBroadMargin >= needed) continue;
        } else {
          const double reach = needed + bounds_[i].radius + solid_radius_[k] + kBroadMargin;
          if (!(reach > 0.0) || (c - centre).squaredNorm() >= reach * reach) continue;
          // A box or capsule (a board's or a long capsule's bounding sphere is loose): at the
          // link's bounding centre, for a box max_i (|q_i| - h_i) - r (q the centre in the box's
          // frame: its slabs' signed distances), for a capsule the distance to its axis less r;
          // both are 1-Lipschitz lower bounds of the signed distance, so d >= that - bound.
          if (obstacle.shape == ShapeKind::kBox) {
            const Shape& box = shapes_[k];
            const Eigen::Vector3d q = box.rotation.transpose() * (centre - box.centre);
            const double slab = (q.cwiseAbs() - box.half_extents).maxCoeff() - box.radius;
            if (slab - bounds_[i].radius - kBroadMargin >= needed) continue;
          } else if (obstacle.shape == ShapeKind::kCapsule) {
            const Shape& solid = shapes_[k];
            const Eigen::Vector3d half = solid.half_length * solid.rotation.col(2);
            const double core =
                (closest_point_on_segment(solid.centre - half, solid.centre + half, centre) -
                 centre)
                    .norm();
            if (core - solid.radius - bounds_[i].radius - kBroadMargin >= needed) continue;
          }
        }
      }
      if (!reference_) {
        candidates_[candidate_count++] = k;  // its distance and row below, with the others'
        // A moving link compares with max(d_i, running): once running is below d_i it no longer
        // matters, and its square roots (one chain with the decisions) are skipped.
        if (moving && !(running > settings_.influence_distance)) continue;
        const double upper =
            obstacle.shape == ShapeKind::kPlane
                ? shapes_[k].normal.dot(centre - shapes_[k].centre) - shapes_[k].radius
                : (c - centre).norm() - (sphere ? obstacle.radius : shapes_[k].radius);
        running = std::min(running, upper - capsule.radius + kBroadMargin);
        continue;
      }
      ++exact_;
      // A sphere: capsule_sphere_contact as before shapes (capsule_shape_contact's numbers).
      const CapsuleSphereContact contact =
          sphere ? capsule_sphere_contact(a, b, capsule.radius, c, obstacle.radius)
                 : capsule_shape_contact(a, b, capsule.radius, shapes_[k]);
      const double d = contact.distance;
      keep_clearance(capsule.frame, d);
      if (d >= settings_.influence_distance || !moving) continue;
      // n^T J_p(x): column j = n . (a_j x (x - o_j)) = a_j . ((x - o_j) x n).
      auto row = A_.row(rows_);
      row.setZero();
      for (int j = 0; j < n_ && chain.joint_frame(j) <= capsule.frame; ++j) {
        row[j] = axes_.col(j).dot((contact.point - origins_.col(j)).cross(contact.normal));
      }
      close_row(d, contact.normal.dot(obstacle.velocity.head<3>()), i * max_obstacles_ + k);
    }
    if (candidate_count > 0) measure_candidates(chain, i, a, b, obstacles, candidate_count);
  }
}

void ArmAvoidance::measure_candidates(const SerialChain& chain, int i, const Eigen::Vector3d& a,
                                      const Eigen::Vector3d& b, const Obstacle* obstacles,
                                      int candidate_count) {
  // The pairs of capsule i that the broad phase kept, in the reference's order: their contacts
  // first (independent chains of divisions and square roots, side by side), then the clearances
  // and the rows as the reference path makes them, the same arithmetic on each value.
  const LinkCapsule& capsule = chain.capsules()[i];
  const bool moving = capsule.frame >= first_moving_frame_;
  exact_ += candidate_count;
  for (int c = 0; c < candidate_count; ++c) {
    const Obstacle& obstacle = obstacles[candidates_[c]];
    contacts_[c] = obstacle.shape == ShapeKind::kSphere
                       ? capsule_sphere_contact(a, b, capsule.radius, obstacle.position.head<3>(),
                                                obstacle.radius)
                       : capsule_shape_contact(a, b, capsule.radius, shapes_[candidates_[c]]);
  }
  // Joints that move the capsule: the leading ones whose frame is at most the capsule's.
  int joints = 0;
  while (joints < n_ && chain.joint_frame(joints) <= capsule.frame) ++joints;
  const Eigen::Index stride = A_.rows();
  for (int c = 0; c < candidate_count; ++c) {
    const int k = candidates_[c];
    const CapsuleSphereContact& contact = contacts_[c];
    const double d = contact.distance;
    keep_clearance(capsule.frame, d);
    if (d >= settings_.influence_distance || !moving) continue;
    // n^T J_p(x): column j = a_j . ((x - o_j) x n), Eigen's cross and dot on scalars, the joints
    // side by side (joint_row: each lane one joint, the same operations in the same order).
    joint_row(contact.point.data(), contact.normal.data(), joints, A_.data() + rows_, stride);
    close_row(d, contact.normal.dot(obstacles[k].velocity.head<3>()), i * max_obstacles_ + k);
  }
}

void ArmAvoidance::keep_clearance(int frame, double d) {
  if (d < frame_clearance_[frame]) frame_clearance_[frame] = d;
  if (d < clearance_) {
    clearance_ = d;
    closest_frame_ = frame;
  }
}

void ArmAvoidance::close_row(double d, double approach, int key) {
  const double d_s = settings_.safety_distance;
  b_[rows_] =
      approach + (d >= d_s ? -settings_.gain * (d - d_s) : settings_.escalation_gain * (d_s - d));
  row_key_[rows_] = key;
  row_of_key_[key] = rows_;
  ++rows_;
}

void ArmAvoidance::joint_row(const double* p, const double* n, int joints, double* out,
                             Eigen::Index stride) const {
#if defined(DMPFIELD_ARM_AVOIDANCE_X86)
  if (n_ <= kJointLanes) {
    alignas(16) double row[kJointLanes];
    const __m128d px = _mm_set1_pd(p[0]), py = _mm_set1_pd(p[1]), pz = _mm_set1_pd(p[2]);
    const __m128d nx = _mm_set1_pd(n[0]), ny = _mm_set1_pd(n[1]), nz = _mm_set1_pd(n[2]);
    for (int j = 0; j < joints; j += 2) {
      const __m128d rx = _mm_sub_pd(px, _mm_load_pd(joint_soa_[0] + j));
      const __m128d ry = _mm_sub_pd(py, _mm_load_pd(joint_soa_[1] + j));
      const __m128d rz = _mm_sub_pd(pz, _mm_load_pd(joint_soa_[2] + j));
      const __m128d cx = _mm_sub_pd(_mm_mul_pd(ry, nz), _mm_mul_pd(rz, ny));
      const __m128d cy = _mm_sub_pd(_mm_mul_pd(rz, nx), _mm_mul_pd(rx, nz));
      const __m128d cz = _mm_sub_pd(_mm_mul_pd(rx, ny), _mm_mul_pd(ry, nx));
      const __m128d dot = _mm_add_pd(_mm_add_pd(_mm_mul_pd(_mm_load_pd(joint_soa_[3] + j), cx),
                                                _mm_mul_pd(_mm_load_pd(joint_soa_[4] + j), cy)),
                                     _mm_mul_pd(_mm_load_pd(joint_soa_[5] + j), cz));
      _mm_store_pd(row + j, dot);
    }
    int j = 0;
    for (; j < joints; ++j) out[j * stride] = row[j];
    for (; j < n_; ++j) out[j * stride] = 0.0;
    return;
  }
#endif
  const double px = p[0], py = p[1], pz = p[2];
  const double nx = n[0], ny = n[1], nz = n[2];
  int j = 0;
  for (; j < joints; ++j) {
    const double* o = origins_.data() + 3 * j;
    const double* axis = axes_.data() + 3 * j;
    const double rx = px - o[0], ry = py - o[1], rz = pz - o[2];
    const double cx = ry * nz - rz * ny, cy = rz * nx - rx * nz, cz = rx * ny - ry * nx;
    out[j * stride] = axis[0] * cx + axis[1] * cy + axis[2] * cz;
  }
  for (; j < n_; ++j) out[j * stride] = 0.0;
}

void ArmAvoidance::add_to_system(int slot) {
  // a . x as Eigen's dot of a row (strided: no packets) and a column: a_0 x_0 + a_1 x_1 + ...
  const Eigen::Index stride = A_.rows();
  const auto dot = [this, stride](int row, const double* x) {
    if (n_ == 0) return 0.0;
    const double* a = A_.data() + row;
    double sum = a[0] * x[0];
    for (int j = 1; j < n_; ++j) sum = sum + a[j * stride] * x[j];
    return sum;
  };
  const int row = active_[slot];
  const double* x_slot = X_.col(slot).data();
  for (int i = 0; i < slot; ++i) {
    S_full_(i, slot) = dot(active_[i], x_slot);
    S_full_(slot, i) = dot(row, X_.col(i).data());
  }
  S_full_(slot, slot) = dot(row, x_slot);
  S_full_(slot, slot) += kRegularization;
  r_full_[slot] = b_[row] - dot(row, q0_.data());
}

void ArmAvoidance::move_in_system(int from, int to, int active) {
  if (from == to) return;
  for (int k = 0; k < active; ++k) {
    if (k == to) continue;
    S_full_(to, k) = S_full_(from, k);
    S_full_(k, to) = S_full_(k, from);
  }
  S_full_(to, to) = S_full_(from, from);
  r_full_[to] = r_full_[from];
}

void ArmAvoidance::solve(int active) {
  S_.resize(active, active);
  lambda_.resize(active);
  if (reference_) {
    for (int i = 0; i < active; ++i) {
      lambda_[i] = b_[active_[i]] - A_.row(active_[i]).dot(q0_);
      for (int k = 0; k < active; ++k) S_(i, k) = A_.row(active_[i]).dot(X_.col(k));
      S_(i, i) += kRegularization;
    }
  } else {
    // The same entries, kept from the iterations before (add_to_system, move_in_system).
    S_ = S_full_.topLeftCorner(active, active);
    lambda_ = r_full_.head(active);
  }
  S_llt_.compute(S_);
  if (S_llt_.info() != Eigen::Success) {
    lambda_.setZero();
  } else {
    S_llt_.solveInPlace(lambda_);
  }
  q_dot_ = q0_;
  q_dot_.noalias() += X_.leftCols(active) * lambda_;
}

int ArmAvoidance::enforce(const Eigen::Matrix<double, 6, Eigen::Dynamic>* J,
                          const std::vector<bool>& frozen, Eigen::Ref<Eigen::VectorXd> q_dot) {
  // The most violated inequality at v that is not active, -1 when none is.
  const auto most_violated = [this](const Eigen::VectorXd& v, int active) {
    violation_.head(rows_) = b_.head(rows_);
    violation_.head(rows_).noalias() -= A_.topRows(rows_) * v;
    for (int i = 0; i < active; ++i) violation_[active_[i]] = 0.0;
    int worst = -1;
    double worst_violation = kViolationTolerance;
    for (int r = 0; r < rows_; ++r) {
      if (violation_[r] > worst_violation) {
        worst_violation = violation_[r];
        worst = r;
      }
    }
    return worst;
  };
  q0_ = q_dot;
  if (rows_ == 0) return 0;
  const bool small = kEigenKernelsModelled && !reference_ && n_ <= kMaxActive;
  const int first = small ? most_violated_small(q0_.data(), 0) : most_violated(q0_, 0);
  if (first < 0) return 0;
  if (J != nullptr) {
    M_.noalias() = J->transpose() * *J;
    M_.diagonal().array() += settings_.joint_weight;
  } else {
    M_.setIdentity();
  }
  for (int i = 0; i < n_; ++i) {
    if (frozen[i]) M_(i, i) += kFrozenWeight;
  }
  M_llt_.compute(M_);
  if (M_llt_.info() != Eigen::Success) return 0;
  if (small) {
    const int active = enforce_small(first);
    if (active == 0) return 0;
    q_dot = q_dot_;
    return active;
  }
  const int capacity = std::min(kMaxActive, n_);
  int active = 0;
  int dropped = 0;
  q_dot_ = q0_;
  for (int iteration = 0; iteration < 4 * kMaxActive; ++iteration) {
    // The first iteration is at q0 with none active: `first` (the reference recomputes it).
    const int worst = iteration == 0 && !reference_ ? first : most_violated(q_dot_, active);
    if (worst < 0 || active == capacity) break;
    // X's columns follow active_: M^-1 a^T of each active inequality.
    active_[active] = worst;
    X_.col(active) = A_.row(worst).transpose();
    auto column = X_.col(active);
    M_llt_.solveInPlace(column);
    if (!reference_) add_to_system(active);
    solve(++active);
    // An inequality whose multiplier turned negative pulls the solution toward its bound: drop it.
    int most_negative = -1;
    for (int i = 0; i < active; ++i) {
      if (lambda_[i] < 0.0 && (most_negative < 0 || lambda_[i] < lambda_[most_negative])) {
        most_negative = i;
      }
    }
    if (most_negative >= 0 && dropped < kMaxActive) {
      --active;
      active_[most_negative] = active_[active];
      X_.col(most_negative) = X_.col(active);
      if (!reference_) move_in_system(active, most_negative, active);
      ++dropped;
      if (active > 0) {
        solve(active);
      } else {
        q_dot_ = q0_;
      }
    }
  }
  if (active == 0) return 0;
  q_dot = q_dot_;
  return active;
}

int ArmAvoidance::most_violated_small(const double* v, int active) {
  const Eigen::Index stride = A_.rows();
  double* __restrict violation = violation_.data();
  const double* __restrict A = A_.data();
  const double* __restrict b = b_.data();
  const int rows = rows_;
  if (avx_) {
    violations_avx(A, stride, b, v, n_, rows, violation);
  } else {
    violations_sse2(A, stride, b, v, n_, rows, violation);
  }
  for (int i = 0; i < active; ++i) violation[active_[i]] = 0.0;
  // The first row of the largest violation above the tolerance: four interleaved scans (each the
  // first of its rows' largest), then the largest of them, the first row among equals.
  constexpr int kLanes = 4;
  double best[kLanes];
  int where[kLanes];
  for (int l = 0; l < kLanes; ++l) {
    best[l] = kViolationTolerance;
    where[l] = -1;
  }
  int r = 0;
  for (; r + kLanes <= rows; r += kLanes) {
    for (int l = 0; l < kLanes; ++l) {
      const double x = violation[r + l];
      const bool larger = x > best[l];
      best[l] = larger ? x : best[l];
      where[l] = larger ? r + l : where[l];
    }
  }
  for (int l = 0; r < rows; ++r, ++l) {
    const double x = violation[r];
    const bool larger = x > best[l];
    best[l] = larger ? x : best[l];
    where[l] = larger ? r : where[l];
  }
  int worst = -1;
  double worst_violation = kViolationTolerance;
  for (int l = 0; l < kLanes; ++l) {
    if (where[l] < 0) continue;
    if (best[l] > worst_violation || (best[l] == worst_violation && where[l] < worst)) {
      worst_violation = best[l];
      worst = where[l];
    }
  }
  return worst;
}

void ArmAvoidance::factor_rows(int from, int active) {
  ok_rows_ = std::min(ok_rows_, from);
  for (int k = from; k < active; ++k) {
    // Eigen's LLT stops at the first column that fails: the rows after it are never used.
    if (ok_rows_ < k || !factor_row(S_full_.data(), kMaxActive, L_.data(), kMaxActive, k)) return;
    ok_rows_ = k + 1;
    // Entry k of L^-1 r, as lower_solve computes it: r_k less y_i L(k, i) for each earlier i
    // whose entry was nonzero before its division (lower_solve skips the others), in order, then
    // divided by L(k, k) unless zero. It depends only on rows 0..k of L and r: kept from one
    // iteration to the next with them (an appended row adds one entry).
    double x = r_full_[k];
    for (int i = 0; i < k; ++i) {
      if (forward_nonzero_[i]) x -= forward_[i] * L_(k, i);
    }
    forward_nonzero_[k] = x != 0.0;
    forward_[k] = forward_nonzero_[k] ? x / L_(k, k) : x;
  }
}

void ArmAvoidance::solve_multipliers(int active) {
  double* lambda = lambda_small_;
  if (ok_rows_ < active) {
    for (int i = 0; i < active; ++i) lambda[i] = 0.0;
  } else {
    for (int i = 0; i < active; ++i) lambda[i] = forward_[i];  // lower_solve's, kept
    upper_solve(L_.data(), kMaxActive, lambda, active);
  }
}

void ArmAvoidance::velocity_from_multipliers(int active) {
  const double* lambda = lambda_small_;
  // q_dot = q0 + X lambda (the column-major product: 0 + X(i, 0) lambda_0 + ..., then q0 + that).
  for (int i = 0; i < n_; ++i) {
    double c = 0.0;
    for (int k = 0; k < active; ++k) c = c + X_(i, k) * lambda[k];
    q_dot_[i] = q0_[i] + c;
  }
}

int ArmAvoidance::enforce_small(int first) {
  const int capacity = std::min(kMaxActive, n_);
  const double* M_factor = M_llt_.matrixLLT().data();
  const Eigen::Index M_stride = M_llt_.matrixLLT().outerStride();
  // The active set is one serial chain of divisions. The columns M^-1 a^T of the inequalities
  // that the last tick added (the same pairs of capsule and obstacle, where they are rows again)
  // are solved first, side by side (independent chains that overlap); an iteration that adds
  // one of them copies its column. Each column is the same arithmetic either way.
  int early = 0;
  for (int e = 0; e < added_; ++e) {
    const int row = row_of_key_[added_keys_[e]];
    if (row < 0 || early_of_row_[row] >= 0) continue;
    early_rows_[early] = row;
    early_of_row_[row] = early;
    double* x = early_X_.col(early).data();
    for (int j = 0; j < n_; ++j) x[j] = A_(row, j);
    ++early;
  }
  lower_solve_many(M_factor, M_stride, early_X_.data(), n_, early);
  upper_solve_many(M_factor, M_stride, early_X_.data(), n_, early);
  added_ = 0;
  int active = 0;
  int dropped = 0;
  ok_rows_ = 0;
  q_dot_ = q0_;
  for (int iteration = 0; iteration < 4 * kMaxActive; ++iteration) {
    if (active == capacity) break;  // (enforce's loop scans first, and stops whatever it finds)
    const int worst = iteration == 0 ? first : most_violated_small(q_dot_.data(), active);
    if (worst < 0) break;
    // X's columns follow active_: M^-1 a^T of each active inequality.
    active_[active] = worst;
    if (added_ < kMaxAdded) added_keys_[added_++] = row_key_[worst];
    double* x = X_.col(active).data();
    if (early_of_row_[worst] >= 0) {
      const double* solved = early_X_.col(early_of_row_[worst]).data();
      for (int j = 0; j < n_; ++j) x[j] = solved[j];
    } else {
      for (int j = 0; j < n_; ++j) x[j] = A_(worst, j);
      lower_solve(M_factor, M_stride, x, n_);
      upper_solve(M_factor, M_stride, x, n_);
    }
    add_to_system(active);
    factor_rows(active, active + 1);
    solve_multipliers(++active);
    // An inequality whose multiplier turned negative pulls the solution toward its bound: drop it.
    int most_negative = -1;
    for (int i = 0; i < active; ++i) {
      if (lambda_small_[i] < 0.0 &&
          (most_negative < 0 || lambda_small_[i] < lambda_small_[most_negative])) {
        most_negative = i;
      }
    }
    if (most_negative >= 0 && dropped < kMaxActive) {
      --active;
      active_[most_negative] = active_[active];
      X_.col(most_negative) = X_.col(active);
      move_in_system(active, most_negative, active);
      ++dropped;
      if (active > 0) {
        factor_rows(most_negative, active);
        solve_multipliers(active);
        velocity_from_multipliers(active);
      } else {
        q_dot_ = q0_;
      }
    } else {
      velocity_from_multipliers(active);  // (the velocity of a set that loses one is never used)
    }
  }
  for (int e = 0; e < early; ++e) early_of_row_[early_rows_[e]] = -1;
  return active;
}

}  // namespace dmpfield
