// SPDX-License-Identifier: BSD-3-Clause
#include "dmp_learn/learn.hpp"

#include <lcm/eventlog.h>
#include <sodium.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "common/bounded_decode.hpp"
#include "common/command_line.hpp"
#include "common/json_writer.hpp"
#include "dmpfield/config/config_node.hpp"
#include "dmpfield/config/data_dir.hpp"
#include "dmpfield/config/dmp_config.hpp"
#include "dmpfield/config/model_file.hpp"
#include "dmpfield/config/planner_config.hpp"
#include "dmpfield/demo/csv.hpp"
#include "dmpfield/dmp/basis_functions.hpp"
#include "dmpfield/dmp/forcing_term.hpp"
#include "dmpfield/iiwa_status_t.hpp"
#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "dmpfield/kinematics/serial_chain.hpp"
#include "dmpfield/version.hpp"
#include "drake/lcmt_iiwa_status.hpp"

namespace dmpfield::learn {
namespace {

// A bad command line (printed with the usage line).
class UsageError : public InputError {
 public:
  using InputError::InputError;
};

constexpr int kMinSamples = 10;     // messages a segment must hold
constexpr double kGapFactor = 2.5;  // an interval above this times the median is a gap
constexpr double kMaxRate = 10000.0;
constexpr double kRestFraction = 0.05;  // of the speed threshold: the arm is at rest below it

const char kUsage[] =
    "usage: dmp-learn INPUT... --out MODEL.json [--channel C] [--protocol dmpfield|drake]\n"
    "                 [--from T --to T | --segment N] [--mode pose|position|joint]\n"
    "                 [--config FILE] [--rate HZ] [--window N] [--order K]\n"
    "                 [--speed-threshold RAD_S] [--min-time S] [--plot FIG.png]\n"
    "       dmp-learn --print-schema [model]\n"
    "Learns a DMP from recorded arm motion and writes it as a model file (docs/model_file.md).\n"
    "  INPUT        an LCM log of the arm's status (IIWA_STATUS of dmpfield, or\n"
    "               drake.lcmt_iiwa_status with --protocol drake), or a csv (`type: csv` rows\n"
    "               t, q1..qN of joint positions in rad; or t, x, y, z of flange positions in m,\n"
    "               --mode position only). Several inputs are demonstrations of one motion,\n"
    "               learned together: one regression over all after time normalisation.\n"
    "  --out F      the model file written (JSON, dmpfield.model version 1)\n"
    "  --channel C  the status channel of the logs (default IIWA_STATUS)\n"
    "  --protocol P dmpfield (iiwa_status_t, default) or drake (lcmt_iiwa_status)\n"
    "  --from/--to  the span learned (s from the input's first message); default: the\n"
    "               automatic segment (joint speed above --speed-threshold for --min-time)\n"
    "  --segment N  the N-th automatic segment (1-based) when the input holds several\n"
    "  --mode M     pose (6-DOF DMP of the flange, default), position (flange position), joint\n"
    "  --config F   a planner configuration: its dmp section (gains, basis) and planner.urdf,\n"
    "               base_link, frame (and planner.mode, the default of --mode)\n"
    "  --rate HZ    resampling rate by the message times (default 100)\n"
    "  --window N   Savitzky-Golay window in samples at --rate (odd, default 15)\n"
    "  --order K    Savitzky-Golay polynomial degree (default 3)\n"
    "  --plot P     also draws the demonstration against the model's rollout into the PNG P:\n"
    "               writes P's name with .csv (dmp-rollout's columns t, y.., demo_y.., and\n"
    "               qw.., demo_qw.. in pose mode) and runs tools/plot rollout on it\n"
    "               ($DMPFIELD_ROOT/tools/plot, else next to the data folder)\n"
    "  --print-schema  prints the model file's keys (type, unit, range) and exits\n"
    "Prints one JSON object: what was read (messages, dropped, gaps, largest gap), the segments\n"
    "found, and the fit (RMSE to the demonstration in m and rad, the rollout's goal error).\n"
    "Exit codes: 0 written, 2 bad command line, bad input or bad configuration.\n";

std::string number_text(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

// ---- command line --------------------------------------------------------------------------

double parse_double(const std::string& flag, const std::string& text, double min, double max) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(value) || value < min || value > max) {
    throw UsageError(flag + " " + text + ": expected a number in [" + number_text(min) + ", " +
                     number_text(max) + "]");
  }
  return value;
}

int parse_int(const std::string& flag, const std::string& text, int min, int max) {
  char* end = nullptr;
  const long value = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || value < min || value > max) {
    throw UsageError(flag + " " + text + ": expected an integer in [" + std::to_string(min) + ", " +
                     std::to_string(max) + "]");
  }
  return static_cast<int>(value);
}

// ---- reading -------------------------------------------------------------------------------

std::string sha256_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open it");
  if (sodium_init() < 0) throw InputError("libsodium cannot be initialised");
  crypto_hash_sha256_state state;
  crypto_hash_sha256_init(&state);
  std::vector<char> buffer(1 << 16);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const std::streamsize got = in.gcount();
    if (got > 0) {
      crypto_hash_sha256_update(&state, reinterpret_cast<const unsigned char*>(buffer.data()),
                                static_cast<unsigned long long>(got));
    }
  }
  unsigned char digest[crypto_hash_sha256_BYTES];
  crypto_hash_sha256_final(&state, digest);
  static const char kHex[] = "0123456789abcdef";
  std::string text;
  for (unsigned char byte : digest) {
    text += kHex[byte >> 4];
    text += kHex[byte & 15];
  }
  return text;
}

struct Raw {
  std::vector<double> t;           // s, the message times (utime), increasing
  std::vector<Eigen::VectorXd> q;  // rad
  long long messages = 0;
  long long dropped = 0;
};

void add_sample(Raw& raw, double t, const double* q, int joints, int expected) {
  if (joints != expected || (!raw.t.empty() && !(t > raw.t.back()))) {
    ++raw.dropped;
    return;
  }
  Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(q, joints);
  if (!v.allFinite() || !std::isfinite(t)) {
    ++raw.dropped;
    return;
  }
  raw.t.push_back(t);
  raw.q.push_back(std::move(v));
}

