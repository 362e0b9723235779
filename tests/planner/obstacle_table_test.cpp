// The planner's obstacle table: keyed updates, removal, expiry, capacity, validation and the
// inflated radius the field sees.
#include <cstring>
#include <stdexcept>

#include "dmpfield/planner/obstacle_table.hpp"
#include "test_support.hpp"

using namespace dmpfield;

namespace {

Obstacle sphere(double x, double radius) {
  Obstacle o;
  o.position = Eigen::Vector3d(x, 0, 0);
  o.velocity = Eigen::Vector3d(1, 0, 0);
  o.radius = radius;
  return o;
}

}  // namespace

static void updates_are_keyed_by_id_and_permanent_ones_stay(void**) {
  ObstacleTable table(3, 0.1);
  table.add_permanent(sphere(0, 0.2));
  assert_true(table.update(4, sphere(1, 0.1), 0.0, 0.0) == ObstacleUpdate::kAdded);
  assert_true(table.update(4, sphere(2, 0.1), 0.0, 0.0) == ObstacleUpdate::kUpdated);
  assert_true(table.update(5, sphere(3, 0.1), 0.0, 0.0) == ObstacleUpdate::kAdded);
  table.advance_to(0.5);
  ASSERT_NEAR(static_cast<double>(table.size()), 3.0, 0.0);
  ASSERT_NEAR(table.obstacles()[0].position[0], 0.5, 1e-12);  // o(t) = o + v t
  ASSERT_NEAR(table.obstacles()[1].position[0], 2.5, 1e-12);
  ASSERT_NEAR(table.field_obstacles()[0].radius, 0.3, 1e-12);  // inflated for the field
  ASSERT_NEAR(table.obstacles()[0].radius, 0.2, 1e-12);        // true for clearances
  assert_true(table.remove(4) == ObstacleUpdate::kRemoved);
  assert_true(table.remove(4) == ObstacleUpdate::kUnknownId);
  table.remove_all_live();
  table.advance_to(0.5);
  ASSERT_NEAR(static_cast<double>(table.size()), 1.0, 0.0);
  ASSERT_NEAR(static_cast<double>(table.live_count()), 0.0, 0.0);
}

static void live_obstacles_expire_after_their_lifetime(void**) {
  ObstacleTable table(3);
  table.update(1, sphere(0, 0.1), 0.2, 1.0);
  table.update(2, sphere(0, 0.1), 0.0, 1.0);  // never expires
  table.advance_to(1.2);
  ASSERT_NEAR(static_cast<double>(table.size()), 2.0, 0.0);
  table.update(1, sphere(0, 0.1), 0.2, 1.15);  // refreshed
  table.advance_to(1.3);
  ASSERT_NEAR(static_cast<double>(table.size()), 2.0, 0.0);
  table.advance_to(1.36);
  ASSERT_NEAR(static_cast<double>(table.size()), 1.0, 0.0);
}

static void invalid_and_excess_obstacles_change_nothing(void**) {
  ObstacleTable table(3);
  Obstacle bad = sphere(0, 0.1);
  bad.position[1] = NAN;
  assert_true(table.update(1, bad, 0.0, 0.0) == ObstacleUpdate::kInvalid);
  bad = sphere(0, -1.0);
  assert_true(table.update(1, bad, 0.0, 0.0) == ObstacleUpdate::kInvalid);
  Obstacle flat;
  flat.position = Eigen::Vector2d(0, 0);
  flat.velocity = Eigen::Vector2d(0, 0);
  assert_true(table.update(1, flat, 0.0, 0.0) == ObstacleUpdate::kInvalid);
  assert_true(table.update(1, sphere(0, 0.1), -1.0, 0.0) == ObstacleUpdate::kInvalid);
  for (int id = 0; id < ObstacleTable::kCapacity; ++id) {
    assert_true(table.update(id, sphere(id, 0.1), 0.0, 0.0) == ObstacleUpdate::kAdded);
  }
  assert_true(table.update(1000, sphere(0, 0.1), 0.0, 0.0) == ObstacleUpdate::kFull);
  table.advance_to(0.0);
  ASSERT_NEAR(static_cast<double>(table.size()), ObstacleTable::kCapacity, 0.0);
  try {
    table.add_permanent(sphere(0, 0.1));
    fail();
  } catch (const std::invalid_argument&) {
  }
  try {
    ObstacleTable negative(3, -0.1);
    fail();
  } catch (const std::invalid_argument& e) {
    assert_non_null(std::strstr(e.what(), "clearance_radius = -0.1"));
  }
}

DMPFIELD_TEST_MAIN(cmocka_unit_test(updates_are_keyed_by_id_and_permanent_ones_stay),
                   cmocka_unit_test(live_obstacles_expire_after_their_lifetime),
                   cmocka_unit_test(invalid_and_excess_obstacles_change_nothing))
