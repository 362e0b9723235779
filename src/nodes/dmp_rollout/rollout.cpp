// SPDX-License-Identifier: BSD-3-Clause
#include "dmp_rollout/rollout.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "common/json_writer.hpp"
#include "dmpfield/dmp/quaternion.hpp"

namespace dmpfield::rollout {
namespace {

// Rows with t / time_scale up to the demonstration's end (plus this) are compared with it.
constexpr double kTimeTolerance = 1e-9;

// The parts of a rollout's state that the recorder reads; null where the DMP has no such part.
struct StateView {
  const Eigen::VectorXd* y = nullptr;
  const Eigen::VectorXd* dy = nullptr;
  const Eigen::VectorXd* goal = nullptr;
  const Eigen::Quaterniond* q = nullptr;
  const Eigen::Vector3d* omega = nullptr;
  const Eigen::Quaterniond* goal_q = nullptr;
};

StateView view(const DiscreteDmpRollout& r) {
  return {&r.position(), &r.velocity(), &r.goal(), nullptr, nullptr, nullptr};
}

StateView view(const RhythmicDmpRollout& r) {
  return {&r.position(), &r.velocity(), &r.anchor(), nullptr, nullptr, nullptr};
}

StateView view(const QuaternionDmpRollout& r) {
  return {nullptr, nullptr, nullptr, &r.orientation(), &r.angular_velocity(), &r.goal()};
}

StateView view(const PoseDmpRollout& r) {
  return {&r.position().position(),
          &r.position().velocity(),
          &r.position().goal(),
          &r.orientation().orientation(),
          &r.orientation().angular_velocity(),
          &r.orientation().goal()};
}

Status advance(DiscreteDmpRollout& r, double dt, const Eigen::VectorXd& coupling) {
  return r.step(dt, coupling);
}

Status advance(RhythmicDmpRollout& r, double dt, const Eigen::VectorXd& coupling) {
  return r.step(dt, coupling);
}

Status advance(QuaternionDmpRollout& r, double dt, const Eigen::VectorXd&) { return r.step(dt); }

Status advance(PoseDmpRollout& r, double dt, const Eigen::VectorXd& coupling) {
  return r.step(dt, Eigen::Vector3d(coupling));
}

bool finite(const StateView& s) {
  return (s.y == nullptr || (s.y->allFinite() && s.dy->allFinite())) &&
         (s.q == nullptr || (s.q->coeffs().allFinite() && s.omega->allFinite()));
}

// Obstacles as they are at time t (s) when they start at `initial` and keep their velocity.
void move_to(const std::vector<Obstacle>& initial, double t, std::vector<Obstacle>& moved) {
  for (std::size_t i = 0; i < initial.size(); ++i) {
    moved[i].position = initial[i].position + t * initial[i].velocity;
  }
}

double demo_min_clearance(const Trajectory& demo, const std::vector<Obstacle>& obstacles) {
  std::vector<Obstacle> moved = obstacles;
  double clearance = std::numeric_limits<double>::infinity();
  Eigen::VectorXd y(demo.dimensions());
  for (int j = 0; j < demo.size(); ++j) {
    move_to(obstacles, demo.t[j] - demo.t[0], moved);
    y = demo.y.row(j).transpose();
    clearance =
        std::min(clearance, min_surface_distance(moved.data(), static_cast<int>(moved.size()), y));
  }
  return clearance;
}

// Writes the CSV rows and keeps the running measures of the summary.
class Recorder {
 public:
  Recorder(const Experiment& experiment, std::ostream& csv, int digits)
      : digits_(digits),
        demo_(experiment.demo),
        time_scale_(experiment.dmp.time_scale),
        rhythmic_(experiment.dmp.type == DmpType::kRhythmic),
        period_(experiment.period),
        csv_(csv) {
    for (std::size_t i = 0; i < experiment.obstacles.size(); ++i) {
      if (!experiment.obstacles[i].velocity.isZero(0.0)) moving_.push_back(i);
    }
    const std::vector<std::string> columns = csv_columns(experiment);
    row_.resize(columns.size());
    for (std::size_t c = 0; c < columns.size(); ++c) csv_ << (c == 0 ? "" : ",") << columns[c];
    csv_ << '\n';
  }