Raw read_log(const std::string& path, const Options& o, int joints) {
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "r");
  if (log == nullptr) throw InputError(path + ": cannot open it as an LCM log");
  std::unique_ptr<lcm_eventlog_t, void (*)(lcm_eventlog_t*)> closer(log, lcm_eventlog_destroy);
  Raw raw;
  std::vector<std::string> channels;
  dmpfield::iiwa_status_t status;
  ::drake::lcmt_iiwa_status drake_status;
  long long events = 0;
  while (lcm_eventlog_event_t* event = lcm_eventlog_read_next_event(log)) {
    ++events;
    const std::string channel(event->channel, static_cast<std::size_t>(event->channellen));
    if (channel != o.channel) {
      if (channels.size() < 20 &&
          std::find(channels.begin(), channels.end(), channel) == channels.end()) {
        channels.push_back(channel);
      }
    } else {
      ++raw.messages;
      const int size = static_cast<int>(event->datalen);
      if (o.protocol == "drake") {
        if (nodes::decode_message(drake_status, event->data, size)) {
          add_sample(raw, static_cast<double>(drake_status.utime) * 1e-6,
                     drake_status.joint_position_measured.data(), drake_status.num_joints, joints);
        } else {
          ++raw.dropped;
        }
      } else if (nodes::decode_message(status, event->data, size)) {
        add_sample(raw, static_cast<double>(status.utime) * 1e-6,
                   status.joint_position_measured.data(), status.num_joints, joints);
      } else {
        ++raw.dropped;
      }
    }
    lcm_eventlog_free_event(event);
  }
  if (raw.messages == 0) {
    std::string list;
    for (const std::string& c : channels) list += (list.empty() ? "" : ", ") + c;
    throw InputError(path + ": no message on channel " + o.channel + " (" + std::to_string(events) +
                     " events" + (list.empty() ? std::string() : " on " + list) + "), expected " +
                     (o.protocol == "drake" ? "drake.lcmt_iiwa_status" : "IIWA_STATUS") +
                     " messages (--channel, --protocol)");
  }
  return raw;
}

// A csv of joints (as many columns as the chain) or, in position mode, of flange positions (3).
Raw read_csv(const std::string& path, int columns) {
  Trajectory trajectory;
  try {
    trajectory = load_trajectory_csv(path);
  } catch (const std::exception& e) {
    throw InputError(e.what());
  }
  if (trajectory.dimensions() != columns) {
    throw InputError(path + ": " + std::to_string(trajectory.dimensions()) +
                     " position columns, expected " + std::to_string(columns));
  }
  Raw raw;
  for (int j = 0; j < trajectory.size(); ++j) {
    ++raw.messages;
    const Eigen::VectorXd row = trajectory.y.row(j).transpose();
    add_sample(raw, trajectory.t[j], row.data(), columns, columns);
  }
  return raw;
}

// ---- resampling, smoothing, segmenting -----------------------------------------------------

Recording resample(const Raw& raw, const std::string& path, const Options& o) {
  const std::size_t n = raw.t.size();
  if (n < static_cast<std::size_t>(kMinSamples)) {
    throw InputError(path + ": " + std::to_string(n) + " usable samples (of " +
                     std::to_string(raw.messages) + " messages), expected at least " +
                     std::to_string(kMinSamples));
  }
  Recording r;
  r.path = path;
  r.messages = raw.messages;
  r.dropped = raw.dropped;
  const double t0 = raw.t.front();
  r.raw_t.resize(static_cast<Eigen::Index>(n));
  std::vector<double> intervals;
  for (std::size_t i = 0; i < n; ++i) {
    r.raw_t[static_cast<Eigen::Index>(i)] = raw.t[i] - t0;
    if (i > 0) intervals.push_back(raw.t[i] - raw.t[i - 1]);
  }
  std::vector<double> sorted = intervals;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2),
                   sorted.end());
  const double median = sorted[sorted.size() / 2];
  for (double d : intervals) {
    r.largest_gap = std::max(r.largest_gap, d);
    if (d > kGapFactor * median) ++r.gaps;
  }
  const double duration = raw.t.back() - t0;
  const long long samples = static_cast<long long>(std::floor(duration * o.rate + 1e-9)) + 1;
  const int joints = static_cast<int>(raw.q.front().size());
  r.t.resize(samples);
  r.q.resize(samples, joints);
  std::size_t j = 0;
  for (long long k = 0; k < samples; ++k) {
    const double t = static_cast<double>(k) / o.rate;
    while (j + 2 < n && raw.t[j + 1] - t0 < t) ++j;
    const double a = raw.t[j] - t0;
    const double b = raw.t[j + 1] - t0;
    const double s = std::clamp((t - a) / (b - a), 0.0, 1.0);
    r.t[k] = t;
    r.q.row(k) = ((1.0 - s) * raw.q[j] + s * raw.q[j + 1]).transpose();
  }
  if (samples < o.window) {
    throw InputError(path + ": " + std::to_string(samples) + " samples at " + number_text(o.rate) +
                     " Hz, expected at least the Savitzky-Golay window of " +
                     std::to_string(o.window));
  }
  r.q_resampled = r.q;
  r.q = savitzky_golay(r.q, o.window, o.order);
  return r;
}

// Central differences of uniform samples (one-sided at the ends), dt the spacing.
Eigen::VectorXd speed(const Eigen::MatrixXd& q, double dt) {
  const Eigen::Index n = q.rows();
  Eigen::VectorXd v(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Index a = std::max<Eigen::Index>(k - 1, 0);
    const Eigen::Index b = std::min<Eigen::Index>(k + 1, n - 1);
    v[k] = (q.row(b) - q.row(a)).norm() / (static_cast<double>(b - a) * dt);
  }
  return v;
}

}  // namespace

