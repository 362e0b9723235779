#include "dmpfield/config/demo_config.hpp"

#include <cmath>
#include <sstream>

#include "dmpfield/demo/csv.hpp"
#include "dmpfield/demo/generators.hpp"

namespace dmpfield {
namespace {

constexpr double kDefaultDemoDt = 0.001;
constexpr double kDurationTolerance = 1e-9;

std::string seconds(double value) {
  std::ostringstream text;
  text << value << " s";
  return text.str();
}

// The list under key with `size` numbers (as many as the list at size_of), zeros when absent.
Eigen::VectorXd vector_or_zeros(const ConfigNode& section, const std::string& key, int size,
                                const std::string& size_of) {
  if (!section.has(key)) return Eigen::VectorXd::Zero(size);
  return section.vector(key, size, size_of);
}

// The time step and the duration (s) of a generated demonstration.
struct Sampling {
  double dt;
  double duration;
};

// dt, then the duration: at least two steps of dt, the three samples a DMP needs, and at most
// kMaxDemoSamples samples.
Sampling demo_sampling(const ConfigNode& section) {
  const double dt = section.number("dt", kDefaultDemoDt, Range::positive());
  const double duration = section.number("duration", Range::positive());
  const double max_duration = static_cast<double>(kMaxDemoSamples - 1) * dt;
  if (duration < 2.0 * dt || duration > max_duration) {
    std::ostringstream expected;
    expected << "a number in [2 dt, " << kMaxDemoSamples - 1 << " dt] = [" << 2.0 * dt << ", "
             << max_duration << "] (at least 3 and at most " << kMaxDemoSamples << " samples)";
    section["duration"].fail(expected.str());
  }
  return {dt, duration};
}

// The list under key that fixes D: at most kMaxDemoDimensions numbers.
Eigen::VectorXd dimensions_list(const ConfigNode& section, const std::string& key) {
  const ConfigNode list = section[key];
  if (list.is_sequence() && !list.is_null() &&
      static_cast<int>(list.elements().size()) > kMaxDemoDimensions) {
    list.fail("a list of at most " + std::to_string(kMaxDemoDimensions) + " numbers");
  }
  return list.as_vector();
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

OrientationTrajectory slerp_part(const ConfigNode& section, const Sampling& sampling) {
  const Eigen::Quaterniond q0 = section.quaternion("start_orientation");
  const Eigen::Quaterniond q1 = section.quaternion("goal_orientation");
  const SlerpTimeLaw law =
      section.choice("time_law", SlerpTimeLaw::kLinear,
                     {{"linear", SlerpTimeLaw::kLinear}, {"cubic", SlerpTimeLaw::kCubic}});
  return section.checked(
      [&] { return slerp_trajectory(q0, q1, sampling.duration, sampling.dt, law); });
}

Demonstration min_accel(const ConfigNode& section) {
  section.reject_unknown_keys({"type", "start", "goal", "start_velocity", "goal_velocity",
                               "duration", "dt", "start_orientation", "goal_orientation",
                               "time_law"});
  const bool with_orientation = section.has("start_orientation") ||
                                section.has("goal_orientation") || section.has("time_law");
  const Eigen::VectorXd start = dimensions_list(section, "start");
  const int dims = static_cast<int>(start.size());
  if (with_orientation && dims != 3) {
    section["start"].fail("a list of 3 numbers (a position with an orientation is a 3-D pose)");
  }
  const std::string start_key = section["start"].path();
  const Eigen::VectorXd goal = section.vector("goal", dims, start_key);
  const Eigen::VectorXd v0 = vector_or_zeros(section, "start_velocity", dims, start_key);
  const Eigen::VectorXd v1 = vector_or_zeros(section, "goal_velocity", dims, start_key);
  const Sampling sampling = demo_sampling(section);
  Demonstration demo;
  demo.type = DemoType::kMinAccel;
  demo.position = section.checked(
      [&] { return min_accel_trajectory(start, goal, v0, v1, sampling.duration, sampling.dt); });
  if (with_orientation) demo.orientation = slerp_part(section, sampling);
  return demo;
}

Demonstration sine(const ConfigNode& section) {
  section.reject_unknown_keys(
      {"type", "amplitude", "frequency", "phase", "offset", "duration", "dt"});
  const Eigen::VectorXd amplitude = dimensions_list(section, "amplitude");
  const int dims = static_cast<int>(amplitude.size());
  const std::string amplitude_key = section["amplitude"].path();
  const Eigen::VectorXd frequency = section.vector("frequency", dims, amplitude_key);
  const Eigen::VectorXd phase = vector_or_zeros(section, "phase", dims, amplitude_key);
  const Eigen::VectorXd offset = vector_or_zeros(section, "offset", dims, amplitude_key);
  const Sampling sampling = demo_sampling(section);
  Demonstration demo;
  demo.type = DemoType::kSine;
  demo.position = section.checked([&] {
    return sine_trajectory(amplitude, frequency, phase, offset, sampling.duration, sampling.dt);
  });
  return demo;
}

Demonstration slerp(const ConfigNode& section) {
  section.reject_unknown_keys(
      {"type", "start_orientation", "goal_orientation", "time_law", "duration", "dt"});
  Demonstration demo;
  demo.type = DemoType::kSlerp;
  demo.orientation = slerp_part(section, demo_sampling(section));
  return demo;
}

Demonstration csv(const ConfigNode& section) {
  section.reject_unknown_keys({"type", "path", "orientation_path"});
  if (!section.has("path") && !section.has("orientation_path")) {
    section["path"].fail("a csv file of t, y1..yD (or orientation_path, or both)");
  }
  Demonstration demo;
  demo.type = DemoType::kCsv;
  if (section.has("path")) {
    demo.position = csv_part(section, "path", load_trajectory_csv);
    if (demo.position->dimensions() > kMaxDemoDimensions) {
      section["path"].fail_with("has " + std::to_string(demo.position->dimensions()) +
                                " position columns, expected at most " +
                                std::to_string(kMaxDemoDimensions));
    }
  }
  if (section.has("orientation_path")) {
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

}  // namespace

Demonstration parse_demonstration(const ConfigNode& section) {
  if (!section.defined()) section.fail("a map describing the demonstration (type: ..., ...)");
  const DemoType type = section.choice<DemoType>("type", {{"min_accel", DemoType::kMinAccel},
                                                          {"sine", DemoType::kSine},
                                                          {"slerp", DemoType::kSlerp},
                                                          {"csv", DemoType::kCsv}});
  switch (type) {
    case DemoType::kMinAccel:
      return min_accel(section);
    case DemoType::kSine:
      return sine(section);
    case DemoType::kSlerp:
      return slerp(section);
    case DemoType::kCsv:
      return csv(section);
  }
  section["type"].fail("one of: min_accel, sine, slerp, csv");
}

}  // namespace dmpfield