  void record(double t, const StateView& state, const std::vector<Obstacle>& obstacles) {
    std::size_t col = 0;
    auto put = [&](double value) { row_[col++] = value; };
    put(t);
    if (state.y != nullptr) {
      for (double value : *state.y) put(value);
      for (double value : *state.dy) put(value);
    }
    if (state.q != nullptr) {
      for (double value : {state.q->w(), state.q->x(), state.q->y(), state.q->z()}) put(value);
      for (double value : *state.omega) put(value);
    }
    // A rhythmic DMP is compared at the same phase of every cycle with the demonstration scaled
    // by its amplitude about its anchor: g + r (y_demo - g_demo).
    const double demo_time = rhythmic_ ? std::fmod(t / time_scale_, period_) : t / time_scale_;
    const bool compared = rhythmic_ || demo_time <= demo_.duration() + kTimeTolerance;
    if (state.y != nullptr) {
      Eigen::VectorXd y_demo = sample_position(*demo_.position, demo_.position->t[0] + demo_time);
      if (rhythmic_) {
        y_demo = *state.goal + reference_amplitude_.cwiseProduct(y_demo - reference_anchor_);
        track_cycles(*state.y);
      }
      for (double value : y_demo) put(value);
      if (compared) {
        const double deviation = (*state.y - y_demo).norm();
        sum_squared_ += deviation * deviation;
        max_deviation_ = std::max(max_deviation_, deviation);
      }
      if (!obstacles.empty()) {
        clearance_ = std::min(
            clearance_,
            min_surface_distance(obstacles.data(), static_cast<int>(obstacles.size()), *state.y));
      }
    }
    if (state.q != nullptr) {
      const Eigen::Quaterniond q_demo =
          sample_orientation(*demo_.orientation, demo_.orientation->t[0] + demo_time);
      for (double value : {q_demo.w(), q_demo.x(), q_demo.y(), q_demo.z()}) put(value);
      if (compared) {
        const double angle = angle_between(*state.q, q_demo);
        sum_squared_angle_ += angle * angle;
        max_angle_ = std::max(max_angle_, angle);
      }
    }
    for (std::size_t i : moving_) {
      for (double value : obstacles[i].position) put(value);
    }
    if (compared) ++compared_;
    ++rows_;
    char text[32];
    for (std::size_t c = 0; c < row_.size(); ++c) {
      std::snprintf(text, sizeof(text), "%.*g", digits_, row_[c]);
      csv_ << (c == 0 ? "" : ",") << text;
    }
    csv_ << '\n';
  }

  // The rhythmic rollout's amplitude (now) and the demonstration's anchor, for the comparison.
  void set_reference(const Eigen::VectorXd& amplitude, const Eigen::VectorXd& demo_anchor) {
    reference_amplitude_ = amplitude;
    reference_anchor_ = demo_anchor;
  }

  // The largest |y(t) - y(t - P)| over t >= 2 P so far (NaN before), P the rollout's period (s)
  // and y(t - P) interpolated linearly between steps of dt: each cycle after the first against
  // the one before.
  double cycle_deviation() const { return cycle_deviation_; }

  // The rhythmic rollout's period (s) and step (s), before the first record().
  void set_cycle(double period, double dt) {
    lag_ = period / dt;
    ring_size_ = static_cast<long>(std::ceil(lag_)) + 2;
  }
  // Keeps the last ring_size_ positions (a ring) and updates cycle_deviation_ from step 2 P on.
  void track_cycles(const Eigen::VectorXd& y) {
    if (ring_size_ == 0) return;
    const long dims = static_cast<long>(y.size());
    if (ring_.empty()) ring_.assign(static_cast<std::size_t>(ring_size_ * dims), 0.0);
    const long k = step_++;
    const auto slot = [&](long index) { return ring_.data() + (index % ring_size_) * dims; };
    double* now = slot(k);
    for (long d = 0; d < dims; ++d) now[d] = y[d];
    if (static_cast<double>(k) < 2.0 * lag_) return;
    const double back = static_cast<double>(k) - lag_;
    const long j = static_cast<long>(std::floor(back));
    const double s = back - static_cast<double>(j);
    const double* a = slot(j);
    const double* b = slot(j + 1);
    double squared = 0.0;
    for (long d = 0; d < dims; ++d) {
      const double e = now[d] - ((1.0 - s) * a[d] + s * b[d]);
      squared += e * e;
    }
    const double deviation = std::sqrt(squared);
    cycle_deviation_ =
        std::isnan(cycle_deviation_) ? deviation : std::max(cycle_deviation_, deviation);
  }