// The joint speed |dq/dt| (2-norm) the segmenting thresholds: the first derivative of a
// quadratic Savitzky-Golay fit over min_time (at least 5 samples; central differences when the
// recording is shorter).
Eigen::VectorXd segment_speed(const Eigen::MatrixXd& q, double dt, double min_time) {
  int window = std::max(5, static_cast<int>(std::lround(min_time / dt)) | 1);
  if (window > q.rows()) return speed(q, dt);
  const Eigen::MatrixXd dq = savitzky_golay(q, window, 2, 1, dt);
  return dq.rowwise().norm();
}

namespace {

Eigen::Index index_at(const Eigen::VectorXd& t, double time) {
  const double* begin = t.data();
  const double* at = std::lower_bound(begin, begin + t.size(), time - 1e-9);
  return std::min<Eigen::Index>(at - begin, t.size() - 1);
}

// ---- the demonstration in the mode ---------------------------------------------------------

struct Demo {
  std::optional<Trajectory> position;
  std::optional<OrientationTrajectory> orientation;
};

// The part of each matrix of a trajectory with rows [a, b], times from 0.
Trajectory rows(const Trajectory& p, Eigen::Index a, Eigen::Index b) {
  Trajectory out;
  out.t = p.t.segment(a, b - a + 1).array() - p.t[a];
  out.y = p.y.middleRows(a, b - a + 1);
  out.dy = p.dy.middleRows(a, b - a + 1);
  out.ddy = p.ddy.middleRows(a, b - a + 1);
  return out;
}

OrientationTrajectory rows(const OrientationTrajectory& o, Eigen::Index a, Eigen::Index b) {
  OrientationTrajectory out;
  out.t = o.t.segment(a, b - a + 1).array() - o.t[a];
  out.q.assign(o.q.begin() + a, o.q.begin() + b + 1);
  out.omega = o.omega.middleRows(a, b - a + 1);
  out.domega = o.domega.middleRows(a, b - a + 1);
  return out;
}

// The positions y and their first and second derivatives from one Savitzky-Golay fit each.
Trajectory smoothed(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, const Options& o) {
  const double dt = 1.0 / o.rate;
  Trajectory p;
  p.t = t;
  p.y = savitzky_golay(y, o.window, o.order, 0, dt);
  p.dy = savitzky_golay(y, o.window, o.order, 1, dt);
  p.ddy = savitzky_golay(y, o.window, o.order, 2, dt);
  return p;
}

// The whole recording in the mode, smoothed (Savitzky-Golay on the resampled joints, or on the
// flange positions and quaternion components after forward kinematics, then on the angular
// velocity), rows [a, b] of it, times from 0.
Demo to_mode(const Recording& r, Eigen::Index a, Eigen::Index b, const std::string& mode,
             const SerialChain& chain, bool flange_positions, const Options& o) {
  Demo demo;
  if (mode == "joint" || flange_positions) {
    demo.position = rows(smoothed(r.t, r.q_resampled, o), a, b);
    return demo;
  }
  ChainData data(chain);
  const Eigen::Index n = r.q_resampled.rows();
  Eigen::MatrixXd positions(n, 3), quaternions(n, 4);
  Eigen::Vector4d last = Eigen::Vector4d::Zero();
  for (Eigen::Index k = 0; k < n; ++k) {
    forward_kinematics(chain, data, r.q_resampled.row(k).transpose());
    const Eigen::Isometry3d& X = frame_pose(data, chain.tip_frame());
    positions.row(k) = X.translation().transpose();
    Eigen::Vector4d c = Eigen::Quaterniond(X.rotation()).normalized().coeffs();
    if (k > 0 && c.dot(last) < 0.0) c = -c;
    quaternions.row(k) = c.transpose();
    last = c;
  }
  demo.position = rows(smoothed(r.t, positions, o), a, b);
  if (mode != "pose") return demo;
  const Eigen::MatrixXd qs = savitzky_golay(quaternions, o.window, o.order, 0, 1.0 / o.rate);
  OrientationTrajectory orientation;
  orientation.t = r.t;
  for (Eigen::Index k = 0; k < n; ++k) {
    Eigen::Quaterniond q;
    q.coeffs() = qs.row(k).transpose().normalized();
    orientation.q.push_back(q);
  }
  orientation = with_derivatives(std::move(orientation));
  const Eigen::MatrixXd omega = orientation.omega;
  orientation.omega = savitzky_golay(omega, o.window, o.order, 0, 1.0 / o.rate);
  orientation.domega = savitzky_golay(omega, o.window, o.order, 1, 1.0 / o.rate);
  demo.orientation = rows(orientation, a, b);
  return demo;
}

// The demonstration at M uniform samples of [0, T] (linear in the normalised time t / T_i).
Demo normalised(const Demo& demo, double T, Eigen::Index M) {
  const Eigen::VectorXd& t = demo.position->t;
  const double Ti = t[t.size() - 1] - t[0];
  Demo out;
  Trajectory p;
  p.t = Eigen::VectorXd::LinSpaced(M, 0.0, T);
  p.y.resize(M, demo.position->dimensions());
  OrientationTrajectory o;
  o.t = p.t;
  Eigen::Index j = 0;
  for (Eigen::Index k = 0; k < M; ++k) {
    const double time = t[0] + Ti * static_cast<double>(k) / static_cast<double>(M - 1);
    while (j + 2 < t.size() && t[j + 1] < time) ++j;
    const double s = std::clamp((time - t[j]) / (t[j + 1] - t[j]), 0.0, 1.0);
    p.y.row(k) = (1.0 - s) * demo.position->y.row(j) + s * demo.position->y.row(j + 1);
    if (demo.position->dy.rows() == t.size()) {
      // d/dt' with t' = t T / T_i: velocities times T_i / T, accelerations times (T_i / T)^2.
      if (k == 0) {
        p.dy.resize(M, demo.position->dimensions());
        p.ddy.resize(M, demo.position->dimensions());
      }
      p.dy.row(k) =
          ((1.0 - s) * demo.position->dy.row(j) + s * demo.position->dy.row(j + 1)) * (Ti / T);
      p.ddy.row(k) = ((1.0 - s) * demo.position->ddy.row(j) + s * demo.position->ddy.row(j + 1)) *
                     (Ti / T) * (Ti / T);
    }
    if (demo.orientation) {
      o.q.push_back(demo.orientation->q[static_cast<std::size_t>(j)].slerp(
          s, demo.orientation->q[static_cast<std::size_t>(j + 1)]));
    }
  }
  out.position = std::move(p);
  if (demo.orientation) out.orientation = std::move(o);
  return out;
}

Eigen::VectorXd mean_row(const std::vector<Demo>& demos, Eigen::Index row, bool velocity) {
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(demos.front().position->dimensions());
  for (const Demo& d : demos) {
    const Trajectory full = with_derivatives(*d.position);
    sum += (velocity ? full.dy : full.y).row(row == -1 ? full.size() - 1 : row).transpose();
  }
  return sum / static_cast<double>(demos.size());
}

Eigen::Quaterniond mean_quaternion(const std::vector<Demo>& demos, std::size_t k) {
  Eigen::Vector4d sum = Eigen::Vector4d::Zero();
  const Eigen::Vector4d reference = demos.front().orientation->q[k].coeffs();
  for (const Demo& d : demos) {
    Eigen::Vector4d c = d.orientation->q[k].coeffs();
    if (c.dot(reference) < 0.0) c = -c;
    sum += c;
  }
  Eigen::Quaterniond q;
  q.coeffs() = sum.normalized();
  return q;
}

// Several demonstrations: each normalised to the mean duration, the targets of all stacked in one
// regression (eq. 1.8-1.9 over every sample of every demonstration); start, goal, start velocity
// and the stored demonstration are the demonstrations' means.
DmpModel learn_together(const DmpParameters& parameters, double time_scale,
                        const std::vector<Demo>& raw, double rate) {
  double T = 0.0;
  for (const Demo& d : raw) T += d.position->duration();
  T /= static_cast<double>(raw.size());
  const Eigen::Index M = static_cast<Eigen::Index>(std::round(T * rate)) + 1;
  std::vector<Demo> demos;
  for (const Demo& d : raw) demos.push_back(normalised(d, T, M));
  const BasisFunctions basis(parameters.n_basis, parameters.alpha_x);
  const Eigen::VectorXd x1 = demonstration_phases(demos.front().position->t, parameters.alpha_x);
  const Eigen::Index n = static_cast<Eigen::Index>(demos.size()) * M;
  Eigen::VectorXd x(n);
  const int D = demos.front().position->dimensions();
  Eigen::MatrixXd F(n, D), Fq(n, 3);
  for (std::size_t i = 0; i < demos.size(); ++i) {
    const Eigen::Index at = static_cast<Eigen::Index>(i) * M;
    x.segment(at, M) = x1;
    F.middleRows(at, M) =
        DiscreteDmp::forcing_targets(parameters, with_derivatives(*demos[i].position));
    if (demos[i].orientation) {
      Fq.middleRows(at, M) =
          QuaternionDmp::forcing_targets(parameters, with_derivatives(*demos[i].orientation));
    }
  }
  DmpModel m;
  m.parameters = parameters;
  m.parameters.beta_z = parameters.beta();
  m.time_scale = time_scale;
  const Eigen::MatrixXd w =
      fit_forcing_weights(basis, x, F, parameters.regression, parameters.regularization);
  DiscreteDmp position(m.parameters, w, mean_row(demos, 0, false), mean_row(demos, -1, false),
                       mean_row(demos, 0, true), T);
  Trajectory mean = *demos.front().position;
  mean.y.setZero();
  for (const Demo& d : demos) mean.y += d.position->y;
  mean.y /= static_cast<double>(demos.size());
  m.demo_position = mean;
  if (!demos.front().orientation) {
    m.type = ModelType::kDiscrete;
    m.position = std::make_shared<const DiscreteDmp>(std::move(position));
    return m;
  }
  OrientationTrajectory mean_o;
  mean_o.t = mean.t;
  for (Eigen::Index k = 0; k < M; ++k)
    mean_o.q.push_back(mean_quaternion(demos, static_cast<std::size_t>(k)));
  Eigen::Vector3d omega0 = Eigen::Vector3d::Zero();
  for (const Demo& d : demos) omega0 += with_derivatives(*d.orientation).omega.row(0).transpose();
  omega0 /= static_cast<double>(demos.size());
  const Eigen::MatrixXd wq =
      fit_forcing_weights(basis, x, Fq, parameters.regression, parameters.regularization);
  QuaternionDmp orientation(m.parameters, wq, mean_o.q.front(), mean_o.q.back(), omega0, T);
  m.type = ModelType::kPose;
  m.pose = std::make_shared<const PoseDmp>(std::move(position), std::move(orientation));
  m.demo_orientation = std::move(mean_o);
  return m;
}

// ---- the fit -------------------------------------------------------------------------------

struct Fit {
  double rmse = 0.0;        // position (m) or joints (rad, 2-norm)
  double rmse_angle = NAN;  // rad
  double goal_error = 0.0;  // at 1.5 tau
  double goal_angle = NAN;
};

double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return 2.0 * std::acos(std::min(1.0, std::fabs(a.coeffs().dot(b.coeffs()))));
}

