// SPDX-License-Identifier: BSD-3-Clause
// Shared helpers of the kinematics tests: the project's iiwa 14 URDF, random configurations, the
// rotation vector of a rotation and a message check.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "dmpfield/kinematics/kinematics.hpp"
#include "test_support.hpp"

namespace dmpfield::test {

inline std::string iiwa_urdf_path() { return repo_path("config/robots/iiwa14.urdf"); }

inline SerialChain iiwa_chain() { return SerialChain::from_urdf_file(iiwa_urdf_path()); }

// Uniform in [lower + margin, upper - margin] per joint.
inline Eigen::VectorXd random_configuration(const SerialChain& chain, std::mt19937& rng,
                                            double margin = 0.0) {
  Eigen::VectorXd q(chain.num_joints());
  for (int j = 0; j < chain.num_joints(); ++j) {
    std::uniform_real_distribution<double> uniform(chain.limits(j).lower + margin,
                                                   chain.limits(j).upper - margin);
    q[j] = uniform(rng);
  }
  return q;
}

// The rotation vector (axis times angle, rad) of R.
inline Eigen::Vector3d rotation_log(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd angle_axis(R);
  return angle_axis.angle() * angle_axis.axis();
}

// Fails unless text contains part.
inline void assert_contains(const std::string& text, const std::string& part) {
  if (text.find(part) == std::string::npos) {
    std::fprintf(stderr, "message '%s' does not contain '%s'\n", text.c_str(), part.c_str());
    fail();
  }
}

}  // namespace dmpfield::test
