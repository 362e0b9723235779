// SPDX-License-Identifier: BSD-3-Clause
// The obstacle set: keyed updates, permanent obstacles, removal, stable slots, expiry and refresh,
// positions o + v (t - stamp), the inflated radius the field sees, gathers kept between ticks
// equal to fresh copies, validation, capacity, and no allocation once constructed.
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "allocation_counter.hpp"
#include "dmpfield/coupling/obstacle_set.hpp"
#include "test_support.hpp"

using namespace dmpfield;

namespace {

// A sphere at (x, 0, 0) moving at (1, 0, 0) m/s.
Obstacle sphere(double x, double radius) {
  Obstacle o;
  o.position = Eigen::Vector3d(x, 0, 0);
  o.velocity = Eigen::Vector3d(1, 0, 0);
  o.radius = radius;
  return o;
}

// The slot of the obstacle at x = `x` at time `now`, -1 when none.
int slot_at(const ObstacleSet& set, double x, double now) {
  for (int slot = 0; slot < ObstacleSet::kCapacity; ++slot) {
    if (set.active(slot) && std::fabs(set.at(slot, now).position[0] - x) < 1e-12) return slot;
  }
  return -1;
}

}  // namespace

static void updates_are_keyed_by_id_and_permanent_ones_stay(void**) {
  ObstacleSet set(3, 0.1);
  set.add_permanent(sphere(0, 0.2));
  assert_true(set.update(4, sphere(1, 0.1), 0.0, 0.0) == ObstacleUpdate::kAdded);
  assert_true(set.update(4, sphere(2, 0.1), 0.0, 0.0) == ObstacleUpdate::kUpdated);
  assert_true(set.update(5, sphere(3, 0.1), 0.0, 0.0) == ObstacleUpdate::kAdded);
  assert_int_equal(set.size(), 3);
  assert_int_equal(slot_at(set, 1, 0.0), -1);  // replaced by the update of id 4
  assert_int_equal(slot_at(set, 2, 0.0), 1);
  assert_true(set.remove(4) == ObstacleUpdate::kRemoved);
  assert_true(set.remove(4) == ObstacleUpdate::kUnknownId);
  assert_true(set.remove(-1) == ObstacleUpdate::kUnknownId);  // permanent ones have no id
  assert_int_equal(set.size(), 2);
  set.remove_all_live();
  assert_int_equal(set.size(), 1);
  assert_int_equal(slot_at(set, 0, 0.0), 0);  // the permanent obstacle
  set.gather(0.0);
  assert_int_equal(set.gathered(), 1);
  ASSERT_NEAR(set.obstacles()[0].radius, 0.2, 0.0);
}

static void slots_are_stable(void**) {
  ObstacleSet set(3);
  for (int id = 0; id < 4; ++id) set.update(id, sphere(id, 0.1), 0.0, 0.0);
  assert_true(set.remove(1) == ObstacleUpdate::kRemoved);
  assert_false(set.active(1));
  assert_int_equal(slot_at(set, 0, 0.0), 0);
  assert_int_equal(slot_at(set, 2, 0.0), 2);
  assert_int_equal(slot_at(set, 3, 0.0), 3);
  set.update(3, sphere(7, 0.1), 0.0, 0.0);  // an update keeps its slot
  assert_int_equal(slot_at(set, 7, 0.0), 3);
  set.update(9, sphere(9, 0.1), 0.0, 0.0);  // a new id takes the lowest free slot
  assert_int_equal(slot_at(set, 9, 0.0), 1);
  set.gather(0.0);  // contiguous, in slot order
  assert_int_equal(set.gathered(), 4);
  const double in_slot_order[] = {0, 9, 2, 7};
  for (int i = 0; i < 4; ++i) ASSERT_NEAR(set.obstacles()[i].position[0], in_slot_order[i], 0.0);
}

static void live_obstacles_expire_after_their_lifetime(void**) {
  ObstacleSet set(3);
  set.add_permanent(sphere(5, 0.1));
  set.update(1, sphere(0, 0.1), 0.2, 1.0);
  set.update(2, sphere(0, 0.1), 0.0, 1.0);  // never expires
  assert_int_equal(set.expire(1.2), 0);     // not more than the lifetime yet
  assert_int_equal(set.size(), 3);
  set.update(1, sphere(0, 0.1), 0.2, 1.15);  // refreshed
  assert_int_equal(set.expire(1.3), 0);
  assert_int_equal(set.size(), 3);
  assert_int_equal(set.expire(1.36), 1);
  assert_int_equal(set.size(), 2);
  assert_false(set.active(1));
  assert_int_equal(set.expire(1e9), 0);  // the permanent and the lifetime-0 ones stay
  assert_int_equal(set.size(), 2);
}

