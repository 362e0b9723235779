// SPDX-License-Identifier: BSD-3-Clause
// Obstacles, their fields and coupling terms (coupling/obstacle_field.hpp) and the stall outcome
// (coupling/progress.hpp).
#include <cmath>
#include <string>
#include <vector>

#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include "arrays.hpp"
#include "bindings.hpp"
#include "dmpfield/coupling/obstacle_field.hpp"
#include "dmpfield/coupling/progress.hpp"

namespace dmpfield::python {

namespace {

FieldVector field_vector(nb::handle value, const char* name) {
  const Input v(value, name, "(n,), 1 <= n <= 6", {-1});
  if (v.size(0) < 1 || v.size(0) > kMaxFieldDimension) {
    fail(std::string(name) + ": expected shape (n,) with 1 <= n <= 6, got " +
         std::to_string(v.size(0)) + " entries");
  }
  FieldVector out(v.size(0));
  for (long i = 0; i < v.size(0); ++i) out[i] = v(i);
  return out;
}

// x (and v, C) of the obstacle's dimension.
Eigen::VectorXd point(nb::handle value, const char* name, const Obstacle& o) {
  const Input v(value, name, "(n,), n = the obstacle's dimension", {o.position.size()});
  return v.vector();
}

// The Obstacle's scalar parameter of that name (lambda or lambda_), null for none.
// The gain of the keyword `name` (obstacle_gains(); lambda_ for Python's keyword lambda).
double Obstacle::*scalar_parameter(const std::string& name) {
  return obstacle_gain(name == "lambda_" ? "lambda" : name.c_str());
}

// A 3-vector argument, finite.
Eigen::Vector3d vector3(nb::handle value, const char* name) {
  const Input v(value, name, "(3,)", {3});
  return {v(0), v(1), v(2)};
}

// The shape keyword: a ShapeKind or its name ("sphere", "box", "capsule", "plane").
ShapeKind shape_kind(nb::handle value) {
  if (nb::isinstance<ShapeKind>(value)) return nb::cast<ShapeKind>(value);
  if (nb::isinstance<nb::str>(value)) {
    const std::string name = nb::cast<std::string>(value);
    for (const ShapeKind kind :
         {ShapeKind::kSphere, ShapeKind::kBox, ShapeKind::kCapsule, ShapeKind::kPlane}) {
      if (name == to_string(kind)) return kind;
    }
    fail("shape = '" + name + "': expected 'sphere', 'box', 'capsule' or 'plane'");
  }
  fail("shape: expected a ShapeKind or one of 'sphere', 'box', 'capsule', 'plane'");
}

// The rotation keyword, a (3, 3) matrix (local to world; Obstacle::validate checks it).
Eigen::Matrix3d rotation_matrix(nb::handle value) {
  const Input m(value, "rotation", "(3, 3)", {3, 3});
  Eigen::Matrix3d r;
  for (long i = 0; i < 3; ++i) {
    for (long j = 0; j < 3; ++j) r(i, j) = m(i, j);
  }
  return r;
}

// URDF roll-pitch-yaw (rad), as the configuration's rpy: R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d rpy_matrix(nb::handle value) {
  const Eigen::Vector3d rpy = vector3(value, "rpy");
  if (!rpy.allFinite()) fail("rpy: expected 3 finite angles (rad)");
  return rotation_of_rpy(rpy[0], rpy[1], rpy[2]);
}

Array matrix3_array(const Eigen::Matrix3d& m) {
  double* data = nullptr;
  Array out = new_array({3, 3}, &data);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) data[3 * i + j] = m(i, j);
  }
  return out;
}

void check_one(const Obstacle& o) {
  if (!o.is_valid()) o.validate();  // std::invalid_argument -> ValueError, the member named
}

}  // namespace