// The rollout of the model (1.5 tau at the demonstration's sample spacing) against the
// demonstration; with csv, each sample as a row of dmp-rollout's columns (config/README.md "What
// dmp-rollout writes": t, y1..yD, qw..qz, demo_y1..demo_yD, demo_qw..demo_qz; the demonstration
// holds its last sample after tau).
Fit fit_of(const DmpModel& m, std::ostream* csv = nullptr) {
  Fit fit;
  const Trajectory& demo = *m.demo_position;
  const double dt = demo.t[1] - demo.t[0];
  const double T = demo.duration();
  const long long steps = static_cast<long long>(std::ceil(1.5 * T / dt));
  double sum = 0.0, sum_angle = 0.0;
  int compared = 0;
  if (m.rhythmic) {
    // A rhythmic model: its rollout over the demonstration's samples (no goal).
    RhythmicDmpRollout r(*m.rhythmic, 1.0);
    const int D = demo.dimensions();
    if (csv) {
      *csv << "t";
      for (int i = 1; i <= D; ++i) *csv << ",y" << i;
      for (int i = 1; i <= D; ++i) *csv << ",demo_y" << i;
      *csv << "\n";
    }
    for (Eigen::Index k = 0; k < demo.size(); ++k) {
      if (csv) {
        *csv << static_cast<double>(k) * dt;
        for (int i = 0; i < D; ++i) *csv << "," << r.position()[i];
        for (int i = 0; i < D; ++i) *csv << "," << demo.y(k, i);
        *csv << "\n";
      }
      sum += (r.position() - demo.y.row(k).transpose()).squaredNorm();
      ++compared;
      if (k + 1 < demo.size()) r.step(dt);
    }
    fit.rmse = std::sqrt(sum / compared);
    fit.goal_error = NAN;
    return fit;
  }
  if (m.pose) {
    PoseDmpRollout r(*m.pose, 1.0);
    if (csv) {
      *csv << "t,y1,y2,y3,qw,qx,qy,qz,demo_y1,demo_y2,demo_y3,demo_qw,demo_qx,demo_qy,demo_qz\n";
    }
    for (long long k = 0; k <= steps; ++k) {
      if (csv) {
        const Eigen::Index d = std::min<Eigen::Index>(k, demo.size() - 1);
        const Eigen::Quaterniond q = r.orientation().orientation();
        const Eigen::Quaterniond dq = m.demo_orientation->q[static_cast<std::size_t>(d)];
        const Eigen::Vector3d y = r.position().position();
        *csv << static_cast<double>(k) * dt;
        for (int i = 0; i < 3; ++i) *csv << "," << y[i];
        *csv << "," << q.w() << "," << q.x() << "," << q.y() << "," << q.z();
        for (int i = 0; i < 3; ++i) *csv << "," << demo.y(d, i);
        *csv << "," << dq.w() << "," << dq.x() << "," << dq.y() << "," << dq.z() << "\n";
      }
      if (k < demo.size()) {
        sum += (r.position().position() - demo.y.row(k).transpose()).squaredNorm();
        const double a = angle_between(r.orientation().orientation(),
                                       m.demo_orientation->q[static_cast<std::size_t>(k)]);
        sum_angle += a * a;
        ++compared;
      }
      if (k < steps) r.step(dt);
    }
    fit.goal_error = (r.position().position() - m.pose->position().demo_goal()).norm();
    fit.goal_angle =
        angle_between(r.orientation().orientation(), m.pose->orientation().demo_goal());
    fit.rmse_angle = std::sqrt(sum_angle / compared);
  } else {
    DiscreteDmpRollout r(*m.position, 1.0);
    const int D = demo.dimensions();
    if (csv) {
      *csv << "t";
      for (int i = 1; i <= D; ++i) *csv << ",y" << i;
      for (int i = 1; i <= D; ++i) *csv << ",demo_y" << i;
      *csv << "\n";
    }
    for (long long k = 0; k <= steps; ++k) {
      if (csv) {
        const Eigen::Index d = std::min<Eigen::Index>(k, demo.size() - 1);
        const Eigen::VectorXd y = r.position();
        *csv << static_cast<double>(k) * dt;
        for (int i = 0; i < D; ++i) *csv << "," << y[i];
        for (int i = 0; i < D; ++i) *csv << "," << demo.y(d, i);
        *csv << "\n";
      }
      if (k < demo.size()) {
        sum += (r.position() - demo.y.row(k).transpose()).squaredNorm();
        ++compared;
      }
      if (k < steps) r.step(dt);
    }
    fit.goal_error = (r.position() - m.position->demo_goal()).norm();
  }
  fit.rmse = std::sqrt(sum / compared);
  return fit;
}

