// SPDX-License-Identifier: BSD-3-Clause
// The one handler of OBSTACLES messages, shared by every node that holds obstacles (dmp-planner,
// iiwa-sim): checks each entry, turns it into an Obstacle and applies it to the node's table.
//
// Time: obstacles_t.utime is the sender's Unix time (us) at which every entry's `position` holds.
// A moving obstacle's centre is carried forward by velocity * age, age = (receipt - utime), so that
// a message that arrives late places the obstacle where it is at receipt. utime 0 means "at
// receipt". A message older than kMaxObstacleAge or more than kMaxObstacleClockSkew in the future
// is rejected whole (its positions cannot be trusted), with the reason.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "common/message_checks.hpp"
#include "dmpfield/coupling/obstacle_bounds.hpp"
#include "dmpfield/coupling/obstacle_set.hpp"
#include "dmpfield/obstacles_t.hpp"

namespace dmpfield::nodes {

inline constexpr double kMaxObstacleAge = 1.0;         // s
inline constexpr double kMaxObstacleClockSkew = 0.05;  // s a message may be stamped ahead

// What a receiver accepts of an obstacle (coupling/obstacle_bounds.hpp): an entry outside these
// bounds is refused with the reason.
using ObstacleBounds = dmpfield::ObstacleBounds;

// An ADD_OR_UPDATE entry against the bounds (check_obstacle first; obstacle_bounds.hpp): radius
// and each semi-axis (max_radius), a box's |half_extents| + radius and a capsule's half_length +
// radius (max_radius), each centre (a plane's point) coordinate, speed. A plane's extent is
// unbounded by nature.
MessageCheck check_obstacle_bounds(const obstacle_t& entry, const ObstacleBounds& bounds);

// CLOCK_REALTIME in microseconds since the Unix epoch.
std::int64_t unix_utime_now();

// The age (s) of an OBSTACLES message received at `receipt_utime` (us, Unix time), 0 for utime 0,
// clamped at 0 from below for a stamp up to kMaxObstacleClockSkew ahead. A check naming `utime`
// when the age is outside the bounds.
MessageCheck obstacles_age(const obstacles_t& msg, std::int64_t receipt_utime, double& age);

// The FieldType of an obstacle_t field code (FIELD_DYNAMIC ... FIELD_MODULATION), nullopt for
// FIELD_DEFAULT and unknown codes; and the code of a FieldType (what PLANNER_OBSTACLES reports).
std::optional<FieldType> field_of_code(int code);
std::int8_t code_of_field(FieldType field);
// The ShapeKind of an obstacle_t shape code (SHAPE_SPHERE ... SHAPE_PLANE), nullopt for unknown
// codes; and the code of a ShapeKind.
std::optional<ShapeKind> shape_of_code(int code);
std::int8_t code_of_shape(ShapeKind shape);

// The obstacle an ADD_OR_UPDATE entry describes, `age` s after its stamp: `defaults` for the field
// type and the gains the entry leaves at their default (NaN or <= 0), the entry's radius, velocity
// and its position moved by velocity * age. semi_axes all > 0: the ellipsoid with them, radius
// max(radius, largest semi-axis) (its enclosing sphere, for the sphere-only consumers); all 0:
// the sphere of radius (defaults' semi_axes dropped). The shape: the entry's (orientation all 0:
// the identity; a nonzero one normalised). Precondition: check_obstacle(entry).ok().
Obstacle obstacle_from_entry(const obstacle_t& entry, const Obstacle& defaults, double age);

// "entry 2 (id 7): " for log lines about one entry.
std::string entry_name(int index, const obstacle_t& entry);

// Who added each live obstacle id (OBSTACLES.sender_id): only that sender may update or remove
// it, and REMOVE_ALL removes only the sender's own. A record lapses with its obstacle's lifetime
// (0: kept until removed). Fixed size (twice the table's capacity), no allocation.
class ObstacleOwners {
 public:
  // The sender that owns id at now (s), 0 when none does.
  std::int64_t owner(int id, double now) const;
  // Records sender as id's owner until now + lifetime (lifetime 0: until erased).
  void record(int id, std::int64_t sender, double lifetime, double now);
  void erase(int id);
  // Calls remove(id) for every id sender owns at now and erases those records.
  template <class Remove>
  void remove_all(std::int64_t sender, double now, Remove&& remove) {
    for (Record& r : records_) {
      if (r.sender == sender && live(r, now)) {
        remove(r.id);
        r.sender = 0;
      }
    }
  }