  Summary finish(const Experiment& experiment, const StateView& state, double tau) {
    Summary s;
    s.dimensions = state.y != nullptr ? demo_.dimensions() : 0;
    s.orientation = state.q != nullptr;
    s.steps = rows_ - 1;
    s.dt = experiment.rollout.dt;
    s.duration = static_cast<double>(s.steps) * s.dt;
    s.tau = tau;
    s.demo_duration = demo_.duration();
    const double n = static_cast<double>(std::max<long long>(compared_, 1));
    if (state.y != nullptr) {
      s.rmse_to_demo = std::sqrt(sum_squared_ / n);
      s.max_deviation_from_demo = max_deviation_;
      s.goal_error = (*state.y - *state.goal).norm();
      s.end_speed = state.dy->norm();
      if (!experiment.obstacles.empty()) {
        s.min_clearance = clearance_;
        s.demo_min_clearance = demo_min_clearance(*demo_.position, experiment.obstacles);
      }
    }
    if (state.q != nullptr) {
      s.goal_angle_error_rad = angle_between(*state.q, *state.goal_q);
      s.rmse_angle_to_demo_rad = std::sqrt(sum_squared_angle_ / n);
      s.max_angle_deviation_rad = max_angle_;
    }
    return s;
  }

 private:
  const int digits_;  // significant digits of the CSV's numbers
  const Demonstration& demo_;
  double time_scale_;
  bool rhythmic_;
  double period_;  // s, the demonstration's (rhythmic)
  Eigen::VectorXd reference_amplitude_, reference_anchor_;
  // Rhythmic: the period in steps, the ring of the last ring_size_ positions (D each), the steps
  // recorded and the largest cycle-to-cycle deviation so far.
  double lag_ = 0.0;
  long ring_size_ = 0;
  std::vector<double> ring_;
  long step_ = 0;
  double cycle_deviation_ = Summary::kNone;
  std::ostream& csv_;
  std::vector<std::size_t> moving_;
  std::vector<double> row_;
  long long rows_ = 0;
  long long compared_ = 0;
  double sum_squared_ = 0.0;
  double max_deviation_ = 0.0;
  double sum_squared_angle_ = 0.0;
  double max_angle_ = 0.0;
  double clearance_ = std::numeric_limits<double>::infinity();
};

// The detector's thresholds: the dmp section's, or the defaults relative to the motion (2 % of
// the mean speed |g - y0| / tau, 0.1 tau, 1 % of |g - y0|; |g - y0| floored at 1e-9).
ProgressSettings progress_settings(const DmpConfig& dmp, double distance, double tau) {
  const double d = std::max(distance, 1e-9);
  ProgressSettings p;
  p.stall_speed = std::isnan(dmp.stall_speed) ? 0.02 * d / tau : dmp.stall_speed;
  p.stall_time = std::isnan(dmp.stall_time) ? 0.1 * tau : dmp.stall_time;
  p.goal_tolerance = std::isnan(dmp.goal_tolerance) ? 0.01 * d : dmp.goal_tolerance;
  return p;
}

template <class R>
Summary run(const Experiment& experiment, R& rollout, std::ostream& csv, int digits) {
  const RolloutConfig& config = experiment.rollout;
  const long long steps = config.steps();
  const StateView state = view(rollout);
  std::vector<Obstacle> obstacles = experiment.obstacles;
  const int count = static_cast<int>(obstacles.size());
  Eigen::VectorXd coupling = Eigen::VectorXd::Zero(std::max(experiment.demo.dimensions(), 1));
  Recorder recorder(experiment, csv, digits);
  if constexpr (std::is_same_v<R, RhythmicDmpRollout>) {
    recorder.set_reference(rollout.amplitude(), rollout.model().demo_anchor());
    recorder.set_cycle(rollout.period(), config.dt);
  }
  ProgressSettings progress;
  if (state.y != nullptr) {
    progress = progress_settings(experiment.dmp, (*state.goal - *state.y).norm(), rollout.tau());
  }
  ProgressMonitor monitor(progress, std::max(experiment.demo.dimensions(), 1));
  for (long long k = 0;; ++k) {
    const double t = static_cast<double>(k) * config.dt;
    recorder.record(t, state, obstacles);
    if (state.y != nullptr) {
      monitor.update(t, *state.y, *state.goal, obstacles.data(), count);
    }
    if (k == steps) break;
    if (state.y != nullptr)
      obstacle_coupling(obstacles.data(), count, *state.y, *state.dy, coupling, *state.goal);
    if (advance(rollout, config.dt, coupling) != Status::kOk || !finite(state)) {
      std::ostringstream message;
      message << "the rollout diverged at t = " << t + config.dt
              << " s (non-finite state); try a smaller rollout.dt or more dmp.substeps";
      throw std::runtime_error(message.str());
    }
    for (Obstacle& obstacle : obstacles) obstacle.advance(config.dt);
  }
  if (!csv) throw std::runtime_error("cannot write the CSV file");
  Summary summary = recorder.finish(experiment, state, rollout.tau());
  if constexpr (std::is_same_v<R, RhythmicDmpRollout>) {
    // No goal, no outcome: the period, the cycles and how well they repeat.
    summary.rhythmic = true;
    summary.period = rollout.period();
    summary.cycles = rollout.cycles();
    summary.cycle_deviation = recorder.cycle_deviation();
    summary.goal_error = Summary::kNone;
    return summary;
  }
  if (state.y != nullptr) {
    summary.has_outcome = true;
    summary.outcome = monitor.report();
    summary.progress = progress;
  }
  return summary;
}

void require(Status status, const char* what) {
  if (status != Status::kOk) throw std::runtime_error(std::string("cannot set the ") + what);
}

}  // namespace

std::vector<std::string> csv_columns(const Experiment& experiment) {
  const int dims = experiment.demo.dimensions();
  const bool orientation = experiment.demo.orientation.has_value();
  std::vector<std::string> c = {"t"};
  for (const char* prefix : {"y", "v"}) {
    for (int d = 1; d <= dims; ++d) c.push_back(prefix + std::to_string(d));
  }
  if (orientation) {
    for (const char* name : {"qw", "qx", "qy", "qz", "wx", "wy", "wz"}) c.push_back(name);
  }
  for (int d = 1; d <= dims; ++d) c.push_back("demo_y" + std::to_string(d));
  if (orientation) {
    for (const char* name : {"demo_qw", "demo_qx", "demo_qy", "demo_qz"}) c.push_back(name);
  }
  for (std::size_t i = 0; i < experiment.obstacles.size(); ++i) {
    if (experiment.obstacles[i].velocity.isZero(0.0)) continue;
    for (int d = 1; d <= dims; ++d) {
      c.push_back("o" + std::to_string(i + 1) + "_x" + std::to_string(d));
    }
  }
  return c;
}

Summary simulate(const Experiment& experiment, const LearnedDmp& dmp, std::ostream& csv,
                 int csv_digits) {
  const RolloutConfig& c = experiment.rollout;
  const double time_scale = experiment.dmp.time_scale;
  if (dmp.rhythmic) {
    // Anchor g and amplitude r as configured; the default start is the demonstration's first
    // sample mapped onto that cycle, g + r (y0 - g_demo), with velocity r dy0 / time_scale.
    RhythmicDmpRollout rollout(*dmp.rhythmic, time_scale);
    const RhythmicDmp& m = *dmp.rhythmic;
    const RhythmicKeys& k = experiment.dmp.rhythmic;
    const Eigen::VectorXd anchor =
        k.anchor.size() == 0 ? m.demo_anchor() : Eigen::VectorXd(k.anchor);
    require(rollout.set_anchor(anchor), "anchor");
    require(rollout.set_amplitude(k.amplitude), "amplitude");
    const Eigen::VectorXd start = anchor + k.amplitude * (m.demo_start() - m.demo_anchor());
    const Eigen::VectorXd velocity = k.amplitude * m.demo_start_velocity() / time_scale;
    require(rollout.reset(c.start.value_or(start), c.start_velocity.value_or(velocity), 0.0),
            "start state");
    return run(experiment, rollout, csv, csv_digits);
  }
  if (dmp.pose) {
    PoseDmpRollout rollout(*dmp.pose, time_scale);
    const DiscreteDmp& p = dmp.pose->position();
    const QuaternionDmp& o = dmp.pose->orientation();
    if (c.start || c.start_velocity || c.start_orientation || c.start_angular_velocity) {
      require(
          rollout.reset(c.start.value_or(p.demo_start()),
                        c.start_velocity.value_or(p.demo_start_velocity() / time_scale),
                        c.start_orientation.value_or(o.demo_start()),
                        c.start_angular_velocity.value_or(o.demo_start_velocity() / time_scale)),
          "start state");
    }
    if (c.goal || c.goal_orientation) {
      require(rollout.set_goal(c.goal.value_or(p.demo_goal()),
                               c.goal_orientation.value_or(o.demo_goal())),
              "goal");
    }
    return run(experiment, rollout, csv, csv_digits);
  }
  if (dmp.position) {
    DiscreteDmpRollout rollout(*dmp.position, time_scale);
    const DiscreteDmp& p = *dmp.position;
    if (c.start || c.start_velocity) {
      require(rollout.reset(c.start.value_or(p.demo_start()),
                            c.start_velocity.value_or(p.demo_start_velocity() / time_scale)),
              "start state");
    }
    if (c.goal) require(rollout.set_goal(*c.goal), "goal");
    return run(experiment, rollout, csv, csv_digits);
  }
  QuaternionDmpRollout rollout(*dmp.orientation, time_scale);
  const QuaternionDmp& o = *dmp.orientation;
  if (c.start_orientation || c.start_angular_velocity) {
    require(rollout.reset(c.start_orientation.value_or(o.demo_start()),
                          c.start_angular_velocity.value_or(o.demo_start_velocity() / time_scale)),
            "start state");
  }
  if (c.goal_orientation) require(rollout.set_goal(*c.goal_orientation), "goal");
  return run(experiment, rollout, csv, csv_digits);
}

Eigen::VectorXd sample_position(const Trajectory& demo, double t) {
  const Eigen::VectorXd& times = demo.t;
  const int last = demo.size() - 1;
  if (t <= times[0]) return demo.y.row(0).transpose();
  if (t >= times[last]) return demo.y.row(last).transpose();
  const int j =
      static_cast<int>(std::upper_bound(times.data(), times.data() + last + 1, t) - times.data()) -
      1;
  const double s = (t - times[j]) / (times[j + 1] - times[j]);
  return ((1.0 - s) * demo.y.row(j) + s * demo.y.row(j + 1)).transpose();
}

Eigen::Quaterniond sample_orientation(const OrientationTrajectory& demo, double t) {
  const Eigen::VectorXd& times = demo.t;
  const int last = demo.size() - 1;
  if (t <= times[0]) return demo.q[0].normalized();
  if (t >= times[last]) return demo.q[last].normalized();
  const int j =
      static_cast<int>(std::upper_bound(times.data(), times.data() + last + 1, t) - times.data()) -
      1;
  const double s = (t - times[j]) / (times[j + 1] - times[j]);
  return slerp(demo.q[j].normalized(), demo.q[j + 1].normalized(), s);
}

std::ofstream open_csv(const std::string& path) {
  const std::filesystem::path file(path);
  std::error_code error;
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), error);
  if (error) {
    throw std::runtime_error(path + ": cannot create the folder " + file.parent_path().string() +
                             " (" + error.message() + ")");
  }
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot open the CSV file for writing");
  return out;
}

