// SPDX-License-Identifier: BSD-3-Clause
// The links' capsules read from the URDF's collision elements, and the capsule-sphere closest
// points: distances against brute force, normals, degenerate cases.
#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include "dmpfield/kinematics/arm_overlap.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "kinematics/fixtures.hpp"
#include "test_support.hpp"

using dmpfield::capsule_sphere_contact;
using dmpfield::closest_point_on_segment;
using dmpfield::LinkCapsule;
using dmpfield::SerialChain;

static void iiwa_links_have_their_urdf_cylinders_as_capsules(void**) {
  const SerialChain chain = dmpfield::test::iiwa_chain();
  const auto& capsules = chain.capsules();
  assert_int_equal(capsules.size(), 8);  // iiwa_link_0 .. iiwa_link_7; iiwa_link_ee has none
  const double radii[] = {0.08, 0.075, 0.075, 0.07, 0.07, 0.065, 0.065, 0.06};
  for (int i = 0; i < 8; ++i) {
    assert_int_equal(capsules[i].frame, i);
    ASSERT_NEAR(capsules[i].radius, radii[i], 0.0);
  }
  // iiwa_link_1: a cylinder of length 0.2025 centred at z = 0.10125, along z.
  ASSERT_NEAR((capsules[1].a - Eigen::Vector3d(0, 0, 0)).norm(), 0.0, 1e-12);
  ASSERT_NEAR((capsules[1].b - Eigen::Vector3d(0, 0, 0.2025)).norm(), 0.0, 1e-12);
  // iiwa_link_2: rotated by rpy (-pi/2, 0, 0): along y, from 0 to 0.2045.
  ASSERT_NEAR((capsules[2].a - Eigen::Vector3d(0, 0, 0)).norm(), 0.0, 1e-9);
  ASSERT_NEAR((capsules[2].b - Eigen::Vector3d(0, 0.2045, 0)).norm(), 0.0, 1e-9);
}

static void spheres_boxes_and_meshes(void**) {
  const std::string xml =
      "<robot name=\"r\"><link name=\"a\"><collision><origin xyz=\"1 2 3\"/><geometry>"
      "<sphere radius=\"0.1\"/></geometry></collision><collision><geometry><box size=\"0.3 0.4 "
      "1.2\"/></geometry></collision><collision><geometry><mesh filename=\"x.stl\"/></geometry>"
      "</collision></link><link name=\"b\"/><joint name=\"j\" type=\"revolute\"><parent "
      "link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" "
      "velocity=\"1\" effort=\"1\"/></joint></robot>";
  const SerialChain chain = SerialChain::from_urdf_string(xml, "a", "b");
  assert_int_equal(chain.capsules().size(), 2);
  const LinkCapsule& sphere = chain.capsules()[0];
  ASSERT_NEAR((sphere.a - Eigen::Vector3d(1, 2, 3)).norm(), 0.0, 0.0);
  ASSERT_NEAR((sphere.b - sphere.a).norm(), 0.0, 0.0);
  ASSERT_NEAR(sphere.radius, 0.1, 0.0);
  ASSERT_NEAR(chain.capsules()[1].radius, 0.65, 1e-12);  // half the box's diagonal 1.3
}

static void capsule_sphere_distances_match_brute_force(void**) {
  std::mt19937 random(3);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const auto point = [&] {
    return Eigen::Vector3d(uniform(random), uniform(random), uniform(random));
  };
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Vector3d a = point(), b = trial % 10 == 0 ? a : point(), c = point();
    const double capsule_radius = 0.1 * (1 + uniform(random)), r = 0.05 * (1 + uniform(random));
    const auto contact = capsule_sphere_contact(a, b, capsule_radius, c, r);
    double nearest = INFINITY;
    for (int k = 0; k <= 20000; ++k) {
      nearest = std::min(nearest, (a + (k / 20000.0) * (b - a) - c).norm());
    }
    ASSERT_NEAR(contact.distance, nearest - capsule_radius - r, 1e-4);
    ASSERT_NEAR(contact.normal.norm(), 1.0, 1e-12);
    ASSERT_NEAR((contact.point - c).norm() - capsule_radius - r, contact.distance, 1e-12);
    // Moving the segment along the normal separates them at unit rate.
    const double h = 1e-6;
    const auto moved = capsule_sphere_contact(a + h * contact.normal, b + h * contact.normal,
                                              capsule_radius, c, r);
    ASSERT_NEAR((moved.distance - contact.distance) / h, 1.0, 1e-3);
  }
}

