// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// Discrete DMP in D dimensions on one phase (report 1.1-1.3, 2.1; EQUATIONS.md):
///   tau dx/dt = -alpha_x x,                                  x(0) = 1
///   tau dz/dt = alpha_z (beta_z (g - y) - z) + a .* f(x) + C,  z(0) = tau dy0
///   tau dy/dt = z
/// with f the learned forcing term, a the amplitude factor of ForcingScaling and C the coupling
/// (obstacle) term, added where f is (eq. 3.2). The physical velocity is dy/dt = z / tau.
#pragma once

#include <Eigen/Core>

#include "dmpfield/demo/trajectory.hpp"
#include "dmpfield/dmp/canonical_system.hpp"
#include "dmpfield/dmp/forcing_term.hpp"
#include "dmpfield/dmp/parameters.hpp"
#include "dmpfield/dmp/status.hpp"

namespace dmpfield {

/// The learned model: constant after construction.
class DiscreteDmp {
 public:
  /// Learns from a demonstration (eq. 1.7-1.9) with tau = its duration T and g = its last sample:
  ///   f_target(t_j) = T^2 ddy_j - alpha_z (beta_z (g - y_j) - T dy_j)
  /// divided by (g - y0) per dimension for ForcingScaling::kGoalMinusStart (where it is nonzero).
  /// Missing derivatives come from finite differences. Throws std::invalid_argument on bad
  /// parameters or a bad demonstration (message names the value and the expected range).
  DiscreteDmp(const DmpParameters& parameters, const Trajectory& demo);

  /// A model from known weights (N x D, e.g. from an earlier fit) and the demonstration's start,
  /// goal, start velocity (D values each) and duration T (s). Throws std::invalid_argument.
  DiscreteDmp(const DmpParameters& parameters, const Eigen::MatrixXd& weights,
              const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
              const Eigen::VectorXd& start_velocity, double duration);

  /// The fit's targets f_target(t_j) (T x D) of a demonstration with derivatives
  /// (with_derivatives), as the learning constructor computes them; with demonstration_phases
  /// they are the input of fit_forcing_weights. For tests and benchmarks of the fit.
  static Eigen::MatrixXd forcing_targets(const DmpParameters& parameters, const Trajectory& demo);

  int dimensions() const { return forcing_.dimensions(); }           ///< D
  const DmpParameters& parameters() const { return parameters_; }    ///< as given
  const ForcingTerm& forcing() const { return forcing_; }            ///< the learned f
  double demo_duration() const { return demo_duration_; }            ///< T (s)
  const Eigen::VectorXd& demo_start() const { return demo_start_; }  ///< y_0 of the demo
  const Eigen::VectorXd& demo_goal() const { return demo_goal_; }    ///< y_T of the demo
  /// dy/dt at t = 0 of the demo (units per second).
  const Eigen::VectorXd& demo_start_velocity() const { return demo_start_velocity_; }

 private:
  struct Prepared;
  static Prepared prepare(const DmpParameters& parameters, const Trajectory& demo);
  explicit DiscreteDmp(Prepared prepared);

  DmpParameters parameters_;
  double demo_duration_;
  Eigen::VectorXd demo_start_;
  Eigen::VectorXd demo_goal_;
  Eigen::VectorXd demo_start_velocity_;
  ForcingTerm forcing_;
};

/// One rollout of a DiscreteDmp: the state (y, z, x, t), the goal, the start and tau, with every
/// buffer sized at construction. step() allocates nothing and never throws. The model must
/// outlive the rollout.
class DiscreteDmpRollout {
 public:
  /// Starts at the demonstration's start and goal with tau = time_scale * T and the start velocity
  /// of the demonstration divided by time_scale, so that the rollout follows its path.
  /// Throws std::invalid_argument when time_scale is not finite and > 0.
  explicit DiscreteDmpRollout(const DiscreteDmp& dmp, double time_scale = 1.0);

