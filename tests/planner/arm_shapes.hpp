// SPDX-License-Identifier: BSD-3-Clause
// Shared by the whole-arm avoidance's shape tests and dmp-bench: random solids (boxes, capsules)
// around the iiwa's links, and the links' clearance to a solid of any shape.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "dmpfield/coupling/obstacle_field.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/kinematics/link_capsule.hpp"
#include "dmpfield/planner/planner.hpp"

namespace dmpfield::test {

// A rotation uniform over SO(3) (a normalised 4-D Gaussian is a uniform unit quaternion).
inline Eigen::Matrix3d random_rotation(std::mt19937& random) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Quaterniond q(normal(random), normal(random), normal(random), normal(random));
  q.normalize();
  return q.toRotationMatrix();
}

// The smallest surface distance of the chain's capsules at the pose in data to `obstacle` (m),
// as the arm avoidance measures it: every capsule for a sphere, the moving links only for the
// other shapes (the base may stand on a table; arm_overlap's rule). *frame: that capsule's frame.
inline double shape_clearance(const SerialChain& chain, const ChainData& data,
                              const Obstacle& obstacle, int* frame = nullptr) {
  const Shape shape = obstacle_shape(obstacle);
  double clearance = INFINITY;
  for (const LinkCapsule& capsule : chain.capsules()) {
    if (shape.kind != ShapeKind::kSphere && capsule.frame < chain.joint_frame(0)) continue;
    const Eigen::Isometry3d& X = frame_pose(data, capsule.frame);
    const double d =
        capsule_shape_contact(X * capsule.a, X * capsule.b, capsule.radius, shape).distance;
    if (d < clearance) {
      clearance = d;
      if (frame != nullptr) *frame = capsule.frame;
    }
  }
  return clearance;
}

inline double shape_clearance_at(const SerialChain& chain, ChainData& data,
                                 const Eigen::VectorXd& q, const Obstacle& obstacle) {
  forward_kinematics(chain, data, q);
  return shape_clearance(chain, data, obstacle);
}

// Moves `obstacle` along `direction` (unit) until its surface is `gap` (m) from the capsule
// (a, b, radius): a few Newton steps on the distance, whose derivative along the direction is
// close to 1 when the direction points away from the capsule.
inline void place_at_gap(Obstacle& obstacle, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                         double radius, const Eigen::Vector3d& direction, double gap) {
  for (int step = 0; step < 8; ++step) {
    const double d = capsule_shape_contact(a, b, radius, obstacle_shape(obstacle)).distance;
    if (std::fabs(d - gap) < 1e-6) break;
    obstacle.position += (gap - d) * direction;
  }
}

// dmp-bench's box workload: `count` boxes around the moving links at q, placed as
// obstacles_near_the_arm places its spheres (spread along the links and around them), each
// with a random rotation and edges of 3 to 10 cm (half-extents 1.5 to 5 cm), its surface 5 cm
// from the link's (inside the default influence distance, outside the safety distance).
inline std::vector<Obstacle> boxes_near_the_arm(const Planner& planner, const Eigen::VectorXd& q,
                                                int count, unsigned seed = 18) {
  const SerialChain& chain = planner.chain();
  ChainData data(chain);
  forward_kinematics(chain, data, q);
  std::vector<const LinkCapsule*> moving;
  for (const LinkCapsule& capsule : chain.capsules()) {
    if (capsule.frame >= chain.joint_frame(0)) moving.push_back(&capsule);
  }
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> half_extent(0.015, 0.05);
  std::vector<Obstacle> boxes;
  for (int k = 0; k < count; ++k) {
    const LinkCapsule& capsule = *moving[k % moving.size()];
    const Eigen::Isometry3d& X = frame_pose(data, capsule.frame);
    const double along = 0.5 + 0.4 * std::sin(1.7 * k);
    const Eigen::Vector3d a = X * capsule.a;
    const Eigen::Vector3d b = X * capsule.b;
    const Eigen::Vector3d axis = (b - a).normalized();
    const Eigen::Vector3d direction = Eigen::AngleAxisd(2.4 * k, axis) * axis.unitOrthogonal();
    Obstacle box = planner.obstacle_defaults();
    box.shape = ShapeKind::kBox;
    box.radius = 0.0;
    box.half_extents =
        Eigen::Vector3d(half_extent(random), half_extent(random), half_extent(random));
    box.rotation = random_rotation(random);
    box.velocity = Eigen::Vector3d::Zero();
    box.position =
        a + along * (b - a) + (capsule.radius + 0.05 + box.half_extents.norm()) * direction;
    place_at_gap(box, a, b, capsule.radius, direction, 0.05);
    boxes.push_back(box);
  }
  return boxes;
}

}  // namespace dmpfield::test