static void positions_are_extrapolated_and_field_radii_inflated(void**) {
  ObstacleSet set(3, 0.1);
  Obstacle permanent = sphere(0, 0.2);
  permanent.velocity = Eigen::Vector3d(0.5, -1.0, 0.0);
  set.add_permanent(permanent);              // stamp 0
  set.update(3, sphere(2, 0.1), 0.0, 0.25);  // stamp 0.25
  const Obstacle moved = set.at(0, 1.0);     // o + v t
  ASSERT_NEAR(moved.position[0], 0.5, 1e-12);
  ASSERT_NEAR(moved.position[1], -1.0, 1e-12);
  ASSERT_NEAR(moved.position[2], 0.0, 0.0);
  ASSERT_NEAR(set.at(1, 1.0).position[0], 2.75, 1e-12);  // o + v (t - stamp)
  set.gather(1.0);
  assert_int_equal(set.gathered(), 2);
  ASSERT_NEAR(set.obstacles()[0].position[0], 0.5, 1e-12);
  ASSERT_NEAR(set.field_obstacles()[1].position[0], 2.75, 1e-12);
  ASSERT_NEAR(set.field_obstacles()[0].radius, 0.3, 1e-12);  // inflated for the field
  ASSERT_NEAR(set.obstacles()[0].radius, 0.2, 0.0);          // true for clearances
  ASSERT_NEAR(set.at(0, 1.0).radius, 0.2, 0.0);
  ASSERT_NEAR(set.field_obstacles()[1].radius, 0.2, 1e-12);
}

// gather keeps its arrays between ticks while the set does not change (only the centres move on):
// after every kind of change and at every time, each gathered obstacle is at(slot, now) to the
// last bit, with the field's radius, semi-axes and modulation_tau, and a change in between (an
// update of a gain, a removal, an expiry, a new tau) shows at the next gather.
static void repeated_gathers_equal_fresh_copies(void**) {
  ObstacleSet set(3, 0.05);
  Obstacle permanent = sphere(0, 0.2);
  permanent.velocity = Eigen::Vector3d(0.3, -0.7, 0.1);
  set.add_permanent(permanent);
  set.update(7, sphere(2, 0.1), 0.5, 0.1);
  set.update(8, sphere(4, 0.1), 0.0, 0.2);
  const auto check = [&](double now) {
    set.gather(now);
    int k = 0;
    for (int slot = 0; slot < ObstacleSet::kCapacity; ++slot) {
      if (!set.active(slot)) continue;
      const Obstacle fresh = set.at(slot, now);
      const Obstacle& held = set.obstacles()[k];
      const Obstacle& field = set.field_obstacles()[k];
      for (int i = 0; i < 3; ++i) {
        assert_true(held.position[i] == fresh.position[i]);
        assert_true(field.position[i] == fresh.position[i]);
      }
      assert_true(held.lambda == fresh.lambda && field.lambda == fresh.lambda);
      assert_true(held.radius == fresh.radius);
      assert_true(field.radius == fresh.radius + 0.05);
      ++k;
    }
    assert_int_equal(set.gathered(), k);
    assert_int_equal(k, set.size());
  };
  for (int tick = 0; tick < 5; ++tick) check(0.3 + 0.001 * tick);
  Obstacle stronger = sphere(2, 0.1);
  stronger.lambda = 42.0;
  set.update(7, stronger, 0.5, 0.31);  // the same id, another gain
  check(0.32);
  assert_true(set.obstacles()[1].lambda == 42.0);
  check(0.33);
  assert_int_equal(set.expire(0.9), 1);  // id 7 not refreshed for 0.59 s
  check(0.9);
  set.set_modulation_tau(3.0);
  check(0.91);
  assert_true(set.field_obstacles()[0].modulation_tau == 3.0);
  assert_true(set.remove(8) == ObstacleUpdate::kRemoved);
  check(0.92);
  set.remove_all_live();
  set.update(9, sphere(6, 0.1), 0.0, 1.0);
  check(1.5);
  check(1.501);
}

// revision() moves at every gather after a change and at every gather while some obstacle has a
// velocity, and only then: equal revisions mean the same obstacles at the same places.
static void revision_moves_with_the_obstacles(void**) {
  const auto at_rest = [](double x) {
    Obstacle o = sphere(x, 0.1);
    o.velocity.setZero();
    return o;
  };
  ObstacleSet set(3, 0.05);
  set.update(1, at_rest(0), 0.0, 0.0);
  set.update(2, at_rest(2), 0.0, 0.0);
  set.gather(0.0);
  const auto resting = set.revision();
  for (int tick = 1; tick <= 3; ++tick) {
    set.gather(0.001 * tick);
    assert_true(set.revision() == resting);
    assert_true(set.obstacles()[1].position == set.at(1, 0.001 * tick).position);
  }
  set.update(2, at_rest(3), 0.0, 0.004);  // moved by an update
  set.gather(0.004);
  assert_true(set.revision() != resting);
  const auto updated = set.revision();
  set.gather(0.005);
  assert_true(set.revision() == updated);
  set.update(3, sphere(4, 0.1), 0.0, 0.005);  // at 1 m/s
  auto before = set.revision();
  for (int tick = 6; tick <= 8; ++tick) {
    set.gather(0.001 * tick);
    assert_true(set.revision() != before);
    before = set.revision();
    assert_true(set.obstacles()[2].position == set.at(2, 0.001 * tick).position);
  }
  assert_true(set.remove(3) == ObstacleUpdate::kRemoved);  // at rest again
  set.gather(0.009);
  const auto rest_again = set.revision();
  assert_true(rest_again != before);
  set.gather(0.010);
  assert_true(set.revision() == rest_again);
}

