// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Rhythmic (periodic) DMP in D dimensions on one phase (Ijspeert, Nakanishi, Hoffmann, Pastor and
/// Schaal 2013, Neural Computation 25(2), section 2.1.2; EQUATIONS.md, "Rhythmic DMPs"):
///   tau dphi/dt = 1                                   (phase, period 2 pi tau)
///   psi_i(phi)  = exp(h (cos(phi - c_i) - 1)),  c_i = 2 pi (i - 1) / N
///   f(phi)      = sum_i psi_i w_i / sum_i psi_i
///   tau dz/dt   = alpha_z (beta_z (g - y) - z) + r .* f(phi) + C
///   tau dy/dt   = z
/// g is the anchor (the centre of the oscillation), r the amplitude factor (1: the
/// demonstration's), C the coupling (obstacle) term added where f is, as for DiscreteDmp.
#pragma once

#include <limits>

#include <Eigen/Core>

#include "dmpfield/demo/trajectory.hpp"
#include "dmpfield/dmp/parameters.hpp"
#include "dmpfield/dmp/status.hpp"

namespace dmpfield {

/// The parameters of a rhythmic DMP; plain values, checked by validate().
struct RhythmicParameters {
  double alpha_z = 25.0;  ///< spring gain (1/s scaled by tau)
  double beta_z =
      std::numeric_limits<double>::quiet_NaN();  ///< NaN: alpha_z / 4 (critical damping)
  int n_basis = 50;                              ///< N von Mises basis functions, [2, 1000]
  /// h, the width of every von Mises basis function (1/rad^2 near its centre); NaN: 2.5 N.
  double basis_width = std::numeric_limits<double>::quiet_NaN();
  Regression regression = Regression::kLeastSquares;  ///< how the weights are fitted
  double regularization =
      1e-9;          ///< ridge on the normal equations, relative to the largest diagonal
  int substeps = 1;  ///< integration sub-steps per step(dt), >= 1
  /// Gain alpha_g of the critically damped filters that take the anchor and the amplitude to new
  /// values, tau^2 d2g/dt2 = alpha_g^2 (g_target - g) - 2 alpha_g tau dg/dt (the same for r): g
  /// and dg/dt stay continuous, so y, z and the acceleration do. 2: 95 % of a change within
  /// 4.7 tau / alpha_g = 0.37 period.
  double retarget_gain = 2.0;

  double beta() const;   ///< beta_z as used
  double width() const;  ///< h as used
  /// Throws std::invalid_argument naming the first bad parameter, its value and the valid range.
  void validate() const;
};

/// The period of a periodic signal estimated from its autocorrelation.
struct PeriodEstimate {
  double period = 0.0;       ///< s
  double correlation = 0.0;  ///< the normalised autocorrelation at that lag, <= 1
};

/// Estimates the period of a demonstration (D >= 1 columns, >= 1.5 periods long; 2 or more for a
/// reliable estimate; EQUATIONS.md, "Rhythmic DMPs"): the samples are resampled linearly onto a
/// uniform grid of their mean spacing and their mean removed. The correlation coefficient of the
/// samples 0..n-k-1 with k..n-1 (each segment with its own mean removed, summed over the
/// dimensions) is searched from its first zero crossing up to lag 3 n / 4; the first run of lags
/// within 90 % of its maximum holds the first period, whose lag is refined by a least-squares
/// parabola over +-5 % of it, then once more with one overlap, a whole number of periods, for
/// every lag of that window. Signals of more than 4096 samples are searched on block means of at
/// most 4096. Throws std::invalid_argument when the signal does not move, its correlation never
/// crosses zero or peaks at the end of the range, or the peak is below 0.3 (not periodic).
PeriodEstimate estimate_period(const Trajectory& demo);

/// The learned model: constant after construction.
class RhythmicDmp {
 public:
  /// Learns from a periodic demonstration with the given period (s; NaN: estimate_period). The
  /// fit uses the whole periods of the demonstration (at least one: else std::invalid_argument),
  /// with tau = period / (2 pi), the phase phi_j = 2 pi (t_j - t_0) / period, the anchor g_demo
  /// the mean over those periods and r = 1:
  ///   f_target(t_j) = tau^2 ddy_j - alpha_z (beta_z (g_demo - y_j) - tau dy_j)
  /// (derivatives by finite differences where missing). Throws std::invalid_argument on bad
  /// parameters, a bad demonstration or a bad period (message names the value and the range).
  RhythmicDmp(const RhythmicParameters& parameters, const Trajectory& demo,
              double period = std::numeric_limits<double>::quiet_NaN());
  /// A learned DMP from its stored parts (a model file): weights N x D, the period (s, finite
  /// > 0), the anchor g_demo, start and start velocity (D values each, finite). The basis is the
  /// learning constructor's, so the rollout is the learned one's. Throws std::invalid_argument on
  /// bad parameters or sizes (message names the value and the range).
  RhythmicDmp(const RhythmicParameters& parameters, const Eigen::MatrixXd& weights, double period,
              const Eigen::VectorXd& anchor, const Eigen::VectorXd& start,
              const Eigen::VectorXd& start_velocity);