// tools/plot: $DMPFIELD_ROOT/tools/plot, else the checkout's (data_dir() is <repo>/config).
std::string plot_tool() {
  const char* root = std::getenv("DMPFIELD_ROOT");
  if (root != nullptr && *root != '\0') return std::string(root) + "/tools/plot";
  return (std::filesystem::path(data_dir()) / ".." / "tools" / "plot").lexically_normal().string();
}

// Writes the fit's csv next to png and runs `tools/plot rollout CSV --out PNG` (its output on
// stderr, so that stdout stays the one JSON report). Throws InputError when it fails.
void plot_fit(const DmpModel& model, const std::string& png) {
  std::filesystem::path csv_path(png);
  csv_path.replace_extension(".csv");
  if (csv_path.string() == png) csv_path += ".csv";
  {
    std::ofstream csv(csv_path);
    if (!csv) throw InputError("--plot " + png + ": cannot write " + csv_path.string());
    csv.precision(12);
    fit_of(model, &csv);
    if (!csv) throw InputError("--plot " + png + ": cannot write " + csv_path.string());
  }
  const std::string tool = plot_tool();
  if (access(tool.c_str(), X_OK) != 0) {
    throw InputError("--plot " + png + ": " + tool +
                     " is missing (set DMPFIELD_ROOT to the project's checkout)");
  }
  std::vector<std::string> args = {tool, "rollout", csv_path.string(), "--out", png};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(nullptr);
  const pid_t child = fork();
  if (child < 0) throw InputError("--plot " + png + ": cannot start " + tool);
  if (child == 0) {
    dup2(STDERR_FILENO, STDOUT_FILENO);
    execv(tool.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  while (waitpid(child, &status, 0) < 0) {
    if (errno != EINTR) throw InputError("--plot " + png + ": cannot wait for " + tool);
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw InputError("--plot " + png + ": " + tool + " rollout " + csv_path.string() +
                     " failed (exit status " +
                     std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) +
                     "); the model " + "is written");
  }
}

ModelMode model_mode_of(const std::string& mode) {
  if (mode == "pose") return ModelMode::kPose;
  if (mode == "position") return ModelMode::kPosition;
  return ModelMode::kJoint;
}

int learn(const Options& options, std::ostream& out) {
  Options o = options;
  // The dmp section and the chain: --config's, or the defaults with the project's iiwa.
  DmpConfig dmp;
  PlannerNodeSettings settings;
  settings.urdf = data_dir() + "/robots/iiwa14.urdf";
  settings.obstacle_defaults.position = FieldVector::Zero(3);
  settings.obstacle_defaults.velocity = FieldVector::Zero(3);
  if (!o.config.empty()) {
    const ConfigNode root = ConfigNode::load(o.config);
    dmp = parse_dmp(root["dmp"]);
    if (dmp.type == DmpType::kRhythmic && o.mode == "joint") {
      root["dmp"]["type"].fail("discrete with --mode joint (a rhythmic model is of the flange)");
    }
    if (!dmp.model.empty())
      root["dmp"]["model"].fail_with("dmp-learn learns a model, it reads none");
    planner_schema().read(root["planner"], settings);
    if (o.mode.empty()) o.mode = model_mode_name(model_mode(settings.mode));
  }
  if (o.mode.empty()) o.mode = "pose";
  // A recording's last samples fit the last basis functions to its noise, and f(x) keeps acting
  // after tau with them: learned models close the forcing term after tau (the `after_tau` gate)
  // unless --config's dmp section chooses.
  const bool gate_chosen =
      !o.config.empty() && ConfigNode::load(o.config)["dmp"].has("forcing_gate");
  if (!gate_chosen) dmp.parameters.forcing_gate = ForcingGate::kAfterTau;
  std::shared_ptr<const SerialChain> chain;
  try {
    chain = std::make_shared<const SerialChain>(
        SerialChain::from_urdf_file(settings.urdf, settings.base_link, settings.frame));
  } catch (const std::exception& e) {
    throw InputError(settings.urdf + ": " + e.what());
  }
  const int joints = chain->num_joints();

  std::vector<Recording> recordings;
  std::vector<Demo> demos;
  std::vector<std::vector<Segment>> found_all;
  std::vector<Segment> used;
  bool flange_positions = false;
  for (const std::string& path : o.inputs) {
    const bool csv = path.size() > 4 && path.compare(path.size() - 4, 4, ".csv") == 0;
    Raw raw;
    if (csv) {
      // A 3-column csv in position mode is the flange's positions; otherwise joints.
      Trajectory probe;
      try {
        probe = load_trajectory_csv(path);
      } catch (const std::exception& e) {
        throw InputError(e.what());
      }
      const bool positions = o.mode == "position" && probe.dimensions() == 3 && joints != 3;
      flange_positions = flange_positions || positions;
      raw = read_csv(path, positions ? 3 : joints);
    } else {
      raw = read_log(path, o, joints);
    }
    Recording r = resample(raw, path, o);
    r.sha256 = sha256_file(path);
    const double dt = 1.0 / o.rate;
    std::vector<Segment> found = find_segments(r.t, r.q, o.speed_threshold, o.min_time);
    Segment segment;
    if (!std::isnan(o.from)) {
      segment = {o.from, o.to};
      if (o.from < 0.0 || o.to > r.t[r.t.size() - 1] + 1e-9) {
        throw InputError(path + ": --from " + number_text(o.from) + " --to " + number_text(o.to) +
                         ": expected a span within the recording's [0, " +
                         number_text(r.t[r.t.size() - 1]) + "] s");
      }
    } else {
      if (found.empty()) {
        const Eigen::VectorXd v = segment_speed(r.q, dt, o.min_time);
        throw InputError(path + ": stationary: the joint speed never stays above " +
                         number_text(o.speed_threshold) + " rad/s for " + number_text(o.min_time) +
                         " s (largest " + number_text(v.maxCoeff()) +
                         " rad/s; --speed-threshold, --min-time, or --from/--to)");
      }
      if (o.segment > static_cast<int>(found.size())) {
        throw InputError(path + ": --segment " + std::to_string(o.segment) +
                         ": the recording has " + std::to_string(found.size()) + " segments");
      }
      if (o.segment == 0 && found.size() > 1) {
        std::string list;
        for (std::size_t i = 0; i < found.size(); ++i) {
          list += (i ? ", " : "") + std::to_string(i + 1) + ": " + number_text(found[i].from) +
                  "-" + number_text(found[i].to) + " s";
        }
        throw InputError(path + ": " + std::to_string(found.size()) + " segments (" + list +
                         "), expected --segment N to choose one");
      }
      segment = found[static_cast<std::size_t>(std::max(o.segment, 1) - 1)];
    }
    // The messages inside the segment (not the resampled samples).
    long long inside = 0;
    for (Eigen::Index i = 0; i < r.raw_t.size(); ++i) {
      inside += r.raw_t[i] >= segment.from - 1e-9 && r.raw_t[i] <= segment.to + 1e-9;
    }
    if (inside < kMinSamples) {
      throw InputError(path + ": the segment " + number_text(segment.from) + "-" +
                       number_text(segment.to) + " s holds " + std::to_string(inside) +
                       " samples, expected at least " + std::to_string(kMinSamples));
    }
    const Eigen::Index a = index_at(r.t, segment.from);
    const Eigen::Index b = index_at(r.t, segment.to);
    if (b - a + 1 < 3) {
      throw InputError(path + ": the segment " + number_text(segment.from) + "-" +
                       number_text(segment.to) + " s holds fewer than 3 resampled samples");
    }
    demos.push_back(to_mode(r, a, b, o.mode, *chain, flange_positions, o));
    found_all.push_back(found);
    used.push_back(segment);
    recordings.push_back(std::move(r));
  }

  DmpModel model;
  const bool rhythmic = dmp.type == DmpType::kRhythmic;
  if (rhythmic && (o.mode == "joint" || demos.size() != 1)) {
    throw InputError(std::string("dmp.type rhythmic: expected ") +
                     (o.mode == "joint" ? "--mode pose or position (the flange's position)"
                                        : "one input (one periodic demonstration)"));
  }
  try {
    if (rhythmic) {
      model = make_rhythmic_model(rhythmic_parameters(dmp), dmp.rhythmic.period, dmp.time_scale,
                                  *demos[0].position, demos[0].orientation);
    } else if (demos.size() == 1) {
      model = make_model(dmp.parameters, dmp.time_scale, demos[0].position, demos[0].orientation);
    } else {
      model = learn_together(dmp.parameters, dmp.time_scale, demos, o.rate);
    }
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("the demonstration cannot be learned: ") + e.what());
  }
  model.mode = flange_positions ? ModelMode::kPosition : model_mode_of(o.mode);
  model.urdf = std::filesystem::path(settings.urdf).filename().string();
  model.joints = flange_positions ? std::vector<std::string>{} : chain->joint_names();
  ModelProvenance& p = model.provenance;
  p.tool = std::string("dmp-learn ") + kVersion;
  const bool csv_input = o.inputs.front().size() > 4 &&
                         o.inputs.front().compare(o.inputs.front().size() - 4, 4, ".csv") == 0;
  p.input = csv_input ? "csv" : o.protocol;
  p.channel = csv_input ? "" : o.channel;
  for (const Recording& r : recordings) p.sources.push_back({r.path, r.sha256});
  p.segment = std::isnan(o.from) ? std::max(o.segment, 1) : 0;
  p.from = used.front().from;
  p.to = used.front().to;
  p.filter = "savitzky_golay";
  p.filter_window = o.window;
  p.filter_order = o.order;
  p.rate = o.rate;
  save_model(model, o.out);

  const Fit fit = fit_of(model);
  if (!o.plot.empty()) plot_fit(model, o.plot);
  nodes::JsonWriter json;
  json.field("out", o.out);
  if (!o.plot.empty()) json.field("plot", o.plot);
  json.field("mode", std::string(model_mode_name(model.mode)));
  json.field("type", std::string(model_type_name(model.type)));
  json.field("inputs", static_cast<long long>(recordings.size()));
  long long messages = 0, dropped = 0, gaps = 0;
  double largest = 0.0;
  for (const Recording& r : recordings) {
    messages += r.messages;
    dropped += r.dropped;
    gaps += r.gaps;
    largest = std::max(largest, r.largest_gap);
  }
  json.field("messages", messages);
  json.field("dropped", dropped);
  json.field("gaps", gaps);
  json.field("largest_gap_s", largest);
  std::vector<double> spans;
  for (const Segment& s : found_all.front()) {
    spans.push_back(s.from);
    spans.push_back(s.to);
  }
  json.numbers("segments_s", spans.data(), static_cast<long long>(spans.size()));
  json.field("segment", static_cast<long long>(p.segment));
  json.field("from_s", p.from);
  json.field("to_s", p.to);
  json.field("samples", static_cast<long long>(model.demo_position->size()));
  json.field("rate_hz", o.rate);
  json.field("filter", std::string("savitzky_golay"));
  json.field("window", static_cast<long long>(o.window));
  json.field("order", static_cast<long long>(o.order));
  json.field("duration_s", model.demo_position->duration());
  const bool joint = model.mode == ModelMode::kJoint;
  json.field(joint ? "rmse_rad" : "rmse_m", fit.rmse);
  if (model.rhythmic) {
    json.field("period_s", model.rhythmic->period());
  } else {
    json.field(joint ? "goal_error_rad" : "goal_error_m", fit.goal_error);
  }
  if (model.pose) {
    json.field("rmse_angle_rad", fit.rmse_angle);
    json.field("goal_angle_error_rad", fit.goal_angle);
  }
  out << json.finish() << "\n";
  return 0;
}

}  // namespace

