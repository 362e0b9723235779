// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/demo/trajectory.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "dmpfield/dmp/quaternion.hpp"

namespace dmpfield {
namespace {

void validate_times(const Eigen::VectorXd& t, const char* what) {
  if (t.size() < 3) {
    std::ostringstream message;
    message << what << ": " << t.size() << " samples, expected at least 3";
    throw std::invalid_argument(message.str());
  }
  for (int j = 0; j < t.size(); ++j) {
    if (!std::isfinite(t[j]) || (j > 0 && !(t[j] > t[j - 1]))) {
      std::ostringstream message;
      message << what << ": time t[" << j << "] = " << t[j]
              << ", expected finite and strictly increasing";
      throw std::invalid_argument(message.str());
    }
  }
}

void validate_matrix_shape(const Eigen::MatrixXd& m, Eigen::Index rows, Eigen::Index cols,
                           const char* what, const char* name, bool may_be_empty) {
  if (may_be_empty && m.size() == 0) return;
  if (m.rows() != rows || m.cols() != cols) {
    std::ostringstream message;
    message << what << ": " << name << " is " << m.rows() << " x " << m.cols() << ", expected "
            << rows << " x " << cols;
    throw std::invalid_argument(message.str());
  }
}

void validate_matrix(const Eigen::MatrixXd& m, Eigen::Index rows, Eigen::Index cols,
                     const char* what, const char* name, bool may_be_empty) {
  if (may_be_empty && m.size() == 0) return;
  validate_matrix_shape(m, rows, cols, what, name, may_be_empty);
  // The one pass first (all_finite); only then the row-major search for the first offending
  // entry's message.
  if (all_finite(m)) return;
  for (Eigen::Index j = 0; j < m.rows(); ++j) {
    for (Eigen::Index d = 0; d < m.cols(); ++d) {
      if (!std::isfinite(m(j, d))) {
        std::ostringstream message;
        message << what << ": " << name << "[" << j << "][" << d << "] = " << m(j, d)
                << ", expected a finite value";
        throw std::invalid_argument(message.str());
      }
    }
  }
}

}  // namespace

bool all_finite(const Eigen::MatrixXd& m) {
  const double* v = m.data();
  const Eigen::Index count = m.size();
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  Eigen::Index k = 0;
  for (; k + 4 <= count; k += 4) {
    s0 += v[k] * 0.0;
    s1 += v[k + 1] * 0.0;
    s2 += v[k + 2] * 0.0;
    s3 += v[k + 3] * 0.0;
  }
  for (; k < count; ++k) s0 += v[k] * 0.0;
  return (s0 + s1) + (s2 + s3) == 0.0;
}

void Trajectory::validate() const {
  validate_times(t, "demonstration");
  if (y.cols() < 1) throw std::invalid_argument("demonstration: no dimensions (y has 0 columns)");
  validate_matrix(y, t.size(), y.cols(), "demonstration", "y", false);
  validate_matrix(dy, t.size(), y.cols(), "demonstration", "dy", true);
  validate_matrix(ddy, t.size(), y.cols(), "demonstration", "ddy", true);
}

void Trajectory::validate_shape() const {
  validate_times(t, "demonstration");
  if (y.cols() < 1) throw std::invalid_argument("demonstration: no dimensions (y has 0 columns)");
  validate_matrix_shape(y, t.size(), y.cols(), "demonstration", "y", false);
  validate_matrix_shape(dy, t.size(), y.cols(), "demonstration", "dy", true);
  validate_matrix_shape(ddy, t.size(), y.cols(), "demonstration", "ddy", true);
}

void OrientationTrajectory::validate() const {
  validate_times(t, "orientation demonstration");
  if (static_cast<Eigen::Index>(q.size()) != t.size()) {
    std::ostringstream message;
    message << "orientation demonstration: " << q.size() << " quaternions for " << t.size()
            << " times";
    throw std::invalid_argument(message.str());
  }
  for (size_t j = 0; j < q.size(); ++j) {
    const double norm = q[j].coeffs().norm();
    if (!std::isfinite(norm) || std::fabs(norm - 1.0) > 1e-5) {
      std::ostringstream message;
      message << "orientation demonstration: |q[" << j << "]| = " << norm
              << ", expected a unit quaternion (within 1e-5)";
      throw std::invalid_argument(message.str());
    }
  }
  validate_matrix(omega, t.size(), 3, "orientation demonstration", "omega", true);
  validate_matrix(domega, t.size(), 3, "orientation demonstration", "domega", true);
}

Eigen::MatrixXd differentiate(const Eigen::VectorXd& t, const Eigen::MatrixXd& values) {
  const Eigen::Index n = t.size();
  Eigen::MatrixXd out(n, values.cols());
  for (Eigen::Index j = 1; j + 1 < n; ++j) {
    // Three-point formula on a non-uniform grid (exact for quadratics).
    const double h0 = t[j] - t[j - 1];
    const double h1 = t[j + 1] - t[j];
    out.row(j) = (-h1 / (h0 * (h0 + h1))) * values.row(j - 1) +
                 ((h1 - h0) / (h0 * h1)) * values.row(j) +
                 (h0 / (h1 * (h0 + h1))) * values.row(j + 1);
  }
  {
    const double h0 = t[1] - t[0];
    const double h1 = t[2] - t[1];
    out.row(0) = (-(2.0 * h0 + h1) / (h0 * (h0 + h1))) * values.row(0) +
                 ((h0 + h1) / (h0 * h1)) * values.row(1) - (h0 / (h1 * (h0 + h1))) * values.row(2);
  }
  {
    const double h0 = t[n - 2] - t[n - 3];
    const double h1 = t[n - 1] - t[n - 2];
    out.row(n - 1) = (h1 / (h0 * (h0 + h1))) * values.row(n - 3) -
                     ((h0 + h1) / (h0 * h1)) * values.row(n - 2) +
                     ((2.0 * h1 + h0) / (h1 * (h0 + h1))) * values.row(n - 1);
  }
  return out;
}

Trajectory with_derivatives(Trajectory demo) {
  demo.validate();
  if (demo.dy.size() == 0) demo.dy = differentiate(demo.t, demo.y);
  if (demo.ddy.size() == 0) demo.ddy = differentiate(demo.t, demo.dy);
  return demo;
}

OrientationTrajectory with_derivatives(OrientationTrajectory demo) {
  demo.validate();
  const int n = demo.size();
  for (int j = 0; j < n; ++j) {
    demo.q[j].normalize();
    if (j > 0 && demo.q[j].dot(demo.q[j - 1]) < 0.0) demo.q[j].coeffs() *= -1.0;
  }
  if (demo.omega.size() == 0) {
    demo.omega.resize(n, 3);
    for (int j = 0; j < n; ++j) {
      const int a = j == 0 ? 0 : j - 1;
      const int b = j == n - 1 ? n - 1 : j + 1;
      demo.omega.row(j) =
          (2.0 * quaternion_log(demo.q[b] * demo.q[a].conjugate()) / (demo.t[b] - demo.t[a]))
              .transpose();
    }
  }
  if (demo.domega.size() == 0) demo.domega = differentiate(demo.t, demo.omega);
  return demo;
}

}  // namespace dmpfield