  int dimensions() const { return static_cast<int>(weights_.cols()); }     ///< D
  const RhythmicParameters& parameters() const { return parameters_; }     ///< as given
  const Eigen::MatrixXd& weights() const { return weights_; }              ///< w, N x D
  const Eigen::VectorXd& centers() const { return centers_; }              ///< c_i (rad)
  double period() const { return period_; }                                ///< s, of the demo
  bool period_estimated() const { return period_estimated_; }              ///< no period was given
  double tau() const { return period_ / (2.0 * 3.14159265358979323846); }  ///< s, period / 2 pi
  const Eigen::VectorXd& demo_anchor() const { return demo_anchor_; }      ///< g_demo
  const Eigen::VectorXd& demo_start() const { return demo_start_; }        ///< y(t_0)
  /// dy/dt at t_0 (units per second).
  const Eigen::VectorXd& demo_start_velocity() const { return demo_start_velocity_; }

  /// f(phi) (D values, with r = 1) into f, using psi (N values of scratch). No allocation.
  void evaluate(double phi, Eigen::Ref<Eigen::VectorXd> psi, Eigen::Ref<Eigen::VectorXd> f) const;

 private:
  RhythmicParameters parameters_;
  double period_ = 0.0;
  bool period_estimated_ = false;
  Eigen::VectorXd centers_, cos_centers_, sin_centers_;
  Eigen::MatrixXd weights_;
  Eigen::VectorXd demo_anchor_, demo_start_, demo_start_velocity_;
};

/// One rollout of a RhythmicDmp: the state (y, z, phi, t), the anchor, the amplitude and tau,
/// every buffer sized at construction. step() allocates nothing and never throws. The model must
/// outlive the rollout.
class RhythmicDmpRollout {
 public:
  /// Starts at the demonstration's first sample, phase 0, its velocity divided by time_scale,
  /// anchor g_demo, amplitude 1 and tau = time_scale * period / (2 pi) (the period scaled by
  /// time_scale). Throws std::invalid_argument when time_scale is not finite and > 0.
  explicit RhythmicDmpRollout(const RhythmicDmp& dmp, double time_scale = 1.0);

  /// Restarts at phase phi (rad), t = 0, from y0 with velocity dy0; anchor and amplitude jump to
  /// their targets. kInvalidArgument (and no change) for wrong sizes or non-finite values.
  Status reset(const Eigen::Ref<const Eigen::VectorXd>& y0,
               const Eigen::Ref<const Eigen::VectorXd>& dy0, double phi = 0.0);
  /// A new anchor (D values), also during a rollout: the anchor used moves to it through the
  /// critically damped filter of RhythmicParameters::retarget_gain, so y, z and the acceleration
  /// stay continuous. kInvalidArgument (and no change) for a wrong size or a
  /// non-finite value.
  Status set_anchor(const Eigen::Ref<const Eigen::VectorXd>& anchor);
  /// A new amplitude factor per dimension (each finite and >= 0; 1: the demonstration's),
  /// filtered like the anchor.
  Status set_amplitude(const Eigen::Ref<const Eigen::VectorXd>& amplitude);
  /// The same factor for every dimension.
  Status set_amplitude(double amplitude);
  /// tau = time_scale * period / (2 pi) from now on; the physical velocity dy/dt is kept.
  Status set_time_scale(double time_scale);

  /// Advances by dt (s) in substeps semi-implicit Euler sub-steps, the coupling C (D values) held
  /// over the step. kInvalidArgument (and no change) when dt is not finite and > 0, or C has the
  /// wrong size or a non-finite value.
  Status step(double dt, const Eigen::Ref<const Eigen::VectorXd>& coupling);
  /// step(dt) without coupling (C = 0).
  Status step(double dt);

  const RhythmicDmp& model() const { return dmp_; }             ///< the learned model
  int dimensions() const { return dmp_.dimensions(); }          ///< D
  const Eigen::VectorXd& position() const { return y_; }        ///< y
  const Eigen::VectorXd& velocity() const { return dy_; }       ///< dy/dt = z / tau
  const Eigen::VectorXd& acceleration() const { return ddy_; }  ///< d2y/dt2 of the last sub-step
  const Eigen::VectorXd& anchor() const { return anchor_; }     ///< g as used now (filtered)
  const Eigen::VectorXd& anchor_target() const { return anchor_target_; }  ///< set_anchor's
  const Eigen::VectorXd& amplitude() const { return amplitude_; }  ///< r as used now (filtered)
  const Eigen::VectorXd& amplitude_target() const { return amplitude_target_; }  ///< as set
  double phase() const { return phi_; }      ///< phi in [0, 2 pi)
  double cycles() const { return cycles_; }  ///< whole and partial cycles since reset
  double time() const { return t_; }         ///< s since reset
  double tau() const { return tau_; }        ///< s
  double period() const;                     ///< s, 2 pi tau

 private:
  template <bool kCoupled>
  void advance(double dt, const double* coupling);

  const RhythmicDmp& dmp_;
  double alpha_z_, beta_z_, alpha_g_;
  double time_scale_;
  double tau_;
  double phi_ = 0.0;
  double cycles_ = 0.0;
  double t_ = 0.0;
  Eigen::VectorXd y_, z_, dy_, ddy_;
  Eigen::VectorXd anchor_, anchor_target_, amplitude_, amplitude_target_;
  Eigen::VectorXd anchor_rate_, amplitude_rate_;  ///< dg/dt, dr/dt of the filters (per s)
  Eigen::VectorXd f_, psi_;                       ///< scratch
};

}  // namespace dmpfield