Eigen::MatrixXd savitzky_golay(const Eigen::MatrixXd& y, int window, int order, int derivative,
                               double dt) {
  const Eigen::Index n = y.rows();
  if (window % 2 == 0 || window <= order || order < 0 || window > n || derivative < 0 ||
      derivative > order || !(dt > 0.0)) {
    throw std::invalid_argument("Savitzky-Golay: window " + std::to_string(window) + ", order " +
                                std::to_string(order) + ", derivative " +
                                std::to_string(derivative) + ", " + std::to_string(n) +
                                " samples: expected an odd window > order and <= the samples, "
                                "a derivative <= order and dt > 0");
  }
  const int h = window / 2;
  const double scale = static_cast<double>(std::max(h, 1));  // u = (i - h) / scale
  // The polynomial sum_p c_p u^p fitted to the window (c = pinv(A) y); its derivative-th
  // derivative at offset i: sum_p c_p p!/(p-d)! u_i^(p-d), divided by (scale dt)^d.
  Eigen::MatrixXd A(window, order + 1), D = Eigen::MatrixXd::Zero(window, order + 1);
  for (int i = 0; i < window; ++i) {
    const double u = static_cast<double>(i - h) / scale;
    for (int p = 0; p <= order; ++p) {
      A(i, p) = std::pow(u, p);
      if (p >= derivative) {
        double factor = 1.0;
        for (int f = p - derivative + 1; f <= p; ++f) factor *= f;
        D(i, p) = factor * std::pow(u, p - derivative);
      }
    }
  }
  const Eigen::MatrixXd pinv = A.completeOrthogonalDecomposition().pseudoInverse();  // p x W
  const Eigen::MatrixXd weights = D * pinv / std::pow(scale * dt, derivative);       // W x W
  Eigen::MatrixXd out(n, y.cols());
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Index start = std::clamp<Eigen::Index>(k - h, 0, n - window);
    out.row(k) = weights.row(k - start) * y.middleRows(start, window);
  }
  return out;
}

