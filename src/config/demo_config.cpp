// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/config/demo_config.hpp"

#include <cmath>
#include <sstream>

#include "dmpfield/demo/csv.hpp"

namespace dmpfield {
namespace {

constexpr double kDurationTolerance = 1e-9;

std::string seconds(double value) {
  std::ostringstream text;
  text << value << " s";
  return text.str();
}

// duration and dt of a generated demonstration of type.
void sampling_keys(Schema<DemoKeys>& s, DemoType type) {
  const char* name = demo_type_name(type);
  s.number("duration", &DemoKeys::duration, "s", Range::positive(), "T")
      .required("2")
      .range_text("[2 `dt`, " + std::to_string(kMaxDemoSamples - 1) + " `dt`]")
      .when("type", name);
  s.number("dt", &DemoKeys::dt, "s", Range::positive(),
           "sample spacing; round(T/dt) + 1 samples, the last at T")
      .when("type", name);
}

void time_law_key(Schema<DemoKeys>& s, const char* type, const char* meaning) {
  s.choice("time_law", &DemoKeys::time_law,
           {{"linear", SlerpTimeLaw::kLinear}, {"cubic", SlerpTimeLaw::kCubic}}, meaning)
      .when("type", type);
}

// At least two steps of dt (the three samples a DMP needs) and at most kMaxDemoSamples samples.
void check_duration(const ConfigNode& section, const DemoKeys& k) {
  const double max_duration = static_cast<double>(kMaxDemoSamples - 1) * k.dt;
  if (k.duration < 2.0 * k.dt || k.duration > max_duration) {
    std::ostringstream expected;
    expected << "a number in [2 dt, " << kMaxDemoSamples - 1 << " dt] = [" << 2.0 * k.dt << ", "
             << max_duration << "] (at least 3 and at most " << kMaxDemoSamples << " samples)";
    section["duration"].fail(expected.str());
  }
}

void check_keys(const ConfigNode& section, const DemoKeys& k) {
  if (k.type == DemoType::kMinAccel) {
    const bool with_orientation = section.has("start_orientation") ||
                                  section.has("goal_orientation") || section.has("time_law");
    if (with_orientation && k.start.size() != 3) {
      section["start"].fail("a list of 3 numbers (a position with an orientation is a 3-D pose)");
    }
    // Both orientations (the message of the one missing).
    if (with_orientation && !k.start_orientation) section["start_orientation"].as_quaternion();
    if (with_orientation && !k.goal_orientation) section["goal_orientation"].as_quaternion();
  }
  if (k.type == DemoType::kCsv) {
    if (k.path.empty() && k.orientation_path.empty()) {
      section["path"].fail("a csv file of t, y1..yD (or orientation_path, or both)");
    }
    return;
  }
  check_duration(section, k);
}

Schema<DemoKeys> make_demo_schema() {
  Schema<DemoKeys> s("demo");
  s.choice("type", &DemoKeys::type,
           {{demo_type_name(DemoType::kMinAccel), DemoType::kMinAccel},
            {demo_type_name(DemoType::kSine), DemoType::kSine},
            {demo_type_name(DemoType::kSlerp), DemoType::kSlerp},
            {demo_type_name(DemoType::kCsv), DemoType::kCsv}},
           "the generator; each type accepts only its own keys (its table below)")
      .required("min_accel");
  // min_accel: cubic per dimension (report eq. 2.2), optionally with a SLERP orientation.
  s.list("start", &DemoKeys::start, ListSize::named("D", kMaxDemoDimensions), "position",
         Range::any(), "y(0)")
      .required("[0.5, 0, 0.5]")
      .when("type", "min_accel");
  s.list("goal", &DemoKeys::goal, ListSize::named("D"), "position", Range::any(), "y(T)")
      .required("[0.4, 0.1, 0.5]")
      .when("type", "min_accel");
  s.list("start_velocity", &DemoKeys::start_velocity, ListSize::named("D"), "position/s",
         Range::any(), "dy/dt at 0")
      .absent("zeros", "[0, 0, 0]")
      .when("type", "min_accel");
  s.list("goal_velocity", &DemoKeys::goal_velocity, ListSize::named("D"), "position/s",
         Range::any(), "dy/dt at T")
      .absent("zeros", "[0, 0, 0]")
      .when("type", "min_accel");
  sampling_keys(s, DemoType::kMinAccel);
  s.quaternion("start_orientation", &DemoKeys::start_orientation,
               "with `goal_orientation`: adds a SLERP orientation over the same samples, so the "
               "demonstration is a 6-DOF pose (D must be 3) learnt by a PoseDmp")
      .absent("none (a position only)", "[1, 0, 0, 0]")
      .when("type", "min_accel");
  s.quaternion("goal_orientation", &DemoKeys::goal_orientation, "the orientation at T")
      .absent("none", "[0, 0, 0, 1]")
      .when("type", "min_accel");
  time_law_key(s, "min_accel",
               "SLERP parameter s(t): `linear` t/T (report eq. 2.8), `cubic` 3u² − 2u³ (rest at "
               "both ends)");
  // sine: y_d(t) = offset_d + amplitude_d sin(2 pi frequency_d t + phase_d).
  s.list("amplitude", &DemoKeys::amplitude, ListSize::named("D", kMaxDemoDimensions), "position",
         Range::any(), "fixes D")
      .required("[1, 0.5, 0.2]")
      .when("type", "sine");
  s.list("frequency", &DemoKeys::frequency, ListSize::named("D"), "Hz", Range::any(),
         "1/(2 pi) gives sin(t)")
      .required("[0.5, 0.5, 1]")
      .when("type", "sine");
  s.list("phase", &DemoKeys::phase, ListSize::named("D"), "rad", Range::any(), "")
      .absent("zeros", "[0, 1.5707963, 0]")
      .when("type", "sine");
  s.list("offset", &DemoKeys::offset, ListSize::named("D"), "position", Range::any(), "")
      .absent("zeros", "[0.5, 0, 0.5]")
      .when("type", "sine");
  sampling_keys(s, DemoType::kSine);
  // slerp: orientation only (report eq. 2.8).
  s.quaternion("start_orientation", &DemoKeys::start_orientation, "q(0)")
      .required("[1, 0, 0, 0]")
      .when("type", "slerp");
  s.quaternion("goal_orientation", &DemoKeys::goal_orientation,
               "q(T), reached on the shortest rotation")
      .required("[0, 0, 0, 1]")
      .when("type", "slerp");
  time_law_key(s, "slerp", "as for `min_accel`");
  sampling_keys(s, DemoType::kSlerp);
  // csv: recorded demonstrations.
  s.path("path", &DemoKeys::path,
         "rows `t, y1, ..., yD` (comma separated, optional header row, `#` comments); "
         "velocities and accelerations by finite differences")
      .absent("none (an orientation only)", "demos/line.csv")
      .when("type", "csv");
  s.path("orientation_path", &DemoKeys::orientation_path,
         "rows `t, qw, qx, qy, qz` (each unit to 1e-3, normalised)")
      .absent("none (a position only)", "demos/turn.csv")
      .when("type", "csv");
  s.validate(check_keys);
  return s;
}

// The csv file under key: a regular file within kMaxDemoFileBytes, read by load; the result has at
// most kMaxDemoSamples samples.
template <class Load>
auto csv_part(const ConfigNode& section, const std::string& key, Load&& load) {
  const ConfigNode node = section[key];
  const std::string path = section.input_file(key, kMaxDemoFileBytes);
  auto trajectory = node.checked([&] {
    auto part = load(path);
    part.validate();
    return part;
  });
  if (trajectory.size() > kMaxDemoSamples) {
    node.fail_with(path + " has " + std::to_string(trajectory.size()) +
                   " samples, expected at most " + std::to_string(kMaxDemoSamples));
  }
  return trajectory;
}

// The list, or zeros of size when the key was absent.
Eigen::VectorXd or_zeros(const Eigen::VectorXd& v, Eigen::Index size) {
  return v.size() == 0 ? Eigen::VectorXd::Zero(size) : v;
}

OrientationTrajectory slerp_part(const ConfigNode& section, const DemoKeys& k) {
  return section.checked([&] {
    return slerp_trajectory(*k.start_orientation, *k.goal_orientation, k.duration, k.dt,
                            k.time_law);
  });
}

Demonstration csv(const ConfigNode& section, const DemoKeys& k) {
  Demonstration demo;
  demo.type = DemoType::kCsv;
  if (!k.path.empty()) {
    demo.position = csv_part(section, "path", load_trajectory_csv);
    if (demo.position->dimensions() > kMaxDemoDimensions) {
      section["path"].fail_with("has " + std::to_string(demo.position->dimensions()) +
                                " position columns, expected at most " +
                                std::to_string(kMaxDemoDimensions));
    }
  }
  if (!k.orientation_path.empty()) {
    const ConfigNode key = section["orientation_path"];
    demo.orientation = csv_part(section, "orientation_path", load_orientation_csv);
    if (demo.position) {
      if (demo.position->dimensions() != 3) {
        section["path"].fail_with("has " + std::to_string(demo.position->dimensions()) +
                                  " position columns, expected 3 (a position with an "
                                  "orientation is a 3-D pose)");
      }
      if (std::fabs(demo.position->duration() - demo.orientation->duration()) >
          kDurationTolerance) {
        key.fail_with("the orientation lasts " + seconds(demo.orientation->duration()) +
                      ", expected the " + seconds(demo.position->duration()) + " of " +
                      section["path"].path());
      }
    }
  }
  return demo;
}

Demonstration build(const ConfigNode& section, const DemoKeys& k) {
  Demonstration demo;
  demo.type = k.type;
  switch (k.type) {
    case DemoType::kMinAccel: {
      const Eigen::Index dims = k.start.size();
      demo.position = section.checked([&] {
        return min_accel_trajectory(k.start, k.goal, or_zeros(k.start_velocity, dims),
                                    or_zeros(k.goal_velocity, dims), k.duration, k.dt);
      });
      if (k.start_orientation) demo.orientation = slerp_part(section, k);
      return demo;
    }
    case DemoType::kSine: {
      const Eigen::Index dims = k.amplitude.size();
      demo.position = section.checked([&] {
        return sine_trajectory(k.amplitude, k.frequency, or_zeros(k.phase, dims),
                               or_zeros(k.offset, dims), k.duration, k.dt);
      });
      return demo;
    }
    case DemoType::kSlerp:
      demo.orientation = slerp_part(section, k);
      return demo;
    case DemoType::kCsv:
      return csv(section, k);
  }
  section["type"].fail("one of: min_accel, sine, slerp, csv");
}

}  // namespace

const char* demo_type_name(DemoType type) {
  switch (type) {
    case DemoType::kMinAccel:
      return "min_accel";
    case DemoType::kSine:
      return "sine";
    case DemoType::kSlerp:
      return "slerp";
    case DemoType::kCsv:
      return "csv";
  }
  return "";
}

const Schema<DemoKeys>& demo_schema() {
  static const Schema<DemoKeys> schema = make_demo_schema();
  return schema;
}

std::vector<TableDoc> demo_tables() { return demo_schema().doc("demo").split("type"); }

Demonstration parse_demonstration(const ConfigNode& section) {
  if (!section.defined()) section.fail("a map describing the demonstration (type: ..., ...)");
  DemoKeys keys;
  demo_schema().read(section, keys);
  return build(section, keys);
}

}  // namespace dmpfield