void check_obstacles(const std::vector<Obstacle>& obstacles, int dimension) {
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const std::string name = "obstacles[" + std::to_string(i) + "]";
    try {
      obstacles[i].validate();
    } catch (const std::invalid_argument& error) {
      fail(name + ": " + error.what());
    }
    if (obstacles[i].position.size() != dimension) {
      fail(name + ".position: expected " + std::to_string(dimension) +
           " entries (the DMP's dimensions), got " + std::to_string(obstacles[i].position.size()));
    }
  }
}

void bind_coupling(nb::module_& m) {
  nb::enum_<FieldType>(m, "FieldType",
                       "Which potential field or coupling method an obstacle applies "
                       "(include/dmpfield/EQUATIONS.md).")
      .value("static", FieldType::kStatic, "Khatib 1986: static potential, position only")
      .value("dynamic", FieldType::kDynamic,
             "Park, Hoffmann, Pastor and Schaal 2008: dynamic potential of the relative velocity")
      .value("steering", FieldType::kSteering,
             "Hoffmann, Pastor, Park and Schaal 2009: steering angle (not a gradient)")
      .value("volumetric", FieldType::kVolumetric,
             "Ginesi et al. 2019/2021: volumetric potentials on an ellipsoid")
      .value("modulation", FieldType::kModulation,
             "rotational modulation of the velocity (Khansari-Zadeh and Billard 2012; Huber, "
             "Billard and Slotine 2019)");

  nb::enum_<ShapeKind>(m, "ShapeKind",
                       "The solid of an obstacle (coupling/shapes.hpp): a core dilated by its "
                       "radius.")
      .value("sphere", ShapeKind::kSphere, "a point dilated by radius (any dimension)")
      .value("box", ShapeKind::kBox, "half_extents and rotation; radius rounds its edges (3-D)")
      .value("capsule", ShapeKind::kCapsule,
             "a segment along the local z of half_length, dilated by radius > 0 (3-D)")
      .value("plane", ShapeKind::kPlane,
             "the half-space below the plane through position with outward normal; radius moves "
             "it along the normal (3-D)");

  nb::class_<Obstacle>(m, "Obstacle",
                       "An obstacle (a sphere, ellipsoid or point in any dimension; a box, capsule "
                       "or plane in 3-D) and the parameters of its field.\n\n"
                       "Parameters\n----------\n"
                       "position : array_like, shape (n,)\n    Centre o, 1 <= n <= 6, in the units "
                       "of the DMP state (e.g. m); a plane's point.\n"
                       "velocity : array_like, shape (n,), optional\n    v_o, units/s; zeros "
                       "(a static obstacle) by default.\n"
                       "radius : float\n    r >= 0 (0: a point obstacle; a capsule's radius; a "
                       "box's rounding; a plane's offset along its normal).\n"
                       "field : FieldType\n    The field (default dynamic).\n"
                       "shape : ShapeKind or str, optional\n    'sphere' (default), 'box', "
                       "'capsule' or 'plane' (the last three need n = 3).\n"
                       "rotation : array_like, shape (3, 3), optional\n    Local to world "
                       "(box, capsule); or\n"
                       "rpy : array_like, shape (3,), optional\n    Roll, pitch, yaw (rad): "
                       "R = Rz(yaw) Ry(pitch) Rx(roll).\n"
                       "half_extents : array_like, shape (3,), optional\n    A box's, each > 0 "
                       "(m).\n"
                       "half_length : float, optional\n    A capsule's, >= 0 (m; its axis the "
                       "local z).\n"
                       "normal : array_like, shape (3,), optional\n    A plane's outward unit "
                       "normal.\n"
                       "**parameters\n    Any of the field parameters below by name (``lambda`` "
                       "or ``lambda_``).\n\n"
                       "Raises\n------\nValueError\n    A parameter out of its range, named with "
                       "its value and the range (Obstacle::validate).")
      .def(
          "__init__",
          [](Obstacle* self, ArrayLike position, ArrayLike velocity, double radius, FieldType field,
             nb::kwargs parameters) {
            new (self) Obstacle();
            self->position = field_vector(position, "position");
            self->velocity = velocity.is_none()
                                 ? FieldVector(FieldVector::Zero(self->position.size()))
                                 : field_vector(velocity, "velocity");
            self->radius = radius;
            self->field = field;
            bool rotated = false;
            for (auto [key, value] : parameters) {
              const std::string name = nb::cast<std::string>(key);
              if (name == "semi_axes") {
                if (!value.is_none()) self->semi_axes = field_vector(value, "semi_axes");
                continue;
              }
              if (name == "shape") {
                self->shape = shape_kind(value);
                continue;
              }
              if (name == "rotation" || name == "rpy") {
                if (rotated) fail("Obstacle: rotation and rpy given, expected one of them");
                rotated = true;
                self->rotation = name == "rpy" ? rpy_matrix(value) : rotation_matrix(value);
                continue;
              }
              if (name == "half_extents") {
                self->half_extents = vector3(value, "half_extents");
                continue;
              }
              if (name == "normal") {
                self->normal = vector3(value, "normal");
                continue;
              }
              if (name == "half_length") {
                self->half_length = nb::cast<double>(value);
                continue;
              }
              double Obstacle::*member = scalar_parameter(name);
              if (member == nullptr) fail("Obstacle: unknown parameter " + name);
              self->*member = nb::cast<double>(value);
            }
            self->validate();
          },
          nb::arg("position"), nb::arg("velocity") = nb::none(), nb::arg("radius") = 0.0,
          nb::arg("field") = FieldType::kDynamic, nb::arg("parameters"))
      .def_prop_rw(
          "position", [](const Obstacle& o) { return to_array(o.position); },
          [](Obstacle& o, ArrayLike v) { o.position = field_vector(v, "position"); },
          nb::rv_policy::automatic, "o, shape (n,): the centre, DMP state units (e.g. m).")
      .def_prop_rw(
          "velocity", [](const Obstacle& o) { return to_array(o.velocity); },
          [](Obstacle& o, ArrayLike v) { o.velocity = field_vector(v, "velocity"); },
          nb::rv_policy::automatic, "v_o, shape (n,): units/s, zeros for a static obstacle.")
      .def_prop_rw(
          "semi_axes",
          [](const Obstacle& o) -> nb::object {
            if (o.semi_axes.size() == 0) return nb::none();
            return nb::cast(to_array(o.semi_axes));
          },
          [](Obstacle& o, ArrayLike v) {
            if (v.is_none()) {
              o.semi_axes.resize(0);
            } else {
              o.semi_axes = field_vector(v, "semi_axes");
            }
          },
          nb::arg("value").none(), nb::rv_policy::automatic,
          "Ellipsoid semi-axes, shape (n,), each > 0 (volumetric only); None: the sphere of "
          "radius.")
      .def_rw("radius", &Obstacle::radius,
              "r >= 0, sphere radius (state units; 0: a point); a capsule's radius, a box's "
              "rounding, a plane's offset along its normal.")
      .def_rw("shape", &Obstacle::shape, "The ShapeKind (sphere by default).")
      .def_prop_rw(
          "rotation", [](const Obstacle& o) { return matrix3_array(o.rotation); },
          [](Obstacle& o, ArrayLike v) { o.rotation = rotation_matrix(v); },
          nb::rv_policy::automatic, "Box, capsule: local to world, shape (3, 3).")
      .def_prop_rw(
          "half_extents", [](const Obstacle& o) { return to_array(o.half_extents); },
          [](Obstacle& o, ArrayLike v) { o.half_extents = vector3(v, "half_extents"); },
          nb::rv_policy::automatic, "Box: half-extents, shape (3,), each > 0 (m).")
      .def_rw("half_length", &Obstacle::half_length,
              "Capsule: half length >= 0 (m) along its local z.")
      .def_prop_rw(
          "normal", [](const Obstacle& o) { return to_array(o.normal); },
          [](Obstacle& o, ArrayLike v) { o.normal = vector3(v, "normal"); },
          nb::rv_policy::automatic, "Plane: outward unit normal, shape (3,).")
      .def_rw("field", &Obstacle::field, "The FieldType.")
      .def_rw("lambda_", &Obstacle::lambda, "Dynamic field strength lambda >= 0 (eq. 3.3).")
      .def_rw("beta", &Obstacle::beta, "Dynamic field exponent beta >= 1 (eq. 3.3).")
      .def_rw("eta", &Obstacle::eta, "Static field gain eta >= 0 (eq. 3.1).")
      .def_rw("influence", &Obstacle::influence,
              "Static field influence radius p0 > min_distance (state units, eq. 3.1).")
      .def_rw("min_distance", &Obstacle::min_distance,
              "Saturation distance > 0 (state units): p is clamped to >= this.")
      .def_rw("gamma", &Obstacle::gamma, "Steering gain gamma >= 0 (s).")
      .def_rw("steering_beta", &Obstacle::steering_beta, "Steering angle decay beta >= 0 (1/rad).")
      .def_rw("steering_decay", &Obstacle::steering_decay,
              "Steering distance decay >= 0 (1/state unit; 0: Hoffmann's form).")
      .def_rw("volumetric_lambda", &Obstacle::volumetric_lambda,
              "Dynamic volumetric strength >= 0.")
      .def_rw("volumetric_beta", &Obstacle::volumetric_beta, "Dynamic volumetric exponent >= 1.")
      .def_rw("volumetric_eta", &Obstacle::volumetric_eta,
              "Dynamic volumetric exponent > 0 on the isopotential.")
      .def_rw("volumetric_gain", &Obstacle::volumetric_gain,
              "Static volumetric gain A >= 0 (0: no static part).")
      .def_rw("volumetric_decay", &Obstacle::volumetric_decay, "Static volumetric decay >= 0.")
      .def_rw("modulation_gain", &Obstacle::modulation_gain,
              "Modulation gain k > 0 with which z tracks the modulated velocity.")
      .def_rw("modulation_tau", &Obstacle::modulation_tau,
              "Modulation tau_m > 0 (s): the DMP's tau.")
      .def_rw("modulation_reach", &Obstacle::modulation_reach,
              "Modulation reach > 1.1: Gamma (centre distance / radius) where its influence "
              "ends.")
      .def("validate", &Obstacle::validate,
           "Raises ValueError naming the first parameter out of its range, its value and the "
           "range.")
      .def("is_valid", &Obstacle::is_valid, "True when validate() would not raise.")
      .def(
          "advance",
          [](Obstacle& o, double dt) {
            if (!std::isfinite(dt)) fail_value("dt", dt, "a finite number (s)");
            o.advance(dt);
          },
          nb::arg("dt"), "Moves the centre by velocity * dt (dt in s).")
      .def(
          "surface_distance",
          [](const Obstacle& o, ArrayLike x) {
            check_one(o);
            return surface_distance(o, point(x, "x", o));
          },
          nb::arg("x"),
          "|x - o| - r (state units), negative inside; a box's, capsule's or plane's signed "
          "distance.\n\nParameters\n----------\nx : "
          "array_like, shape (n,)\n    The point.")
      .def(
          "potential",
          [](const Obstacle& o, ArrayLike x, ArrayLike v) {
            check_one(o);
            return potential(o, point(x, "x", o), point(v, "v", o));
          },
          nb::arg("x"), nb::arg("v"),
          "The potential U at x for a point moving with velocity v (state units/s); 0 for "
          "steering and modulation.")
      .def(
          "coupling",
          [](const Obstacle& o, ArrayLike x, ArrayLike v) {
            check_one(o);
            Eigen::VectorXd C = Eigen::VectorXd::Zero(o.position.size());
            add_coupling(o, point(x, "x", o), point(v, "v", o), C);
            return to_array(C);
          },
          nb::arg("x"), nb::arg("v"),
          "This obstacle's coupling term C (shape (n,)) at position x moving with velocity v "
          "(dy/dt, state units/s): the term added to tau dz/dt (report eq. 3.2).")
      .def("__repr__", [](const Obstacle& o) {
        std::string text = "Obstacle(position=[";
        for (Eigen::Index i = 0; i < o.position.size(); ++i) {
          text += (i ? ", " : "") + std::to_string(o.position[i]);
        }
        text += "], radius=" + std::to_string(o.radius);
        if (o.shape != ShapeKind::kSphere) text += std::string(", shape=") + to_string(o.shape);
        return text + ", field=" + to_string(o.field) + ")";
      });

  m.def(
      "obstacle_coupling",
      [](const std::vector<Obstacle>& obstacles, ArrayLike x, ArrayLike v) {
        const Input xi(x, "x", "(n,)", {-1});
        const int n = static_cast<int>(xi.size(0));
        check_obstacles(obstacles, n);
        const Input vi(v, "v", "(n,), as x", {n});
        Eigen::VectorXd C(n);
        obstacle_coupling(obstacles.data(), static_cast<int>(obstacles.size()), xi.vector(),
                          vi.vector(), C);
        return to_array(C);
      },
      nb::arg("obstacles"), nb::arg("x"), nb::arg("v"),
      "The summed coupling term C of every obstacle (report eq. 3.9).\n\n"
      "Parameters\n----------\nobstacles : list of Obstacle\n    Each of n dimensions.\n"
      "x : array_like, shape (n,)\n    Position y (state units).\nv : array_like, shape (n,)\n"
      "    Velocity dy/dt (state units/s).\n\nReturns\n-------\nC : ndarray, shape (n,)");
  m.def(
      "min_surface_distance",
      [](const std::vector<Obstacle>& obstacles, ArrayLike x) {
        const Input xi(x, "x", "(n,)", {-1});
        check_obstacles(obstacles, static_cast<int>(xi.size(0)));
        return min_surface_distance(obstacles.data(), static_cast<int>(obstacles.size()),
                                    xi.vector());
      },
      nb::arg("obstacles"), nb::arg("x"),
      "The smallest surface distance (state units) from x, shape (n,), to the obstacles; "
      "+inf for none.");
  m.def(
      "nearest_obstacle",
      [](const std::vector<Obstacle>& obstacles, ArrayLike x) {
        const Input xi(x, "x", "(n,)", {-1});
        check_obstacles(obstacles, static_cast<int>(xi.size(0)));
        return nearest_obstacle(obstacles.data(), static_cast<int>(obstacles.size()), xi.vector());
      },
      nb::arg("obstacles"), nb::arg("x"),
      "Index of the obstacle nearest to x (by surface distance), -1 for none.");
  m.def(
      "volumetric_isopotential",
      [](const Obstacle& o, ArrayLike x) {
        check_one(o);
        return volumetric_isopotential(o, point(x, "x", o));
      },
      nb::arg("obstacle"), nb::arg("x"),
      "The ellipsoid's isopotential K(x) = |A^-1 (x - o)|^2 - 1: 0 on the surface, -1 at the "
      "centre; a box's superquadric, a capsule's or a plane's (include/dmpfield/EQUATIONS.md).");
  m.def(
      "modulation_gamma",
      [](const Obstacle& o, ArrayLike x) {
        check_one(o);
        return modulation_gamma(o, point(x, "x", o));
      },
      nb::arg("obstacle"), nb::arg("x"),
      "The modulation's Gamma >= 1 at x: |x - o| / r for a sphere, 1 + distance / R for a "
      "shape (R its reference size).");
  m.def(
      "head_on_escape",
      [](ArrayLike v) {
        const Input vi(v, "v", "(n,), 1 <= n <= 6", {-1});
        if (vi.size(0) < 1 || vi.size(0) > kMaxFieldDimension) {
          fail("v: expected shape (n,) with 1 <= n <= 6");
        }
        return to_array(head_on_escape(vi.vector()));
      },
      nb::arg("v"), "The unit sideways direction the steering field uses head-on, shape (n,).");

  nb::class_<ProgressSettings>(m, "ProgressSettings",
                               "Thresholds of the stall detector, each finite and > 0.")
      .def(
          "__init__",
          [](ProgressSettings* s, double stall_speed, double stall_time, double goal_tolerance) {
            new (s) ProgressSettings{stall_speed, stall_time, goal_tolerance};
            s->validate();
          },
          nb::arg("stall_speed") = 0.01, nb::arg("stall_time") = 0.5,
          nb::arg("goal_tolerance") = 0.01,
          "Parameters\n----------\nstall_speed : float\n    Position units/s.\nstall_time : "
          "float\n    s.\ngoal_tolerance : float\n    Position units.\n\nRaises\n------\n"
          "ValueError\n    A threshold that is not finite and > 0, named.")
      .def_rw("stall_speed", &ProgressSettings::stall_speed, "position units/s")
      .def_rw("stall_time", &ProgressSettings::stall_time, "s")
      .def_rw("goal_tolerance", &ProgressSettings::goal_tolerance, "position units")
      .def("validate", &ProgressSettings::validate, "ValueError naming a bad threshold.");

  nb::enum_<Outcome>(m, "Outcome", "What became of a motion with obstacles.")
      .value("reached", Outcome::kReached, "within goal_tolerance at the end, never inside")
      .value("stalled", Outcome::kStalled, "not reached, and a stall was detected")
      .value("collided", Outcome::kCollided, "some step was inside an obstacle")
      .value("timeout", Outcome::kTimeout, "neither: still moving at the end");

  nb::class_<OutcomeReport>(m, "OutcomeReport", "The outcome and where it happened.")
      .def_ro("outcome", &OutcomeReport::outcome, "The Outcome.")
      .def_ro("goal_blocked", &OutcomeReport::goal_blocked,
              "The stall is a goal inside an obstacle.")
      .def_ro("time", &OutcomeReport::time, "s")
      .def_prop_ro(
          "position", [](const OutcomeReport& r) { return to_array(r.position); },
          nb::rv_policy::automatic, "y then, shape (D,).")
      .def_ro("goal_distance", &OutcomeReport::goal_distance, "|y - g| then (position units)")
      .def_ro("obstacle", &OutcomeReport::obstacle, "Index of the nearest obstacle, -1 for none.")
      .def_ro("clearance", &OutcomeReport::clearance,
              "Its surface distance (position units), inf for none.");

  nb::class_<ProgressMonitor>(m, "ProgressMonitor",
                              "The stall detector of a rollout (coupling/progress.hpp): reached, "
                              "stalled, collided or timeout.")
      .def(
          "__init__",
          [](ProgressMonitor* self, const ProgressSettings& settings, int dimension) {
            new (self) ProgressMonitor(settings, dimension);
          },
          nb::arg("settings"), nb::arg("dimension"),
          "Parameters\n----------\nsettings : ProgressSettings\ndimension : int\n    D >= 1 of "
          "the position.\n\nRaises\n------\nValueError\n    Bad settings or dimension < 1.")
      .def(
          "update",
          [](ProgressMonitor& self, double t, ArrayLike y, ArrayLike goal,
             const std::vector<Obstacle>& obstacles) {
            const Input yi(y, "y", "(D,)", {-1});
            const int n = static_cast<int>(yi.size(0));
            const Input gi(goal, "goal", "(D,), as y", {n});
            check_obstacles(obstacles, n);
            if (!std::isfinite(t)) fail_value("t", t, "a finite time (s)");
            self.update(t, yi.vector(), gi.vector(), obstacles.data(),
                        static_cast<int>(obstacles.size()));
          },
          nb::arg("t"), nb::arg("y"), nb::arg("goal"),
          nb::arg("obstacles") = std::vector<Obstacle>(),
          "One step at time t (s, increasing): position y and goal (shape (D,)), the obstacles "
          "where they are at t.")
      .def("report", &ProgressMonitor::report, "The OutcomeReport after the last update.")
      .def_prop_ro("stalled", &ProgressMonitor::stalled, "A stall has been detected.")
      .def("restart", &ProgressMonitor::restart, "Forgets the detected stall.");
}

}  // namespace dmpfield::python