  /// Restarts at phase 1, t = 0, from y0 with velocity dy0 (spatial scaling: a new start).
  Status reset(const Eigen::Ref<const Eigen::VectorXd>& y0,
               const Eigen::Ref<const Eigen::VectorXd>& dy0);
  /// Re-enters the motion at DMP time t (s, >= 0; phase x = exp(-alpha_x t / tau)) from y with
  /// velocity dy, keeping the goal, the start (and so the amplitude factor) and tau: a resume
  /// part-way, unlike reset(), which restarts the motion. kInvalidArgument (and no change) for a
  /// negative or non-finite t, wrong sizes or non-finite values.
  Status resume(double t, const Eigen::Ref<const Eigen::VectorXd>& y,
                const Eigen::Ref<const Eigen::VectorXd>& dy);
  /// True when reset(y0, dy0) would succeed: D values each, every one finite.
  bool valid_start(const Eigen::Ref<const Eigen::VectorXd>& y0,
                   const Eigen::Ref<const Eigen::VectorXd>& dy0) const;
  /// A new goal, also during a rollout (report 1.3); updates the amplitude factor.
  Status set_goal(const Eigen::Ref<const Eigen::VectorXd>& goal);
  /// tau = time_scale * T from now on; the physical velocity dy/dt is kept.
  Status set_time_scale(double time_scale);

  /// Advances by dt (s) in parameters().substeps semi-implicit Euler sub-steps, the coupling C
  /// (D values) held over the step, the phase advanced exactly. slowdown is the phase stopping
  /// factor s (phase_slowdown; EQUATIONS.md, "Phase stopping"): the step runs with s tau in the
  /// canonical and the transformation system, so the DMP moves along the same path at 1/s of its
  /// speed and time() advances by dt / s; velocity() and acceleration() are per second of real
  /// time. s = 1 is bit-identical to no phase stopping. kInvalidArgument (and no change) when dt is
  /// not finite and > 0, C has the wrong size or a non-finite value, or s is not in
  /// [1, kMaxPhaseSlowdown].
  Status step(double dt, const Eigen::Ref<const Eigen::VectorXd>& coupling, double slowdown = 1.0);
  /// step(dt) without coupling (C = 0). No allocation.
  Status step(double dt);

  /// One sub-step of the transformation system at a given phase x, for DMPs that share a phase
  /// (PoseDmpRollout); does not advance this rollout's own phase. Preconditions as step().
  void integrate(double x, double h, const Eigen::Ref<const Eigen::VectorXd>& coupling);
  /// integrate() with the forcing term's gate g and activations at x given (one basis
  /// evaluation shared with other DMPs on the same phase and basis), with tau slowed by the
  /// phase stopping factor slowdown (see step). No allocation.
  void integrate(double x, double h, double g, const BasisFunctions::Active& active,
                 const Eigen::Ref<const Eigen::VectorXd>& coupling, double slowdown = 1.0);

  const DiscreteDmp& model() const { return dmp_; }             ///< the learned model
  int dimensions() const { return dmp_.dimensions(); }          ///< D
  const Eigen::VectorXd& position() const { return y_; }        ///< y
  const Eigen::VectorXd& velocity() const { return dy_; }       ///< dy/dt = z / tau
  const Eigen::VectorXd& acceleration() const { return ddy_; }  ///< d2y/dt2 of the last sub-step
  const Eigen::VectorXd& goal() const { return goal_; }         ///< g
  const Eigen::VectorXd& start() const { return start_; }  ///< y0: the demo's, or the last reset's
  double phase() const { return x_; }                      ///< x, 1 at reset
  double time() const { return t_; }                       ///< s since reset (or resume's t)
  double tau() const { return tau_; }                      ///< s, time_scale * T

 private:
  void update_amplitude();
  /// The transformation system's sub-step once f_ holds f(x); C added only when kCoupled.
  /// tau is the step's, tau_ times the phase stopping factor.
  template <bool kCoupled>
  void integrate_state(double h, const double* coupling, double tau);

  const DiscreteDmp& dmp_;
  double alpha_z_;
  double beta_z_;
  double tau_;
  double x_ = 1.0;
  double t_ = 0.0;
  Eigen::VectorXd y_, z_, dy_, ddy_;
  Eigen::VectorXd goal_, start_;
  Eigen::VectorXd amplitude_;  ///< a: per-dimension factor on f
  Eigen::VectorXd f_;          ///< scratch: f(x)
  PhaseDecay decay_;           ///< exp(-alpha_x h / tau) of the last step's dt and tau
  int cell_ = 0;               ///< the nearest centre at the last step's phase (a search hint)
};

}  // namespace dmpfield