std::vector<Segment> find_segments(const Eigen::VectorXd& t, const Eigen::MatrixXd& q,
                                   double threshold, double min_time) {
  std::vector<Segment> segments;
  if (t.size() < 3) return segments;
  const double dt = t[1] - t[0];
  const Eigen::VectorXd v = segment_speed(q, dt, min_time);
  const Eigen::Index hold =
      std::max<Eigen::Index>(1, static_cast<Eigen::Index>(std::ceil(min_time / dt)));
  // Runs of moving samples at least `hold` long; runs separated by less than `hold` of rest merge.
  std::vector<std::pair<Eigen::Index, Eigen::Index>> runs;
  for (Eigen::Index k = 0; k < v.size();) {
    if (v[k] <= threshold) {
      ++k;
      continue;
    }
    Eigen::Index end = k;
    while (end + 1 < v.size() && v[end + 1] > threshold) ++end;
    if (!runs.empty() && k - runs.back().second - 1 < hold) {
      runs.back().second = end;
    } else {
      runs.emplace_back(k, end);
    }
    k = end + 1;
  }
  // Each kept run is widened to where the speed falls below kRestFraction of the threshold (the
  // slow start and end of the motion), then by hold / 2 samples of rest.
  const Eigen::Index pad = hold / 2;
  // The rest level: 5 % of the threshold, or twice the median speed of the samples below the
  // threshold when noise keeps the resting arm above that.
  std::vector<double> still;
  for (Eigen::Index k = 0; k < v.size(); ++k) {
    if (v[k] <= threshold) still.push_back(v[k]);
  }
  double noise = 0.0;
  if (!still.empty()) {
    std::nth_element(still.begin(), still.begin() + static_cast<long>(still.size() / 2),
                     still.end());
    noise = still[still.size() / 2];
  }
  const double rest = std::min(std::max(kRestFraction * threshold, 2.0 * noise), threshold);
  for (const auto& run : runs) {
    if (run.second - run.first + 1 < hold) continue;
    Eigen::Index a = run.first;
    Eigen::Index b = run.second;
    while (a > 0 && v[a - 1] > rest) --a;
    while (b + 1 < v.size() && v[b + 1] > rest) ++b;
    a = std::max<Eigen::Index>(a - pad, 0);
    b = std::min<Eigen::Index>(b + pad, t.size() - 1);
    if (!segments.empty() && t[a] <= segments.back().to) {
      segments.back().to = t[b];
      continue;
    }
    segments.push_back({t[a], t[b]});
  }
  return segments;
}