std::string summary_json(const Summary& s, const std::string& config, const std::string& csv) {
  nodes::JsonWriter json;
  json.field("config", config);
  json.field("csv", csv);
  json.field("dimensions", static_cast<long long>(s.dimensions));
  json.boolean("orientation", s.orientation);
  json.field("steps", s.steps);
  json.field("dt", s.dt);
  json.field("duration", s.duration);
  json.field("tau", s.tau);
  json.field("demo_duration", s.demo_duration);
  json.field("rmse_to_demo", s.rmse_to_demo);
  json.field("max_deviation_from_demo", s.max_deviation_from_demo);
  json.field("goal_error", s.goal_error);
  json.field("end_speed", s.end_speed);
  json.field("min_clearance", s.min_clearance);
  json.field("demo_min_clearance", s.demo_min_clearance);
  json.field("goal_angle_error_rad", s.goal_angle_error_rad);
  json.field("rmse_angle_to_demo_rad", s.rmse_angle_to_demo_rad);
  json.field("max_angle_deviation_rad", s.max_angle_deviation_rad);
  json.field("period", s.period);
  json.field("cycles", s.cycles);
  json.field("cycle_deviation", s.cycle_deviation);
  if (s.has_outcome) {
    const OutcomeReport& o = s.outcome;
    json.field("outcome", std::string(to_string(o.outcome)));
    json.boolean("goal_blocked", o.goal_blocked);
    json.field("outcome_time", o.time);
    json.numbers("outcome_position", o.position.data(), o.position.size());
    json.field("outcome_goal_distance", o.goal_distance);
    json.field("outcome_obstacle", o.obstacle >= 0 ? static_cast<double>(o.obstacle) : kNoObstacle);
    json.field("outcome_clearance", o.clearance);
    json.field("stall_speed", s.progress.stall_speed);
    json.field("stall_time", s.progress.stall_time);
    json.field("goal_tolerance", s.progress.goal_tolerance);
  } else {
    json.field("outcome", Summary::kNone);
  }
  return json.finish();
}

