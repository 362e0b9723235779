// SPDX-License-Identifier: BSD-3-Clause
// DmpParameters, the discrete, quaternion, 6-DOF and rhythmic DMPs (dmp/*.hpp), their rollouts
// (step by step, or a whole rollout in one call with the obstacle coupling, as dmp-rollout
// integrates it), the period estimate, the quaternion maps and the demonstration generators.
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "dmpfield/coupling/progress.hpp"
#include "dmpfield/demo/generators.hpp"
#include "dmpfield/dmp/discrete_dmp.hpp"
#include "dmpfield/dmp/pose_dmp.hpp"
#include "dmpfield/dmp/quaternion.hpp"
#include "dmpfield/dmp/quaternion_dmp.hpp"
#include "dmpfield/dmp/rhythmic_dmp.hpp"

namespace dmpfield::python {

namespace {

// A position demonstration from arrays: t (T,), y (T, D), dy and ddy (T, D) or None.
Trajectory position_demo(nb::handle t, nb::handle y, nb::handle dy, nb::handle ddy) {
  const Input ti(t, "t", "(T,)", {-1});
  const long n = ti.size(0);
  const Input yi(y, "y", "(T, D), T = len(t)", {n, -1});
  Trajectory demo;
  demo.t = ti.vector();
  demo.y = yi.matrix();
  if (!dy.is_none()) demo.dy = Input(dy, "dy", "(T, D), as y", {n, yi.size(1)}).matrix();
  if (!ddy.is_none()) demo.ddy = Input(ddy, "ddy", "(T, D), as y", {n, yi.size(1)}).matrix();
  return demo;
}

// An orientation demonstration: t (T,), q (T, 4) [w, x, y, z], omega and domega (T, 3) or None.
OrientationTrajectory orientation_demo(nb::handle t, nb::handle q, nb::handle omega,
                                       nb::handle domega) {
  const Input ti(t, "t", "(T,)", {-1});
  const long n = ti.size(0);
  const Input qi(q, "q", "(T, 4) [w, x, y, z], T = len(t)", {n, 4});
  OrientationTrajectory demo;
  demo.t = ti.vector();
  demo.q.reserve(n);
  for (long j = 0; j < n; ++j) demo.q.emplace_back(qi(j, 0), qi(j, 1), qi(j, 2), qi(j, 3));
  if (!omega.is_none()) demo.omega = Input(omega, "omega", "(T, 3)", {n, 3}).matrix();
  if (!domega.is_none()) demo.domega = Input(domega, "domega", "(T, 3)", {n, 3}).matrix();
  return demo;
}

void check_time_scale(double s) {
  if (!(std::isfinite(s) && s > 0.0)) fail_value("time_scale", s, "a finite number > 0");
}

void check_resume_time(double t) {
  if (!(std::isfinite(t) && t >= 0.0)) fail_value("t", t, "a finite number >= 0 (s)");
}

void check_steps(long steps) {
  if (steps < 1 || steps > 10000000) {
    fail_value("steps", static_cast<double>(steps), "an integer in [1, 1e7]");
  }
}

[[noreturn]] void diverged(double t) {
  std::ostringstream message;
  message << "the rollout diverged at t = " << t
          << " s (non-finite state); try a smaller dt or more substeps";
  throw std::runtime_error(message.str());
}

// The whole rollout of dmp-rollout (src/nodes/dmp_rollout/rollout.cpp, run()): rows k = 0..steps
// at t_k = k dt; before each step the coupling of the obstacles where they are, at (y, dy/dt),
// held over the step; the obstacles advanced by dt after it; the monitor updated at every row.
// Record(k) writes row k; Step(C) advances. The GIL stays held: the rollout, the monitor and the
// arrays are Python objects that another thread could use meanwhile.
template <class Position, class Record, class Advance>
void integrate(double dt, long steps, std::vector<Obstacle> obstacles, ProgressMonitor* monitor,
               const Position& position, Record&& record, Advance&& advance) {
  const int count = static_cast<int>(obstacles.size());
  const Eigen::VectorXd* y = position.y;
  Eigen::VectorXd coupling = Eigen::VectorXd::Zero(y != nullptr ? y->size() : 1);
  for (long k = 0;; ++k) {
    const double t = static_cast<double>(k) * dt;
    record(k);
    if (monitor != nullptr && y != nullptr) {
      monitor->update(t, *y, *position.goal, obstacles.data(), count);
    }
    if (k == steps) break;
    if (y != nullptr) {
      obstacle_coupling(obstacles.data(), count, *y, *position.dy, coupling, *position.goal);
    }
    if (!advance(coupling)) diverged(t + dt);
    for (Obstacle& obstacle : obstacles) obstacle.advance(dt);
  }
}

struct PositionView {
  const Eigen::VectorXd* y = nullptr;
  const Eigen::VectorXd* dy = nullptr;
  const Eigen::VectorXd* goal = nullptr;
};

nb::dict run_discrete(DiscreteDmpRollout& r, double dt, long steps,
                      const std::vector<Obstacle>& obstacles, ProgressMonitor* monitor) {
  check_step(dt);
  check_steps(steps);
  const int d = r.dimensions();
  check_obstacles(obstacles, d);
  const size_t rows = static_cast<size_t>(steps) + 1;
  double *t = nullptr, *y = nullptr, *dy = nullptr;
  Array ta = new_array({rows}, &t);
  Array ya = new_array({rows, static_cast<size_t>(d)}, &y);
  Array dya = new_array({rows, static_cast<size_t>(d)}, &dy);
  const PositionView view{&r.position(), &r.velocity(), &r.goal()};
  {
    integrate(
        dt, steps, obstacles, monitor, view,
        [&](long k) {
          t[k] = static_cast<double>(k) * dt;
          for (int i = 0; i < d; ++i) {
            y[k * d + i] = r.position()[i];
            dy[k * d + i] = r.velocity()[i];
          }
        },
        [&](const Eigen::VectorXd& c) {
          return r.step(dt, c) == Status::kOk && r.position().allFinite() &&
                 r.velocity().allFinite();
        });
  }
  nb::dict out;
  out["t"] = ta;
  out["y"] = ya;
  out["dy"] = dya;
  return out;
}

nb::dict run_quaternion(QuaternionDmpRollout& r, double dt, long steps) {
  check_step(dt);
  check_steps(steps);
  const size_t rows = static_cast<size_t>(steps) + 1;
  double *t = nullptr, *q = nullptr, *w = nullptr;
  Array ta = new_array({rows}, &t);
  Array qa = new_array({rows, 4}, &q);
  Array wa = new_array({rows, 3}, &w);
  {
    integrate(
        dt, steps, {}, nullptr, PositionView{},
        [&](long k) {
          t[k] = static_cast<double>(k) * dt;
          const Eigen::Quaterniond& o = r.orientation();
          q[4 * k] = o.w();
          q[4 * k + 1] = o.x();
          q[4 * k + 2] = o.y();
          q[4 * k + 3] = o.z();
          for (int i = 0; i < 3; ++i) w[3 * k + i] = r.angular_velocity()[i];
        },
        [&](const Eigen::VectorXd&) {
          return r.step(dt) == Status::kOk && r.orientation().coeffs().allFinite() &&
                 r.angular_velocity().allFinite();
        });
  }
  nb::dict out;
  out["t"] = ta;
  out["q"] = qa;
  out["omega"] = wa;
  return out;
}

nb::dict run_pose(PoseDmpRollout& r, double dt, long steps, const std::vector<Obstacle>& obstacles,
                  ProgressMonitor* monitor) {
  check_step(dt);
  check_steps(steps);
  check_obstacles(obstacles, 3);
  const size_t rows = static_cast<size_t>(steps) + 1;
  double *t = nullptr, *y = nullptr, *dy = nullptr, *q = nullptr, *w = nullptr;
  Array ta = new_array({rows}, &t);
  Array ya = new_array({rows, 3}, &y);
  Array dya = new_array({rows, 3}, &dy);
  Array qa = new_array({rows, 4}, &q);
  Array wa = new_array({rows, 3}, &w);
  const DiscreteDmpRollout& p = r.position();
  const QuaternionDmpRollout& o = r.orientation();
  const PositionView view{&p.position(), &p.velocity(), &p.goal()};
  {
    integrate(
        dt, steps, obstacles, monitor, view,
        [&](long k) {
          t[k] = static_cast<double>(k) * dt;
          for (int i = 0; i < 3; ++i) {
            y[3 * k + i] = p.position()[i];
            dy[3 * k + i] = p.velocity()[i];
            w[3 * k + i] = o.angular_velocity()[i];
          }
          q[4 * k] = o.orientation().w();
          q[4 * k + 1] = o.orientation().x();
          q[4 * k + 2] = o.orientation().y();
          q[4 * k + 3] = o.orientation().z();
        },
        [&](const Eigen::VectorXd& c) {
          return r.step(dt, Eigen::Vector3d(c)) == Status::kOk && p.position().allFinite() &&
                 p.velocity().allFinite() && o.orientation().coeffs().allFinite();
        });
  }
  nb::dict out;
  out["t"] = ta;
  out["y"] = ya;
  out["dy"] = dya;
  out["q"] = qa;
  out["omega"] = wa;
  return out;
}

// As run_discrete, the monitor's goal the anchor (dmp-rollout's view of a rhythmic rollout); also
// the phase at every row.
nb::dict run_rhythmic(RhythmicDmpRollout& r, double dt, long steps,
                      const std::vector<Obstacle>& obstacles, ProgressMonitor* monitor) {
  check_step(dt);
  check_steps(steps);
  const int d = r.dimensions();
  check_obstacles(obstacles, d);
  const size_t rows = static_cast<size_t>(steps) + 1;
  double *t = nullptr, *y = nullptr, *dy = nullptr, *phase = nullptr;
  Array ta = new_array({rows}, &t);
  Array ya = new_array({rows, static_cast<size_t>(d)}, &y);
  Array dya = new_array({rows, static_cast<size_t>(d)}, &dy);
  Array phasea = new_array({rows}, &phase);
  const PositionView view{&r.position(), &r.velocity(), &r.anchor()};
  integrate(
      dt, steps, obstacles, monitor, view,
      [&](long k) {
        t[k] = static_cast<double>(k) * dt;
        phase[k] = r.phase();
        for (int i = 0; i < d; ++i) {
          y[k * d + i] = r.position()[i];
          dy[k * d + i] = r.velocity()[i];
        }
      },
      [&](const Eigen::VectorXd& c) {
        return r.step(dt, c) == Status::kOk && r.position().allFinite() && r.velocity().allFinite();
      });
  nb::dict out;
  out["t"] = ta;
  out["y"] = ya;
  out["dy"] = dya;
  out["phase"] = phasea;
  return out;
}

nb::dict trajectory_dict(const Trajectory& demo) {
  nb::dict out;
  out["t"] = to_array(demo.t);
  out["y"] = matrix_array(demo.y);
  out["dy"] = matrix_array(demo.dy);
  out["ddy"] = matrix_array(demo.ddy);
  return out;
}

}  // namespace

nb::dict orientation_dict(const OrientationTrajectory& demo) {
  nb::dict out;
  out["t"] = to_array(demo.t);
  double* q = nullptr;
  Array qa = new_array({demo.q.size(), 4}, &q);
  for (std::size_t j = 0; j < demo.q.size(); ++j) {
    q[4 * j] = demo.q[j].w();
    q[4 * j + 1] = demo.q[j].x();
    q[4 * j + 2] = demo.q[j].y();
    q[4 * j + 3] = demo.q[j].z();
  }
  out["q"] = qa;
  out["omega"] = matrix_array(Eigen::MatrixXd(demo.omega));
  out["domega"] = matrix_array(Eigen::MatrixXd(demo.domega));
  return out;
}

nb::dict position_dict(const Trajectory& demo) { return trajectory_dict(demo); }

void bind_dmp(nb::module_& m) {
  nb::enum_<ForcingScaling>(m, "ForcingScaling", "Amplitude factor on the forcing term.")
      .value("none", ForcingScaling::kNone, "the report's eq. 1.3: no factor")
      .value("goal_minus_start", ForcingScaling::kGoalMinusStart,
             "Ijspeert 2013: f scaled by (g - y0) / (g_demo - y0_demo)");
  nb::enum_<ForcingGate>(m, "ForcingGate", "Gate on the forcing term after t = tau.")
      .value("none", ForcingGate::kNone, "f acts for all t")
      .value("after_tau", ForcingGate::kAfterTau, "f taken smoothly to 0 after tau");
  nb::enum_<Regression>(m, "Regression", "How the weights are fitted.")
      .value("least_squares", Regression::kLeastSquares, "one regularised least-squares solve")
      .value("locally_weighted", Regression::kLocallyWeighted, "locally weighted regression");

  nb::class_<DmpParameters>(
      m, "DmpParameters",
      "The parameters shared by every DMP (config/README.md, ``dmp``).\n\n"
      "Parameters\n----------\nalpha_z : float\n    Spring gain (1/s, scaled by tau), > 0.\n"
      "beta_z : float\n    Damping gain; NaN (the default): alpha_z / 4, critical damping.\n"
      "alpha_x : float\n    Canonical decay, x(tau) = exp(-alpha_x), > 0.\n"
      "n_basis : int\n    N Gaussian basis functions, 2 <= N <= 1000.\n"
      "forcing_scaling : ForcingScaling\nforcing_gate : ForcingGate\n"
      "gate_window : float\n    Fraction of tau over which the gate closes, > 0.\n"
      "regression : Regression\nregularization : float\n    Ridge on the normal equations, "
      "relative to their largest diagonal entry, >= 0.\n"
      "substeps : int\n    Integration sub-steps per step(dt), >= 1.\n\n"
      "Raises\n------\nValueError\n    A parameter out of its range, named with its value and "
      "the range.")
      .def(
          "__init__",
          [](DmpParameters* p, double alpha_z, double beta_z, double alpha_x, int n_basis,
             ForcingScaling scaling, ForcingGate gate, double gate_window, Regression regression,
             double regularization, int substeps) {
            new (p) DmpParameters();
            p->alpha_z = alpha_z;
            p->beta_z = beta_z;
            p->alpha_x = alpha_x;
            p->n_basis = n_basis;
            p->forcing_scaling = scaling;
            p->forcing_gate = gate;
            p->gate_window = gate_window;
            p->regression = regression;
            p->regularization = regularization;
            p->substeps = substeps;
            p->validate();
          },
          nb::kw_only(), nb::arg("alpha_z") = 25.0,
          nb::arg("beta_z") = std::numeric_limits<double>::quiet_NaN(), nb::arg("alpha_x") = 1.0,
          nb::arg("n_basis") = 50, nb::arg("forcing_scaling") = ForcingScaling::kNone,
          nb::arg("forcing_gate") = ForcingGate::kNone, nb::arg("gate_window") = 0.005,
          nb::arg("regression") = Regression::kLeastSquares, nb::arg("regularization") = 1e-9,
          nb::arg("substeps") = 1)
      .def_rw("alpha_z", &DmpParameters::alpha_z, "spring gain (1/s scaled by tau)")
      .def_rw("beta_z", &DmpParameters::beta_z, "damping gain; NaN: alpha_z / 4")
      .def_rw("alpha_x", &DmpParameters::alpha_x, "canonical decay")
      .def_rw("n_basis", &DmpParameters::n_basis, "N basis functions")
      .def_rw("forcing_scaling", &DmpParameters::forcing_scaling, "ForcingScaling")
      .def_rw("forcing_gate", &DmpParameters::forcing_gate, "ForcingGate")
      .def_rw("gate_window", &DmpParameters::gate_window, "fraction of tau")
      .def_rw("regression", &DmpParameters::regression, "Regression")
      .def_rw("regularization", &DmpParameters::regularization, "relative ridge")
      .def_rw("substeps", &DmpParameters::substeps, "sub-steps per step")
      .def_prop_ro("beta", &DmpParameters::beta, "beta_z as used (alpha_z / 4 when NaN).")
      .def("validate", &DmpParameters::validate,
           "Raises ValueError naming the first bad parameter, its value and the range.")
      .def("__repr__", [](const DmpParameters& p) {
        std::ostringstream out;
        out << "DmpParameters(alpha_z=" << p.alpha_z << ", beta_z=" << p.beta()
            << ", alpha_x=" << p.alpha_x << ", n_basis=" << p.n_basis
            << ", forcing_scaling=" << to_string(p.forcing_scaling)
            << ", forcing_gate=" << to_string(p.forcing_gate) << ", substeps=" << p.substeps << ")";
        return out.str();
      });

  // ---- discrete DMP
  nb::class_<DiscreteDmp>(
      m, "DiscreteDmp",
      "A discrete DMP in D dimensions learned from a demonstration (report 1.1-1.9): tau = T, "
      "the demonstration's duration, and g its last sample.\n\n"
      "Parameters\n----------\nparameters : DmpParameters\nt : array_like, shape (T,)\n    "
      "Sample times (s), strictly increasing, T >= 3.\ny : array_like, shape (T, D)\n    "
      "Positions (state units, e.g. m or rad).\ndy, ddy : array_like, shape (T, D), optional\n"
      "    Velocities (units/s) and accelerations (units/s^2); finite differences when None.\n\n"
      "Raises\n------\nValueError\n    Bad parameters, a bad demonstration or a wrong shape, "
      "named.")
      .def(
          "__init__",
          [](DiscreteDmp* self, const DmpParameters& p, ArrayLike t, ArrayLike y, ArrayLike dy,
             ArrayLike ddy) { new (self) DiscreteDmp(p, position_demo(t, y, dy, ddy)); },
          nb::arg("parameters"), nb::arg("t"), nb::arg("y"), nb::arg("dy") = nb::none(),
          nb::arg("ddy") = nb::none())
      .def_static(
          "from_weights",
          [](const DmpParameters& p, ArrayLike weights, ArrayLike start, ArrayLike goal,
             ArrayLike start_velocity, double duration) {
            const Input w(weights, "weights", "(N, D)", {p.n_basis, -1});
            const long d = w.size(1);
            return DiscreteDmp(p, w.matrix(), Input(start, "start", "(D,)", {d}).vector(),
                               Input(goal, "goal", "(D,)", {d}).vector(),
                               Input(start_velocity, "start_velocity", "(D,)", {d}).vector(),
                               duration);
          },
          nb::arg("parameters"), nb::arg("weights"), nb::arg("start"), nb::arg("goal"),
          nb::arg("start_velocity"), nb::arg("duration"),
          "A model from known weights (N, D) and the demonstration's start, goal, start velocity "
          "(D,) and duration T (s).")
      .def_prop_ro("dimensions", &DiscreteDmp::dimensions, "D")
      .def_prop_ro("parameters", &DiscreteDmp::parameters, "DmpParameters as given")
      .def_prop_ro(
          "weights", [](const DiscreteDmp& d) { return matrix_array(d.forcing().weights()); },
          nb::rv_policy::automatic, "w, shape (N, D): the learned forcing term's weights.")
      .def_prop_ro("demo_duration", &DiscreteDmp::demo_duration, "T (s)")
      .def_prop_ro(
          "demo_start", [](const DiscreteDmp& d) { return to_array(d.demo_start()); },
          nb::rv_policy::automatic, "y_0 of the demonstration, shape (D,)")
      .def_prop_ro(
          "demo_goal", [](const DiscreteDmp& d) { return to_array(d.demo_goal()); },
          nb::rv_policy::automatic, "y_T of the demonstration, shape (D,)")
      .def_prop_ro(
          "demo_start_velocity",
          [](const DiscreteDmp& d) { return to_array(d.demo_start_velocity()); },
          nb::rv_policy::automatic, "dy/dt at t = 0 of the demonstration, shape (D,), units/s");

  nb::class_<DiscreteDmpRollout>(
      m, "DiscreteDmpRollout",
      "One rollout of a DiscreteDmp: the state (y, dy/dt, x, t), the goal and tau. Keeps the "
      "model alive.\n\nParameters\n----------\ndmp : DiscreteDmp\ntime_scale : float\n    "
      "tau = time_scale * T, > 0.")
      .def(nb::init<const DiscreteDmp&, double>(), nb::arg("dmp"), nb::arg("time_scale") = 1.0,
           nb::keep_alive<1, 2>())
      .def(
          "reset",
          [](DiscreteDmpRollout& r, ArrayLike y0, ArrayLike dy0) {
            const int d = r.dimensions();
            r.reset(finite_vector(y0, "y0", d, "(D,)"), finite_vector(dy0, "dy0", d, "(D,)"));
          },
          nb::arg("y0"), nb::arg("dy0"),
          "Restarts at phase 1, t = 0 from y0 (D,) with velocity dy0 (D,) (units/s).")
      .def(
          "resume",
          [](DiscreteDmpRollout& r, double t, ArrayLike y, ArrayLike dy) {
            check_resume_time(t);
            const int d = r.dimensions();
            r.resume(t, finite_vector(y, "y", d, "(D,)"), finite_vector(dy, "dy", d, "(D,)"));
          },
          nb::arg("t"), nb::arg("y"), nb::arg("dy"),
          "Re-enters the motion at DMP time t (s) from y with velocity dy, keeping goal and tau.")
      .def(
          "set_goal",
          [](DiscreteDmpRollout& r, ArrayLike goal) {
            r.set_goal(finite_vector(goal, "goal", r.dimensions(), "(D,)"));
          },
          nb::arg("goal"), "A new goal g, shape (D,), also during a rollout.")
      .def(
          "set_time_scale",
          [](DiscreteDmpRollout& r, double s) {
            check_time_scale(s);
            r.set_time_scale(s);
          },
          nb::arg("time_scale"), "tau = time_scale * T from now on; dy/dt is kept.")
      .def(
          "step",
          [](DiscreteDmpRollout& r, double dt, ArrayLike coupling) {
            check_step(dt);
            if (coupling.is_none()) {
              r.step(dt);
            } else {
              r.step(dt, finite_vector(coupling, "coupling", r.dimensions(), "(D,)"));
            }
          },
          nb::arg("dt"), nb::arg("coupling") = nb::none(),
          "Advances by dt (s), the coupling C (D,) held over the step (None: 0).")
      .def(
          "run",
          [](DiscreteDmpRollout& r, double dt, long steps, const std::vector<Obstacle>& obstacles,
             ProgressMonitor* monitor) { return run_discrete(r, dt, steps, obstacles, monitor); },
          nb::arg("dt"), nb::arg("steps"), nb::arg("obstacles") = std::vector<Obstacle>(),
          nb::arg("monitor") = nb::none(),
          "The whole rollout in one call, as dmp-rollout integrates it: rows k = 0..steps at t = "
          "k dt; before each step the summed coupling of the obstacles (where they are, at y and "
          "dy/dt), held over the step; moving obstacles advanced by dt after it.\n\n"
          "Parameters\n----------\ndt : float\n    s, > 0.\nsteps : int\n    1 <= steps <= 1e7.\n"
          "obstacles : list of Obstacle\n    Of D dimensions each (copied: the caller's do not "
          "move).\nmonitor : ProgressMonitor, optional\n    Updated at every row.\n\n"
          "Returns\n-------\ndict\n    ``t`` (steps+1,) s; ``y`` (steps+1, D); ``dy`` (steps+1, "
          "D) units/s.\n\nRaises\n------\nValueError\n    Bad arguments.\nRuntimeError\n    "
          "The state stopped being finite.")
      .def_prop_ro("dimensions", &DiscreteDmpRollout::dimensions, "D")
      .def_prop_ro(
          "position", [](const DiscreteDmpRollout& r) { return to_array(r.position()); },
          nb::rv_policy::automatic, "y, shape (D,)")
      .def_prop_ro(
          "velocity", [](const DiscreteDmpRollout& r) { return to_array(r.velocity()); },
          nb::rv_policy::automatic, "dy/dt = z / tau, shape (D,), units/s")
      .def_prop_ro(
          "acceleration", [](const DiscreteDmpRollout& r) { return to_array(r.acceleration()); },
          nb::rv_policy::automatic, "d2y/dt2 of the last sub-step, shape (D,), units/s^2")
      .def_prop_ro(
          "goal", [](const DiscreteDmpRollout& r) { return to_array(r.goal()); },
          nb::rv_policy::automatic, "g, shape (D,)")
      .def_prop_ro(
          "start", [](const DiscreteDmpRollout& r) { return to_array(r.start()); },
          nb::rv_policy::automatic, "y0, shape (D,)")
      .def_prop_ro("phase", &DiscreteDmpRollout::phase, "x, 1 at reset")
      .def_prop_ro("time", &DiscreteDmpRollout::time, "s since reset")
      .def_prop_ro("tau", &DiscreteDmpRollout::tau, "s, time_scale * T");

  // ---- quaternion DMP
  nb::class_<QuaternionDmp>(
      m, "QuaternionDmp",
      "An orientation DMP on unit quaternions (report 2.4-2.7; Ude 2014).\n\n"
      "Parameters\n----------\nparameters : DmpParameters\nt : array_like, shape (T,)\n    s.\n"
      "q : array_like, shape (T, 4)\n    Unit quaternions [w, x, y, z] (world frame).\n"
      "omega, domega : array_like, shape (T, 3), optional\n    rad/s and rad/s^2, world "
      "frame; finite differences when None.\n\nRaises\n------\nValueError")
      .def(
          "__init__",
          [](QuaternionDmp* self, const DmpParameters& p, ArrayLike t, ArrayLike q, ArrayLike omega,
             ArrayLike domega) {
            new (self) QuaternionDmp(p, orientation_demo(t, q, omega, domega));
          },
          nb::arg("parameters"), nb::arg("t"), nb::arg("q"), nb::arg("omega") = nb::none(),
          nb::arg("domega") = nb::none())
      .def_prop_ro("parameters", &QuaternionDmp::parameters, "DmpParameters as given")
      .def_prop_ro(
          "weights", [](const QuaternionDmp& d) { return matrix_array(d.forcing().weights()); },
          nb::rv_policy::automatic, "shape (N, 3)")
      .def_prop_ro("demo_duration", &QuaternionDmp::demo_duration, "T (s)")
      .def_prop_ro(
          "demo_start", [](const QuaternionDmp& d) { return to_array(d.demo_start()); },
          nb::rv_policy::automatic, "q_0, shape (4,) [w, x, y, z]")
      .def_prop_ro(
          "demo_goal", [](const QuaternionDmp& d) { return to_array(d.demo_goal()); },
          nb::rv_policy::automatic, "q_T, shape (4,) [w, x, y, z]")
      .def_prop_ro(
          "demo_start_velocity",
          [](const QuaternionDmp& d) { return to_array(Eigen::VectorXd(d.demo_start_velocity())); },
          nb::rv_policy::automatic, "omega at t = 0, shape (3,), rad/s");

  nb::class_<QuaternionDmpRollout>(m, "QuaternionDmpRollout",
                                   "One rollout of a QuaternionDmp (keeps the model alive).")
      .def(nb::init<const QuaternionDmp&, double>(), nb::arg("dmp"), nb::arg("time_scale") = 1.0,
           nb::keep_alive<1, 2>())
      .def(
          "reset",
          [](QuaternionDmpRollout& r, ArrayLike q0, ArrayLike omega0) {
            r.reset(unit_quaternion(q0, "q0"), finite_vector(omega0, "omega0", 3, "(3,)"));
          },
          nb::arg("q0"), nb::arg("omega0"),
          "Restarts at phase 1 from q0 (4,) [w, x, y, z] with angular velocity omega0 (3,) "
          "rad/s.")
      .def(
          "resume",
          [](QuaternionDmpRollout& r, double t, ArrayLike q, ArrayLike omega) {
            check_resume_time(t);
            r.resume(t, unit_quaternion(q, "q"), finite_vector(omega, "omega", 3, "(3,)"));
          },
          nb::arg("t"), nb::arg("q"), nb::arg("omega"), "Re-enters at DMP time t (s).")
      .def(
          "set_goal",
          [](QuaternionDmpRollout& r, ArrayLike goal) {
            r.set_goal(unit_quaternion(goal, "goal"));
          },
          nb::arg("goal"), "A new goal orientation (4,) [w, x, y, z].")
      .def(
          "set_time_scale",
          [](QuaternionDmpRollout& r, double s) {
            check_time_scale(s);
            r.set_time_scale(s);
          },
          nb::arg("time_scale"), "tau = time_scale * T from now on.")
      .def(
          "step",
          [](QuaternionDmpRollout& r, double dt, ArrayLike coupling) {
            check_step(dt);
            const Eigen::Vector3d c =
                coupling.is_none()
                    ? Eigen::Vector3d::Zero()
                    : Eigen::Vector3d(finite_vector(coupling, "coupling", 3, "(3,)"));
            r.step(dt, c);
          },
          nb::arg("dt"), nb::arg("coupling") = nb::none(),
          "Advances by dt (s); coupling (3,) an angular acceleration term (None: 0).")
      .def("run", &run_quaternion, nb::arg("dt"), nb::arg("steps"),
           "The whole rollout: dict ``t`` (steps+1,) s, ``q`` (steps+1, 4) [w, x, y, z], "
           "``omega`` (steps+1, 3) rad/s.")
      .def_prop_ro(
          "orientation", [](const QuaternionDmpRollout& r) { return to_array(r.orientation()); },
          nb::rv_policy::automatic, "q, shape (4,) [w, x, y, z]")
      .def_prop_ro(
          "angular_velocity",
          [](const QuaternionDmpRollout& r) {
            return to_array(Eigen::VectorXd(r.angular_velocity()));
          },
          nb::rv_policy::automatic, "omega, shape (3,), rad/s, world frame")
      .def_prop_ro(
          "goal", [](const QuaternionDmpRollout& r) { return to_array(r.goal()); },
          nb::rv_policy::automatic, "g, shape (4,) [w, x, y, z]")
      .def_prop_ro("phase", &QuaternionDmpRollout::phase, "x")
      .def_prop_ro("time", &QuaternionDmpRollout::time, "s")
      .def_prop_ro("tau", &QuaternionDmpRollout::tau, "s");

  // ---- 6-DOF DMP
  nb::class_<PoseDmp>(
      m, "PoseDmp",
      "A 6-DOF DMP: a 3-D position DMP (m) and a quaternion DMP on one phase (report 2.3).\n\n"
      "Parameters\n----------\nparameters : DmpParameters\nt : array_like, shape (T,)\n    s, "
      "the times of both parts.\nposition : array_like, shape (T, 3)\n    m.\nq : array_like, "
      "shape (T, 4)\n    [w, x, y, z].\n\nRaises\n------\nValueError")
      .def(
          "__init__",
          [](PoseDmp* self, const DmpParameters& p, ArrayLike t, ArrayLike position, ArrayLike q) {
            Trajectory pos = position_demo(t, position, nb::none(), nb::none());
            if (pos.dimensions() != 3) {
              fail("position: expected shape (T, 3), got " + std::to_string(pos.dimensions()) +
                   " columns");
            }
            new (self) PoseDmp(p, pos, orientation_demo(t, q, nb::none(), nb::none()));
          },
          nb::arg("parameters"), nb::arg("t"), nb::arg("position"), nb::arg("q"))
      .def_static(
          "from_demonstrations",
          [](const DmpParameters& p, nb::dict position, nb::dict orientation) {
            auto get = [](nb::dict d, const char* key) -> nb::handle {
              return d.contains(key) ? nb::handle(d[key]) : nb::handle(nb::none());
            };
            Trajectory pos = position_demo(get(position, "t"), get(position, "y"),
                                           get(position, "dy"), get(position, "ddy"));
            OrientationTrajectory ori =
                orientation_demo(get(orientation, "t"), get(orientation, "q"),
                                 get(orientation, "omega"), get(orientation, "domega"));
            return PoseDmp(p, pos, ori);
          },
          nb::arg("parameters"), nb::arg("position"), nb::arg("orientation"),
          "From two demonstrations as dicts: position ``t``, ``y`` (T, 3), optional ``dy``, "
          "``ddy``; orientation ``t``, ``q`` (T, 4), optional ``omega``, ``domega``.")
      .def_prop_ro("position", &PoseDmp::position, nb::rv_policy::reference_internal,
                   "The position part, a DiscreteDmp.")
      .def_prop_ro("orientation", &PoseDmp::orientation, nb::rv_policy::reference_internal,
                   "The orientation part, a QuaternionDmp.")
      .def_prop_ro("demo_duration", &PoseDmp::demo_duration, "T (s)");

  nb::class_<PoseDmpRollout>(m, "PoseDmpRollout",
                             "One rollout of a PoseDmp (keeps the model alive).")
      .def(nb::init<const PoseDmp&, double>(), nb::arg("dmp"), nb::arg("time_scale") = 1.0,
           nb::keep_alive<1, 2>())
      .def(
          "reset",
          [](PoseDmpRollout& r, ArrayLike p0, ArrayLike v0, ArrayLike q0, ArrayLike omega0) {
            r.reset(finite_vector(p0, "p0", 3, "(3,)"), finite_vector(v0, "v0", 3, "(3,)"),
                    unit_quaternion(q0, "q0"), finite_vector(omega0, "omega0", 3, "(3,)"));
          },
          nb::arg("p0"), nb::arg("v0"), nb::arg("q0"), nb::arg("omega0"),
          "Restarts from position p0 (3,) m, velocity v0 (3,) m/s, orientation q0 (4,) and "
          "angular velocity omega0 (3,) rad/s.")
      .def(
          "set_goal",
          [](PoseDmpRollout& r, ArrayLike position, ArrayLike orientation) {
            r.set_goal(finite_vector(position, "position", 3, "(3,)"),
                       unit_quaternion(orientation, "orientation"));
          },
          nb::arg("position"), nb::arg("orientation"),
          "New goals: position (3,) m and orientation (4,) [w, x, y, z].")
      .def(
          "set_time_scale",
          [](PoseDmpRollout& r, double s) {
            check_time_scale(s);
            r.set_time_scale(s);
          },
          nb::arg("time_scale"), "tau = time_scale * T for both parts.")
      .def(
          "step",
          [](PoseDmpRollout& r, double dt, ArrayLike cp, ArrayLike co) {
            check_step(dt);
            const Eigen::Vector3d p =
                cp.is_none() ? Eigen::Vector3d::Zero()
                             : Eigen::Vector3d(finite_vector(cp, "coupling_position", 3, "(3,)"));
            const Eigen::Vector3d o =
                co.is_none()
                    ? Eigen::Vector3d::Zero()
                    : Eigen::Vector3d(finite_vector(co, "coupling_orientation", 3, "(3,)"));
            r.step(dt, p, o);
          },
          nb::arg("dt"), nb::arg("coupling_position") = nb::none(),
          nb::arg("coupling_orientation") = nb::none(),
          "Advances both parts by dt (s) with the couplings (3,) (None: 0).")
      .def(
          "run",
          [](PoseDmpRollout& r, double dt, long steps, const std::vector<Obstacle>& obstacles,
             ProgressMonitor* monitor) { return run_pose(r, dt, steps, obstacles, monitor); },
          nb::arg("dt"), nb::arg("steps"), nb::arg("obstacles") = std::vector<Obstacle>(),
          nb::arg("monitor") = nb::none(),
          "The whole rollout (see DiscreteDmpRollout.run; obstacles act on the position): dict "
          "``t``, ``y`` (steps+1, 3) m, ``dy`` m/s, ``q`` (steps+1, 4), ``omega`` (steps+1, 3) "
          "rad/s.")
      .def_prop_ro(
          "position", [](const PoseDmpRollout& r) { return to_array(r.position().position()); },
          nb::rv_policy::automatic, "y, shape (3,), m")
      .def_prop_ro(
          "velocity", [](const PoseDmpRollout& r) { return to_array(r.position().velocity()); },
          nb::rv_policy::automatic, "dy/dt, shape (3,), m/s")
      .def_prop_ro(
          "orientation",
          [](const PoseDmpRollout& r) { return to_array(r.orientation().orientation()); },
          nb::rv_policy::automatic, "q, shape (4,) [w, x, y, z]")
      .def_prop_ro(
          "angular_velocity",
          [](const PoseDmpRollout& r) {
            return to_array(Eigen::VectorXd(r.orientation().angular_velocity()));
          },
          nb::rv_policy::automatic, "omega, shape (3,), rad/s")
      .def_prop_ro(
          "goal_position", [](const PoseDmpRollout& r) { return to_array(r.position().goal()); },
          nb::rv_policy::automatic, "shape (3,), m")
      .def_prop_ro(
          "goal_orientation",
          [](const PoseDmpRollout& r) { return to_array(r.orientation().goal()); },
          nb::rv_policy::automatic, "shape (4,)")
      .def_prop_ro("phase", &PoseDmpRollout::phase, "x, shared")
      .def_prop_ro("time", &PoseDmpRollout::time, "s")
      .def_prop_ro("tau", &PoseDmpRollout::tau, "s");

  // ---- rhythmic DMP
  nb::class_<RhythmicParameters>(
      m, "RhythmicParameters",
      "The parameters of a rhythmic DMP (config/README.md, ``dmp`` with ``type: rhythmic``; "
      "EQUATIONS.md, \"Rhythmic DMPs\").\n\n"
      "Parameters\n----------\nalpha_z : float\n    Spring gain (1/s, scaled by tau), > 0.\n"
      "beta_z : float\n    Damping gain; NaN (the default): alpha_z / 4, critical damping.\n"
      "n_basis : int\n    N von Mises basis functions on the phase, 2 <= N <= 1000.\n"
      "basis_width : float\n    h of every basis function exp(h (cos(phi - c_i) - 1)) "
      "(1/rad^2); NaN (the default): 2.5 N.\nregression : Regression\n"
      "regularization : float\n    Ridge on the normal equations, relative to their largest "
      "diagonal entry, >= 0.\nsubsteps : int\n    Integration sub-steps per step(dt), >= 1.\n"
      "retarget_gain : float\n    alpha_g of the critically damped filters that move the anchor "
      "and the amplitude to new values, > 0 (2: 95 % of a change within 0.37 period).\n\n"
      "Raises\n------\nValueError\n    A parameter out of its range, named with its value and "
      "the range.")
      .def(
          "__init__",
          [](RhythmicParameters* p, double alpha_z, double beta_z, int n_basis, double basis_width,
             Regression regression, double regularization, int substeps, double retarget_gain) {
            new (p) RhythmicParameters();
            p->alpha_z = alpha_z;
            p->beta_z = beta_z;
            p->n_basis = n_basis;
            p->basis_width = basis_width;
            p->regression = regression;
            p->regularization = regularization;
            p->substeps = substeps;
            p->retarget_gain = retarget_gain;
            p->validate();
          },
          nb::kw_only(), nb::arg("alpha_z") = 25.0,
          nb::arg("beta_z") = std::numeric_limits<double>::quiet_NaN(), nb::arg("n_basis") = 50,
          nb::arg("basis_width") = std::numeric_limits<double>::quiet_NaN(),
          nb::arg("regression") = Regression::kLeastSquares, nb::arg("regularization") = 1e-9,
          nb::arg("substeps") = 1, nb::arg("retarget_gain") = 2.0)
      .def_rw("alpha_z", &RhythmicParameters::alpha_z, "spring gain (1/s scaled by tau)")
      .def_rw("beta_z", &RhythmicParameters::beta_z, "damping gain; NaN: alpha_z / 4")
      .def_rw("n_basis", &RhythmicParameters::n_basis, "N von Mises basis functions")
      .def_rw("basis_width", &RhythmicParameters::basis_width, "h (1/rad^2); NaN: 2.5 N")
      .def_rw("regression", &RhythmicParameters::regression, "Regression")
      .def_rw("regularization", &RhythmicParameters::regularization, "relative ridge")
      .def_rw("substeps", &RhythmicParameters::substeps, "sub-steps per step")
      .def_rw("retarget_gain", &RhythmicParameters::retarget_gain,
              "alpha_g of the anchor and amplitude filters")
      .def_prop_ro("beta", &RhythmicParameters::beta, "beta_z as used (alpha_z / 4 when NaN).")
      .def_prop_ro("width", &RhythmicParameters::width, "h as used (2.5 N when NaN), 1/rad^2.")
      .def("validate", &RhythmicParameters::validate,
           "Raises ValueError naming the first bad parameter, its value and the range.")
      .def("__repr__", [](const RhythmicParameters& p) {
        std::ostringstream out;
        out << "RhythmicParameters(alpha_z=" << p.alpha_z << ", beta_z=" << p.beta()
            << ", n_basis=" << p.n_basis << ", basis_width=" << p.width()
            << ", substeps=" << p.substeps << ", retarget_gain=" << p.retarget_gain << ")";
        return out.str();
      });

  nb::class_<PeriodEstimate>(m, "PeriodEstimate",
                             "The period of a periodic signal and the autocorrelation there.")
      .def_ro("period", &PeriodEstimate::period, "s")
      .def_ro("correlation", &PeriodEstimate::correlation,
              "the normalised autocorrelation at that lag, <= 1")
      .def("__repr__", [](const PeriodEstimate& e) {
        std::ostringstream out;
        out.precision(17);
        out << "PeriodEstimate(period=" << e.period << ", correlation=" << e.correlation << ")";
        return out.str();
      });
  m.def(
      "estimate_period",
      [](ArrayLike t, ArrayLike y) {
        return estimate_period(position_demo(t, y, nb::none(), nb::none()));
      },
      nb::arg("t"), nb::arg("y"),
      "The period of a demonstration from its autocorrelation (EQUATIONS.md, \"Rhythmic DMPs\"), "
      "as RhythmicDmp estimates it when no period is given.\n\n"
      "Parameters\n----------\nt : array_like, shape (T,)\n    Sample times (s), strictly "
      "increasing.\ny : array_like, shape (T, D)\n    Positions, at least 1.5 periods (2 or more "
      "for a reliable estimate).\n\nReturns\n-------\nPeriodEstimate\n    ``period`` (s) and "
      "``correlation``.\n\nRaises\n------\nValueError\n    A bad demonstration or shape, or a "
      "signal that does not move or is not periodic (a correlation peak below 0.3).");

  nb::class_<RhythmicDmp>(
      m, "RhythmicDmp",
      "A rhythmic (periodic) DMP in D dimensions learned from a periodic demonstration (Ijspeert "
      "et al. 2013; EQUATIONS.md, \"Rhythmic DMPs\"): tau = period / (2 pi), the anchor g_demo "
      "the demonstration's mean over its whole periods, which the fit uses.\n\n"
      "Parameters\n----------\nparameters : RhythmicParameters\nt : array_like, shape (T,)\n    "
      "Sample times (s), strictly increasing, T >= 3.\ny : array_like, shape (T, D)\n    "
      "Positions (state units, e.g. m or rad).\ndy, ddy : array_like, shape (T, D), optional\n"
      "    Velocities (units/s) and accelerations (units/s^2); finite differences when None.\n"
      "period : float, optional\n    The demonstration's period (s), > 0 and at most its "
      "duration; NaN (the default): estimate_period(t, y).\n\n"
      "Raises\n------\nValueError\n    Bad parameters, a bad demonstration, period or shape, "
      "named.")
      .def(
          "__init__",
          [](RhythmicDmp* self, const RhythmicParameters& p, ArrayLike t, ArrayLike y, ArrayLike dy,
             ArrayLike ddy,
             double period) { new (self) RhythmicDmp(p, position_demo(t, y, dy, ddy), period); },
          nb::arg("parameters"), nb::arg("t"), nb::arg("y"), nb::arg("dy") = nb::none(),
          nb::arg("ddy") = nb::none(), nb::arg("period") = std::numeric_limits<double>::quiet_NaN())
      .def_prop_ro("dimensions", &RhythmicDmp::dimensions, "D")
      .def_prop_ro("parameters", &RhythmicDmp::parameters, "RhythmicParameters as given")
      .def_prop_ro(
          "weights", [](const RhythmicDmp& d) { return matrix_array(d.weights()); },
          nb::rv_policy::automatic, "w, shape (N, D): the learned forcing term's weights.")
      .def_prop_ro(
          "centers", [](const RhythmicDmp& d) { return to_array(d.centers()); },
          nb::rv_policy::automatic, "c_i = 2 pi (i - 1) / N, shape (N,), rad")
      .def_prop_ro("period", &RhythmicDmp::period, "s, the demonstration's (given or estimated)")
      .def_prop_ro("period_estimated", &RhythmicDmp::period_estimated,
                   "True when no period was given")
      .def_prop_ro("tau", &RhythmicDmp::tau, "s, period / (2 pi)")
      .def_prop_ro(
          "demo_anchor", [](const RhythmicDmp& d) { return to_array(d.demo_anchor()); },
          nb::rv_policy::automatic, "g_demo, the mean over the whole periods, shape (D,)")
      .def_prop_ro(
          "demo_start", [](const RhythmicDmp& d) { return to_array(d.demo_start()); },
          nb::rv_policy::automatic, "y(t_0) of the demonstration, shape (D,)")
      .def_prop_ro(
          "demo_start_velocity",
          [](const RhythmicDmp& d) { return to_array(d.demo_start_velocity()); },
          nb::rv_policy::automatic, "dy/dt at t_0 of the demonstration, shape (D,), units/s")
      .def(
          "forcing",
          [](const RhythmicDmp& d, double phi) {
            if (!std::isfinite(phi)) fail_value("phi", phi, "a finite number (rad)");
            Eigen::VectorXd psi(d.parameters().n_basis), f(d.dimensions());
            d.evaluate(phi, psi, f);
            return to_array(f);
          },
          nb::arg("phi"), "f(phi), shape (D,), with amplitude 1 at the phase phi (rad).");

  nb::class_<RhythmicDmpRollout>(
      m, "RhythmicDmpRollout",
      "One rollout of a RhythmicDmp: the state (y, dy/dt, phi, t), the anchor, the amplitude and "
      "tau. It starts at the demonstration's first sample, phase 0, anchor g_demo and amplitude "
      "1. Keeps the model alive.\n\nParameters\n----------\ndmp : RhythmicDmp\ntime_scale : "
      "float\n    tau = time_scale * period / (2 pi), > 0.")
      .def(nb::init<const RhythmicDmp&, double>(), nb::arg("dmp"), nb::arg("time_scale") = 1.0,
           nb::keep_alive<1, 2>())
      .def(
          "reset",
          [](RhythmicDmpRollout& r, ArrayLike y0, ArrayLike dy0, double phi) {
            const int d = r.dimensions();
            const Eigen::VectorXd y = finite_vector(y0, "y0", d, "(D,)");
            const Eigen::VectorXd dy = finite_vector(dy0, "dy0", d, "(D,)");
            if (!std::isfinite(phi)) fail_value("phi", phi, "a finite number (rad)");
            r.reset(y, dy, phi);
          },
          nb::arg("y0"), nb::arg("dy0"), nb::arg("phi") = 0.0,
          "Restarts at phase phi (rad), t = 0, from y0 (D,) with velocity dy0 (D,) (units/s); "
          "the anchor and the amplitude jump to their targets.")
      .def(
          "set_anchor",
          [](RhythmicDmpRollout& r, ArrayLike anchor) {
            r.set_anchor(finite_vector(anchor, "anchor", r.dimensions(), "(D,)"));
          },
          nb::arg("anchor"),
          "A new anchor g (D,), the centre of the oscillation, also during a rollout: the anchor "
          "used moves to it through a critically damped filter (RhythmicParameters.retarget_gain).")
      .def(
          "set_amplitude",
          [](RhythmicDmpRollout& r, ArrayLike amplitude) {
            nb::handle h = amplitude;
            if (nb::isinstance<nb::float_>(h) || nb::isinstance<nb::int_>(h)) {
              const double a = nb::cast<double>(h);
              if (!(std::isfinite(a) && a >= 0.0)) {
                fail_value("amplitude", a, "a finite number >= 0");
              }
              r.set_amplitude(a);
              return;
            }
            const Eigen::VectorXd a = finite_vector(h, "amplitude", r.dimensions(), "(D,)");
            if (a.minCoeff() < 0.0) fail("amplitude: expected values >= 0");
            r.set_amplitude(a);
          },
          nb::arg("amplitude"),
          "A new amplitude factor r (1: the demonstration's oscillation), a number for every "
          "dimension or (D,), each finite and >= 0; filtered like the anchor.")
      .def(
          "set_time_scale",
          [](RhythmicDmpRollout& r, double s) {
            check_time_scale(s);
            r.set_time_scale(s);
          },
          nb::arg("time_scale"), "tau = time_scale * period / (2 pi) from now on; dy/dt is kept.")
      .def(
          "step",
          [](RhythmicDmpRollout& r, double dt, ArrayLike coupling) {
            check_step(dt);
            if (coupling.is_none()) {
              r.step(dt);
            } else {
              r.step(dt, finite_vector(coupling, "coupling", r.dimensions(), "(D,)"));
            }
          },
          nb::arg("dt"), nb::arg("coupling") = nb::none(),
          "Advances by dt (s), the coupling C (D,) held over the step (None: 0).")
      .def(
          "run",
          [](RhythmicDmpRollout& r, double dt, long steps, const std::vector<Obstacle>& obstacles,
             ProgressMonitor* monitor) { return run_rhythmic(r, dt, steps, obstacles, monitor); },
          nb::arg("dt"), nb::arg("steps"), nb::arg("obstacles") = std::vector<Obstacle>(),
          nb::arg("monitor") = nb::none(),
          "The whole rollout in one call, as dmp-rollout integrates it (see "
          "DiscreteDmpRollout.run; the monitor's goal is the anchor).\n\n"
          "Parameters\n----------\ndt : float\n    s, > 0.\nsteps : int\n    1 <= steps <= 1e7.\n"
          "obstacles : list of Obstacle\n    Of D dimensions each (copied: the caller's do not "
          "move).\nmonitor : ProgressMonitor, optional\n    Updated at every row.\n\n"
          "Returns\n-------\ndict\n    ``t`` (steps+1,) s; ``y`` (steps+1, D); ``dy`` (steps+1, "
          "D) units/s; ``phase`` (steps+1,) rad in [0, 2 pi).\n\nRaises\n------\nValueError\n"
          "    Bad arguments.\nRuntimeError\n    The state stopped being finite.")
      .def_prop_ro("dimensions", &RhythmicDmpRollout::dimensions, "D")
      .def_prop_ro(
          "position", [](const RhythmicDmpRollout& r) { return to_array(r.position()); },
          nb::rv_policy::automatic, "y, shape (D,)")
      .def_prop_ro(
          "velocity", [](const RhythmicDmpRollout& r) { return to_array(r.velocity()); },
          nb::rv_policy::automatic, "dy/dt = z / tau, shape (D,), units/s")
      .def_prop_ro(
          "acceleration", [](const RhythmicDmpRollout& r) { return to_array(r.acceleration()); },
          nb::rv_policy::automatic, "d2y/dt2 of the last sub-step, shape (D,), units/s^2")
      .def_prop_ro(
          "anchor", [](const RhythmicDmpRollout& r) { return to_array(r.anchor()); },
          nb::rv_policy::automatic, "g as used now (filtered), shape (D,)")
      .def_prop_ro(
          "anchor_target", [](const RhythmicDmpRollout& r) { return to_array(r.anchor_target()); },
          nb::rv_policy::automatic, "g as set, shape (D,)")
      .def_prop_ro(
          "amplitude", [](const RhythmicDmpRollout& r) { return to_array(r.amplitude()); },
          nb::rv_policy::automatic, "r as used now (filtered), shape (D,)")
      .def_prop_ro(
          "amplitude_target",
          [](const RhythmicDmpRollout& r) { return to_array(r.amplitude_target()); },
          nb::rv_policy::automatic, "r as set, shape (D,)")
      .def_prop_ro("phase", &RhythmicDmpRollout::phase, "phi in [0, 2 pi), rad")
      .def_prop_ro("cycles", &RhythmicDmpRollout::cycles, "whole and partial cycles since reset")
      .def_prop_ro("time", &RhythmicDmpRollout::time, "s since reset")
      .def_prop_ro("tau", &RhythmicDmpRollout::tau, "s, time_scale * period / (2 pi)")
      .def_prop_ro("period", &RhythmicDmpRollout::period, "s, 2 pi tau");

  // ---- quaternion maps and generators
  m.def(
      "quaternion_log",
      [](ArrayLike q) {
        return to_array(Eigen::VectorXd(quaternion_log(Input(q, "q", "(4,)", {4}).quaternion())));
      },
      nb::arg("q"), "log(q), shape (3,) (rad/2), of q (4,) [w, x, y, z] (report eq. 2.6).");
  m.def(
      "quaternion_exp",
      [](ArrayLike r) {
        return to_array(quaternion_exp(Eigen::Vector3d(Input(r, "r", "(3,)", {3}).vector())));
      },
      nb::arg("r"), "exp(r), shape (4,) [w, x, y, z], the inverse of quaternion_log.");
  m.def(
      "rotation_error",
      [](ArrayLike to, ArrayLike from) {
        return to_array(Eigen::VectorXd(
            rotation_error(unit_quaternion(to, "to"), unit_quaternion(from, "from_"))));
      },
      nb::arg("to"), nb::arg("from_"),
      "The rotation vector (rad, world frame, shape (3,)) from `from_` to `to` on the shortest "
      "rotation.");
  m.def(
      "angle_between",
      [](ArrayLike a, ArrayLike b) {
        return angle_between(unit_quaternion(a, "a"), unit_quaternion(b, "b"));
      },
      nb::arg("a"), nb::arg("b"), "The angle (rad, [0, pi]) between two orientations.");
  m.def(
      "slerp",
      [](ArrayLike q0, ArrayLike q1, double s) {
        return to_array(slerp(unit_quaternion(q0, "q0"), unit_quaternion(q1, "q1"), s));
      },
      nb::arg("q0"), nb::arg("q1"), nb::arg("s"),
      "q0 (q0^-1 q1)^s on the shortest rotation (report eq. 2.8), shape (4,).");
  m.def(
      "min_accel_trajectory",
      [](ArrayLike start, ArrayLike goal, ArrayLike v0, ArrayLike v1, double duration, double dt) {
        const Input s(start, "start", "(D,)", {-1});
        const long d = s.size(0);
        return position_dict(
            min_accel_trajectory(s.vector(), Input(goal, "goal", "(D,)", {d}).vector(),
                                 Input(v0, "start_velocity", "(D,)", {d}).vector(),
                                 Input(v1, "goal_velocity", "(D,)", {d}).vector(), duration, dt));
      },
      nb::arg("start"), nb::arg("goal"), nb::arg("start_velocity"), nb::arg("goal_velocity"),
      nb::arg("duration"), nb::arg("dt"),
      "The cubic demonstration of report eq. 2.2 per dimension: dict ``t`` (T,) s, ``y``, "
      "``dy``, ``ddy`` (T, D), sampled every dt s over [0, duration].");
  m.def(
      "slerp_trajectory",
      [](ArrayLike q0, ArrayLike q1, double duration, double dt, bool cubic) {
        return orientation_dict(
            slerp_trajectory(unit_quaternion(q0, "q0"), unit_quaternion(q1, "q1"), duration, dt,
                             cubic ? SlerpTimeLaw::kCubic : SlerpTimeLaw::kLinear));
      },
      nb::arg("q0"), nb::arg("q1"), nb::arg("duration"), nb::arg("dt"), nb::arg("cubic") = false,
      "SLERP from q0 to q1: dict ``t`` (T,), ``q`` (T, 4), ``omega``, ``domega`` (T, 3).");
}

}  // namespace dmpfield::python
