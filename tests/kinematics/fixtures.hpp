// Shared helpers of the kinematics tests: the project's iiwa 14 URDF and random configurations.
#pragma once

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

}  // namespace dmpfield::test