Options parse_options(const std::vector<std::string>& args) {
  Options o;
  std::vector<std::string> seen;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.rfind("--", 0) != 0) {
      o.inputs.push_back(a);
      continue;
    }
    static const char* const kFlags[] = {
        "--out",      "--channel", "--protocol", "--from",   "--to",    "--segment",
        "--mode",     "--config",  "--rate",     "--window", "--order", "--speed-threshold",
        "--min-time", "--plot"};
    if (std::find_if(std::begin(kFlags), std::end(kFlags), [&](const char* f) { return a == f; }) ==
        std::end(kFlags)) {
      throw UsageError(a + ": unknown option");
    }
    if (std::find(seen.begin(), seen.end(), a) != seen.end()) throw UsageError(a + ": given twice");
    seen.push_back(a);
    if (i + 1 >= args.size()) throw UsageError(a + ": expected a value");
    const std::string& v = args[++i];
    if (a == "--out") {
      o.out = v;
    } else if (a == "--channel") {
      o.channel = v;
    } else if (a == "--protocol") {
      if (v != "dmpfield" && v != "drake")
        throw UsageError("--protocol " + v + ": expected dmpfield or drake");
      o.protocol = v;
    } else if (a == "--from") {
      o.from = parse_double(a, v, 0.0, 1e7);
    } else if (a == "--to") {
      o.to = parse_double(a, v, 0.0, 1e7);
    } else if (a == "--segment") {
      o.segment = parse_int(a, v, 1, 1000000);
    } else if (a == "--mode") {
      if (v != "pose" && v != "position" && v != "joint") {
        throw UsageError("--mode " + v + ": expected pose, position or joint");
      }
      o.mode = v;
    } else if (a == "--config") {
      o.config = v;
    } else if (a == "--plot") {
      if (v.empty()) throw UsageError("--plot: expected a PNG file name");
      o.plot = v;
    } else if (a == "--rate") {
      o.rate = parse_double(a, v, 1.0, kMaxRate);
    } else if (a == "--window") {
      o.window = parse_int(a, v, 3, 10001);
      if (o.window % 2 == 0) throw UsageError("--window " + v + ": expected an odd number");
    } else if (a == "--order") {
      o.order = parse_int(a, v, 0, 10);
    } else if (a == "--speed-threshold") {
      o.speed_threshold = parse_double(a, v, 0.0, 100.0);
    } else if (a == "--min-time") {
      o.min_time = parse_double(a, v, 0.0, 100.0);
    } else {
      throw UsageError(a + ": unknown option");
    }
  }
  if (o.inputs.empty()) throw UsageError("expected at least one INPUT (an LCM log or a csv)");
  if (o.out.empty()) throw UsageError("--out: missing, expected the model file to write");
  if (std::isnan(o.from) != std::isnan(o.to))
    throw UsageError("--from and --to: expected both or neither");
  if (!std::isnan(o.from) && !(o.to > o.from)) {
    throw UsageError("--to " + number_text(o.to) + ": expected a time after --from " +
                     number_text(o.from));
  }
  if (!std::isnan(o.from) && o.segment != 0) throw UsageError("--segment: not with --from/--to");
  if (o.order >= o.window) {
    throw UsageError("--order " + std::to_string(o.order) + ": expected less than --window " +
                     std::to_string(o.window));
  }
  return o;
}

int run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (args.size() == 1 && args[0] == "--help") {
    out << kUsage;
    return 0;
  }
  if ((args.size() == 1 && args[0] == "--print-schema") ||
      (args.size() == 2 && args[0] == "--print-schema" && args[1] == "model")) {
    out << model_schema_markdown();
    return 0;
  }
  try {
    return learn(parse_options(args), out);
  } catch (const UsageError& e) {
    err << nodes::usage_error_line("dmp-learn", e.what(), kUsage) << "\n";
  } catch (const InputError& e) {
    err << "dmp-learn: " << e.what() << "\n";
  } catch (const ConfigError& e) {
    err << "dmp-learn: " << e.what() << "\n";
  }
  return 2;
}

}  // namespace dmpfield::learn