void print_summary(std::ostream& out, const Experiment& experiment, const Summary& s,
                   const std::string& csv) {
  const DmpParameters& p = experiment.dmp.parameters;
  out << "dmp-rollout " << experiment.root.source() << "\n";
  out << "  demonstration: " << demo_type_name(experiment.demo.type) << ", ";
  if (s.dimensions > 0) out << s.dimensions << "-D position";
  if (s.dimensions > 0 && s.orientation) out << " + ";
  if (s.orientation) out << "orientation";
  out << ", T = " << s.demo_duration << " s\n";
  if (s.rhythmic) {
    out << "  DMP: rhythmic, alpha_z " << p.alpha_z << ", beta_z " << p.beta() << ", N "
        << p.n_basis << ", period " << experiment.period << " s"
        << (std::isnan(experiment.dmp.rhythmic.period) ? " (estimated)" : "") << ", amplitude "
        << experiment.dmp.rhythmic.amplitude << ", tau " << s.tau << " s\n";
  } else {
    out << "  DMP: alpha_z " << p.alpha_z << ", beta_z " << p.beta() << ", alpha_x " << p.alpha_x
        << ", N " << p.n_basis << ", forcing_scaling " << to_string(p.forcing_scaling)
        << ", forcing_gate " << to_string(p.forcing_gate) << ", tau " << s.tau << " s\n";
  }
  out << "  rollout: " << s.steps << " steps of " << s.dt << " s (" << s.duration << " s), "
      << experiment.obstacles.size() << " obstacle(s)\n";
  if (s.rhythmic) {
    out << "  rhythmic: " << s.cycles << " cycles of " << s.period << " s, rmse to the scaled demo "
        << s.rmse_to_demo << ", max deviation " << s.max_deviation_from_demo
        << ", cycle-to-cycle deviation after the first cycle " << s.cycle_deviation << "\n";
  } else if (s.dimensions > 0) {
    out << "  position: rmse to demo " << s.rmse_to_demo << ", max deviation "
        << s.max_deviation_from_demo << ", goal error " << s.goal_error << ", end speed "
        << s.end_speed << "\n";
  }
  if (s.has_outcome) {
    const OutcomeReport& o = s.outcome;
    out << "  outcome: " << to_string(o.outcome)
        << (o.goal_blocked ? " (goal inside obstacle " : "");
    if (o.goal_blocked) out << o.obstacle << ")";
    out << " at t = " << o.time << " s, " << o.goal_distance << " from the goal";
    if (o.obstacle >= 0) out << ", obstacle " << o.obstacle << " at " << o.clearance;
    out << "\n";
  }
  if (std::isfinite(s.min_clearance)) {
    out << "  clearance: min " << s.min_clearance
        << " (the demonstration's: " << s.demo_min_clearance << ")\n";
  }
  if (s.orientation) {
    out << "  orientation: rmse to demo " << s.rmse_angle_to_demo_rad << " rad, max deviation "
        << s.max_angle_deviation_rad << " rad, goal error " << s.goal_angle_error_rad << " rad\n";
  }
  out << "  csv: " << csv << "\n";
}

}  // namespace dmpfield::rollout