 private:
  struct Record {
    int id = 0;
    std::int64_t sender = 0;  // 0: a free record
    double until = 0.0;       // s; infinite for lifetime 0
  };
  static bool live(const Record& r, double now) { return r.sender != 0 && now <= r.until; }
  std::array<Record, 2 * ObstacleSet::kCapacity> records_{};
};

namespace detail {
// The reason a table refused an update: table.refusal(result) when the table has it (the
// simulator's, naming the link an obstacle overlaps), else to_string(result).
template <class Table>
auto refusal_text(const Table& table, ObstacleUpdate result, int)
    -> decltype(std::string(table.refusal(result))) {
  return table.refusal(result);
}
template <class Table>
std::string refusal_text(const Table&, ObstacleUpdate result, long) {
  return to_string(result);
}
}  // namespace detail

// Why an OBSTACLES message or one of its entries was refused (the kinds of the nodes' rejection
// logs, RejectionLog; kCount last).
enum class ObstacleRefusal {
  kInvalid,   // the message does not decode, or an entry's values are invalid (NaN, action, ...)
  kBounds,    // radius, centre or speed outside ObstacleBounds
  kTime,      // the message's utime is too old or too far ahead
  kFull,      // no free slot in the table
  kOwner,     // the id belongs to another sender
  kOverlaps,  // the solid overlaps the arm at its current pose (the overlap rule)
  kCount
};
// The kinds' names for the log's summary, in ObstacleRefusal's order (for the nodes' tables of
// rejection names, like DMPFIELD_AUTH_KIND_NAMES).
#define DMPFIELD_OBSTACLE_REFUSAL_NAMES                                                        \
  "invalid OBSTACLES", "obstacle out of bounds", "OBSTACLES too old or ahead", "no free slot", \
      "obstacle id of another sender", "obstacle overlapping the arm"
// The name of refusal (DMPFIELD_OBSTACLE_REFUSAL_NAMES), "unknown" for kCount.
const char* to_string(ObstacleRefusal refusal);

// Applies every valid entry within `bounds` of a decoded OBSTACLES message, in order, to `table`
// at `now` (s, the table's clock). Table provides update(id, obstacle, lifetime, now) ->
// ObstacleUpdate and remove(id) (ObstacleSet does), and may provide
// refusal(ObstacleUpdate) -> string for the reason of a kInvalid or kOverlaps. reject(refusal,
// reason) is called once per refused entry (or once for a stale message) with the kind of the
// refusal and a callable returning the reason text, so that text is only built when the caller
// logs it. Returns the number of entries applied.
// Ownership: an entry naming an id that `owners` records for another sender than msg.sender_id is
// refused ("id 1 belongs to sender ..."); REMOVE_ALL removes msg's sender's own obstacles only.
template <class Table, class Reject>
int apply_obstacles(const obstacles_t& msg, std::int64_t receipt_utime, double now,
                    const Obstacle& defaults, const ObstacleBounds& bounds, Table& table,
                    ObstacleOwners& owners, Reject&& reject) {
  double age = 0.0;
  const MessageCheck timing = obstacles_age(msg, receipt_utime, age);
  if (!timing.ok()) {
    reject(ObstacleRefusal::kTime, [&timing] { return describe(timing); });
    return 0;
  }
  int applied = 0;
  for (int i = 0; i < msg.num_obstacles; ++i) {
    const obstacle_t& entry = msg.obstacles[i];
    MessageCheck check = check_obstacle(entry);
    ObstacleRefusal refusal = ObstacleRefusal::kInvalid;
    if (check.ok() && entry.action == obstacle_t::ADD_OR_UPDATE) {
      check = check_obstacle_bounds(entry, bounds);
      refusal = ObstacleRefusal::kBounds;
    }
    if (!check.ok()) {
      reject(refusal, [&] { return entry_name(i, entry) + describe(check); });
      continue;
    }
    if (entry.action == obstacle_t::REMOVE_ALL) {
      owners.remove_all(msg.sender_id, now, [&table](int id) { table.remove(id); });
      ++applied;
      continue;
    }
    const std::int64_t owner = owners.owner(entry.id, now);
    if (owner != 0 && owner != msg.sender_id) {
      reject(ObstacleRefusal::kOwner, [&] {
        return entry_name(i, entry) + "id " + std::to_string(entry.id) + " belongs to sender " +
               std::to_string(owner) + ", not to sender " + std::to_string(msg.sender_id);
      });
      continue;
    }
    if (entry.action == obstacle_t::REMOVE) {
      table.remove(entry.id);
      owners.erase(entry.id);
    } else {
      const ObstacleUpdate result =
          table.update(entry.id, obstacle_from_entry(entry, defaults, age), entry.lifetime, now);
      if (result == ObstacleUpdate::kFull) {
        reject(ObstacleRefusal::kFull, [&] {
          return entry_name(i, entry) + "no free slot: at most " +
                 std::to_string(ObstacleSet::kCapacity) + " obstacles";
        });
        continue;
      }
      if (result == ObstacleUpdate::kInvalid || result == ObstacleUpdate::kOverlaps) {
        reject(result == ObstacleUpdate::kOverlaps ? ObstacleRefusal::kOverlaps
                                                   : ObstacleRefusal::kInvalid,
               [&] { return entry_name(i, entry) + detail::refusal_text(table, result, 0); });
        continue;
      }
      owners.record(entry.id, msg.sender_id, entry.lifetime, now);
    }
    ++applied;
  }
  return applied;
}

}  // namespace dmpfield::nodes