static void a_centre_on_the_axis_has_a_normal_across_it(void**) {
  const Eigen::Vector3d a(0, 0, 0), b(0, 0, 1);
  const auto contact = capsule_sphere_contact(a, b, 0.1, Eigen::Vector3d(0, 0, 0.5), 0.2);
  ASSERT_NEAR(contact.distance, -0.3, 1e-15);
  ASSERT_NEAR(contact.normal.norm(), 1.0, 1e-12);
  ASSERT_NEAR(contact.normal.dot(b - a), 0.0, 1e-12);
  // A point capsule at the sphere's centre: still a unit normal, finite distance.
  const auto point = capsule_sphere_contact(a, a, 0.1, a, 0.2);
  ASSERT_NEAR(point.normal.norm(), 1.0, 1e-12);
  ASSERT_NEAR(point.distance, -0.3, 1e-15);
  ASSERT_NEAR((closest_point_on_segment(a, b, Eigen::Vector3d(3, 0, 7)) - b).norm(), 0.0, 0.0);
  ASSERT_NEAR((closest_point_on_segment(a, b, Eigen::Vector3d(3, 0, -7)) - a).norm(), 0.0, 0.0);
}

// The overlap rule's geometry: at q = 0 the iiwa stands upright, link 1's capsule (r 0.075) on
// the z axis from z 0.1575 to 0.36. A sphere there overlaps it by the depth of its surfaces; one
// that only touches the arm does not overlap; a far one or a non-finite one gives no overlap.
static void arm_overlap_names_the_deepest_link(void**) {
  const SerialChain chain = dmpfield::test::iiwa_chain();
  dmpfield::ChainData data(chain);
  dmpfield::forward_kinematics(chain, data, Eigen::VectorXd::Zero(chain.num_joints()));
  const Eigen::Vector3d on_link_1 =
      dmpfield::frame_pose(data, 1).translation() + Eigen::Vector3d(0.1, 0.0, 0.1);
  const dmpfield::ArmOverlap inside = dmpfield::arm_overlap(chain, data, on_link_1, 0.05);
  assert_true(inside.overlaps());
  // The sphere's surface reaches 0.05 m toward the axis, the capsule's 0.075 m away from it.
  ASSERT_NEAR(inside.depth, 0.05 + 0.075 - 0.1, 1e-12);
  const std::string reason = dmpfield::describe(chain, inside);
  assert_non_null(std::strstr(reason.c_str(), "overlaps iiwa_link_"));
  assert_non_null(std::strstr(reason.c_str(), " by 0.025 m"));

  assert_int_equal(inside.frame, 1);
  // Just short of link 1's surface (and further from every other link): no overlap.
  assert_false(dmpfield::arm_overlap(chain, data, on_link_1, 0.025 - 1e-9).overlaps());
  assert_false(dmpfield::arm_overlap(chain, data, Eigen::Vector3d(2, 2, 2), 0.5).overlaps());
  assert_false(dmpfield::arm_overlap(chain, data, Eigen::Vector3d(NAN, 0, 0.5), 0.5).overlaps());
  assert_false(dmpfield::arm_overlap(chain, data, on_link_1, INFINITY).overlaps());
}

DMPFIELD_TEST_MAIN(cmocka_unit_test(iiwa_links_have_their_urdf_cylinders_as_capsules),
                   cmocka_unit_test(spheres_boxes_and_meshes),
                   cmocka_unit_test(capsule_sphere_distances_match_brute_force),
                   cmocka_unit_test(a_centre_on_the_axis_has_a_normal_across_it),
                   cmocka_unit_test(arm_overlap_names_the_deepest_link))