static void invalid_and_excess_obstacles_change_nothing(void**) {
  ObstacleSet set(3);
  Obstacle bad = sphere(0, 0.1);
  bad.position[1] = NAN;
  assert_true(set.update(1, bad, 0.0, 0.0) == ObstacleUpdate::kInvalid);
  assert_true(set.update(1, sphere(0, -1.0), 0.0, 0.0) == ObstacleUpdate::kInvalid);
  Obstacle flat;
  flat.position = Eigen::Vector2d(0, 0);
  flat.velocity = Eigen::Vector2d(0, 0);
  assert_true(set.update(1, flat, 0.0, 0.0) == ObstacleUpdate::kInvalid);
  assert_true(set.update(1, sphere(0, 0.1), -1.0, 0.0) == ObstacleUpdate::kInvalid);
  assert_true(set.update(1, sphere(0, 0.1), NAN, 0.0) == ObstacleUpdate::kInvalid);
  assert_true(set.update(1, sphere(0, 0.1), 0.0, INFINITY) == ObstacleUpdate::kInvalid);
  assert_int_equal(set.size(), 0);
  for (int id = 0; id < ObstacleSet::kCapacity; ++id) {
    assert_true(set.update(id, sphere(id, 0.1), 0.0, 0.0) == ObstacleUpdate::kAdded);
  }
  assert_true(set.update(1000, sphere(0, 0.1), 0.0, 0.0) == ObstacleUpdate::kFull);
  assert_string_equal(to_string(ObstacleUpdate::kFull), "table full");
  assert_string_equal(to_string(ObstacleUpdate::kInvalid), "invalid obstacle");
  assert_true(set.update(5, sphere(0.5, 0.1), 0.0, 0.0) == ObstacleUpdate::kUpdated);  // full
  assert_true(set.update(5, bad, 0.0, 0.0) == ObstacleUpdate::kInvalid);
  ASSERT_NEAR(set.at(5, 0.0).position[0], 0.5, 0.0);  // the invalid update changed nothing
  assert_int_equal(set.size(), ObstacleSet::kCapacity);
  try {
    set.add_permanent(sphere(0, 0.1));
    fail();
  } catch (const std::invalid_argument& e) {
    assert_non_null(std::strstr(e.what(), "more than 64 obstacles"));
  }
  ObstacleSet empty(3);
  try {
    empty.add_permanent(flat);
    fail();
  } catch (const std::invalid_argument& e) {
    assert_non_null(std::strstr(e.what(), "has 2 values, expected 3"));
  }
  try {
    empty.add_permanent(sphere(0, -1.0));
    fail();
  } catch (const std::invalid_argument& e) {
    assert_non_null(std::strstr(e.what(), "Obstacle.radius"));
  }
  assert_int_equal(empty.size(), 0);
  try {
    ObstacleSet negative(3, -0.1);
    fail();
  } catch (const std::invalid_argument& e) {
    assert_non_null(std::strstr(e.what(), "clearance_radius = -0.1"));
  }
  try {
    ObstacleSet too_large(kMaxFieldDimension + 1);
    fail();
  } catch (const std::invalid_argument& e) {
    assert_non_null(std::strstr(e.what(), "obstacle dimension = 7"));
  }
}

static void set_allocates_nothing(void**) {
  ObstacleSet set(3, 0.1);
  set.add_permanent(sphere(0, 0.2));
  Obstacle bad = sphere(0, 0.1);
  bad.radius = -1.0;
  int results = 0;
  double sum = 0.0;
  const std::size_t before = test::allocations();
  for (int i = 0; i < 100; ++i) {
    const double now = 0.01 * i;
    results += static_cast<int>(set.update(i % 70, sphere(i, 0.1), 0.05, now));
    results += static_cast<int>(set.update(1, bad, 0.0, now));
    if (i % 10 == 0) results += static_cast<int>(set.remove(i % 70));
    if (i == 50) set.remove_all_live();
    results += set.expire(now);
    set.gather(now);
    sum += set.field_obstacles()[set.gathered() - 1].position[0] + set.at(0, now).position[0];
  }
  const std::size_t during = test::allocations() - before;
  assert_int_equal(during, 0);
  assert_true(results > 0 && std::isfinite(sum));
}

DMPFIELD_TEST_MAIN(cmocka_unit_test(updates_are_keyed_by_id_and_permanent_ones_stay),
                   cmocka_unit_test(slots_are_stable),
                   cmocka_unit_test(live_obstacles_expire_after_their_lifetime),
                   cmocka_unit_test(positions_are_extrapolated_and_field_radii_inflated),
                   cmocka_unit_test(repeated_gathers_equal_fresh_copies),
                   cmocka_unit_test(revision_moves_with_the_obstacles),
                   cmocka_unit_test(invalid_and_excess_obstacles_change_nothing),
                   cmocka_unit_test(set_allocates_nothing))
