// SPDX-License-Identifier: BSD-3-Clause
// dmp-learn (src/nodes/dmp_learn): LCM logs written here with lcm_eventlog (a 7-joint min-jerk
// reach with rest before and after, the arm's statuses at 200 Hz) are learned into model files
// that the planner's configuration loads (`dmp: {model}`) and that reach the recorded end pose;
// several logs learn together; a noisy recording (1 mm Gaussian at the flange, 5 % of the statuses
// dropped) learns into a model whose rollout stays within 3 mm of the noise-free one (measured and
// printed); and the bad inputs exit 2 with the reason.
#include <lcm/eventlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dmp_learn/learn.hpp"
#include "dmpfield/config/data_dir.hpp"
#include "dmpfield/config/model_file.hpp"
#include "dmpfield/config/planner_config.hpp"
#include "dmpfield/iiwa_status_t.hpp"
#include "dmpfield/kinematics/chain_data.hpp"
#include "dmpfield/kinematics/forward_kinematics.hpp"
#include "drake/lcmt_iiwa_status.hpp"
#include "rollout/rollout_support.hpp"

namespace {

using dmpfield::test::ScratchDir;

constexpr int kJoints = 7;
constexpr double kRate = 200.0;  // Hz of the recorded statuses
const Eigen::Matrix<double, 7, 1> kStart =
    (Eigen::Matrix<double, 7, 1>() << 0, 0.5, 0, -1.2, 0, 0.8, 0).finished();
const Eigen::Matrix<double, 7, 1> kEnd =
    (Eigen::Matrix<double, 7, 1>() << 0.6, 0.7, 0.2, -0.9, 0.1, 1.0, 0.3).finished();

// The recorded joints at t: rest for `rest` s, a min-jerk reach over `move` s, rest.
Eigen::VectorXd joints_at(double t, double rest = 0.5, double move = 3.0) {
  const double u = std::clamp((t - rest) / move, 0.0, 1.0);
  const double s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
  return kStart + s * (kEnd - kStart);
}

struct LogSpec {
  std::string channel = "IIWA_STATUS";
  bool drake = false;
  double duration = 4.0;    // s
  double noise = 0.0;       // rad, Gaussian on every joint
  double drop = 0.0;        // fraction of statuses left out
  bool stationary = false;  // the arm holds kStart
  unsigned seed = 1;
};

std::string write_log(const ScratchDir& scratch, const std::string& name, const LogSpec& spec) {
  const std::string path = scratch.file(name);
  lcm_eventlog_t* log = lcm_eventlog_create(path.c_str(), "w");
  assert_non_null(log);
  std::mt19937 random(spec.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const int samples = static_cast<int>(spec.duration * kRate) + 1;
  std::vector<unsigned char> buffer;
  for (int k = 0; k < samples; ++k) {
    const double t = k / kRate;
    Eigen::VectorXd q = spec.stationary ? Eigen::VectorXd(kStart) : joints_at(t);
    for (int j = 0; j < kJoints; ++j) q[j] += spec.noise * gauss(random);
    const bool dropped = uniform(random) < spec.drop;
    if (dropped) continue;
    const int64_t utime = static_cast<int64_t>(std::llround(t * 1e6)) + 123456;
    int size = 0;
    if (spec.drake) {
      drake::lcmt_iiwa_status m{};
      m.utime = utime;
      m.num_joints = kJoints;
      m.joint_position_measured.assign(q.data(), q.data() + kJoints);
      for (auto* v :
           {&m.joint_velocity_estimated, &m.joint_position_commanded, &m.joint_position_ipo,
            &m.joint_torque_measured, &m.joint_torque_commanded, &m.joint_torque_external}) {
        v->assign(kJoints, 0.0);
      }
      size = m.getEncodedSize();
      buffer.resize(static_cast<std::size_t>(size));
      m.encode(buffer.data(), 0, size);
    } else {
      dmpfield::iiwa_status_t m{};
      m.utime = utime;
      m.num_joints = kJoints;
      m.joint_position_measured.assign(q.data(), q.data() + kJoints);
      m.joint_velocity_estimated.assign(kJoints, 0.0);
      m.joint_velocity_commanded.assign(kJoints, 0.0);
      m.joint_torque_measured.assign(kJoints, 0.0);
      m.sim_time = t;
      size = m.getEncodedSize();
      buffer.resize(static_cast<std::size_t>(size));
      m.encode(buffer.data(), 0, size);
    }
    lcm_eventlog_event_t event{};
    event.timestamp = utime;
    event.channellen = static_cast<int32_t>(spec.channel.size());
    event.channel = const_cast<char*>(spec.channel.c_str());
    event.datalen = size;
    event.data = buffer.data();
    assert_int_equal(lcm_eventlog_write_event(log, &event), 0);
  }
  lcm_eventlog_destroy(log);
  return path;
}

struct Result {
  int code;
  std::string out, err;
};

Result learn(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  const int code = dmpfield::learn::run(args, out, err);
  if (code != 0) std::fprintf(stderr, "dmp-learn: exit %d: %s", code, err.str().c_str());
  return {code, out.str(), err.str()};
}

void expect_refused(const std::vector<std::string>& args, const std::string& reason) {
  std::ostringstream out, err;
  const int code = dmpfield::learn::run(args, out, err);
  if (code != 2 || err.str().find(reason) == std::string::npos) {
    std::fprintf(stderr, "exit %d, stderr: %s\nexpected exit 2 with: %s\n", code, err.str().c_str(),
                 reason.c_str());
    fail();
  }
  assert_true(err.str().find('\n') == err.str().size() - 1);  // one line
}

// The flange position (m) of the project's iiwa at q.
Eigen::Vector3d flange(const Eigen::VectorXd& q) {
  static const dmpfield::SerialChain chain = dmpfield::SerialChain::from_urdf_file(
      dmpfield::data_dir() + "/robots/iiwa14.urdf", "iiwa_link_0", "iiwa_link_ee");
  dmpfield::ChainData data(chain);
  dmpfield::forward_kinematics(chain, data, q);
  return dmpfield::frame_pose(data, chain.tip_frame()).translation();
}

// The positions of the model's rollout from its own start at 2 ms over 1.5 tau, at n uniform
// fractions of that time (so that models of slightly different durations compare by phase).
std::vector<Eigen::Vector3d> rollout_positions(const dmpfield::DmpModel& m, int n) {
  assert_non_null(m.pose.get());
  dmpfield::PoseDmpRollout r(*m.pose, 1.0);
  const double dt = 0.002;
  const long long steps = static_cast<long long>(1.5 * r.tau() / dt);
  std::vector<Eigen::Vector3d> out;
  for (long long k = 0, next = 0; k <= steps; ++k) {
    if (k * (n - 1) >= next * steps) {
      out.push_back(r.position().position());
      ++next;
    }
    if (k < steps) r.step(dt);
  }
  while (static_cast<int>(out.size()) < n) out.push_back(r.position().position());
  return out;
}

// A log learned in each mode loads in dmp-planner's configuration (without learning) and the
// model's goal is the recorded end, its rollout ends there.
void a_log_learns_into_a_model_the_planner_loads(void**) {
  const ScratchDir scratch;
  const std::string log = write_log(scratch, "reach.lcm", {});
  const Eigen::Vector3d end = flange(kEnd);
  for (const char* mode : {"pose", "position", "joint"}) {
    const std::string model = scratch.file(std::string(mode) + ".json");
    const Result r = learn({log, "--out", model, "--mode", mode});
    assert_int_equal(r.code, 0);
    std::printf("%s: %s", mode, r.out.c_str());
    ASSERT_CONTAINS(r.out, "\"messages\": 801, \"dropped\": 0, \"gaps\": 0");
    const dmpfield::PlannerConfig config = dmpfield::load_planner_config(
        scratch.write(std::string(mode) + ".yaml",
                      "dmp: {model: " + model + "}\nplanner: {mode: " + mode + "}\n"));
    const dmpfield::PlannerDmp dmp = dmpfield::learn_planner_dmp(config);
    const dmpfield::DmpModel& m = *config.model;
    assert_true(m.provenance.sources.size() == 1 && m.provenance.sources[0].sha256.size() == 64);
    assert_string_equal(m.provenance.input.c_str(), "dmpfield");
    if (std::string(mode) == "joint") {
      const double error = (m.position->demo_goal() - Eigen::VectorXd(kEnd)).norm();
      std::printf("joint: goal %.3g rad from the recorded end\n", error);
      assert_true(error < 1e-3);
      dmpfield::DiscreteDmpRollout rollout(*dmp.dmp, dmp.time_scale);
      for (int k = 0; k < 3000; ++k) rollout.step(0.002);
      assert_true((rollout.position() - Eigen::VectorXd(kEnd)).norm() < 2e-3);
    } else {
      const Eigen::Vector3d goal = m.pose ? Eigen::Vector3d(m.pose->position().demo_goal())
                                          : Eigen::Vector3d(m.position->demo_goal());
      std::printf("%s: goal %.3g m from the recorded end\n", mode, (goal - end).norm());
      assert_true((goal - end).norm() < 1e-3);
    }
  }
}

// drake.lcmt_iiwa_status (a real iiwa's driver, tools/drake-sim) with --protocol drake.
void a_drake_log_learns(void**) {
  const ScratchDir scratch;
  LogSpec spec;
  spec.drake = true;
  const std::string log = write_log(scratch, "drake.lcm", spec);
  const std::string model = scratch.file("drake.json");
  assert_int_equal(learn({log, "--protocol", "drake", "--out", model}).code, 0);
  const dmpfield::DmpModel m = dmpfield::load_model(model);
  assert_string_equal(m.provenance.input.c_str(), "drake");
  assert_true((m.pose->position().demo_goal() - flange(kEnd)).norm() < 1e-3);
  // Read as dmpfield's IIWA_STATUS, the messages do not decode: every one is dropped.
  expect_refused({log, "--out", scratch.file("x.json")}, "0 usable samples (of 801 messages)");
}

// Two recordings (one noisy, with other drops) learn together into one model near both.
void several_logs_learn_together(void**) {
  const ScratchDir scratch;
  const std::string a = write_log(scratch, "a.lcm", {});
  LogSpec noisy;
  noisy.noise = 5e-4;
  noisy.drop = 0.05;
  noisy.seed = 7;
  const std::string b = write_log(scratch, "b.lcm", noisy);
  const std::string model = scratch.file("ab.json");
  const Result r = learn({a, b, "--out", model, "--from", "0.2", "--to", "3.8"});
  assert_int_equal(r.code, 0);
  ASSERT_CONTAINS(r.out, "\"inputs\": 2");
  const dmpfield::DmpModel m = dmpfield::load_model(model);
  assert_int_equal(m.provenance.sources.size(), 2);
  assert_true((m.pose->position().demo_goal() - flange(kEnd)).norm() < 2e-3);
}

// 1 mm Gaussian noise at the flange and 5 % of the statuses dropped: the rollout stays within
// 3 mm of the noise-free recording's.
void noise_and_drops_stay_within_3_mm(void**) {
  const ScratchDir scratch;
  // The joint noise that gives 1 mm RMS per axis at the flange (measured on this reach).
  std::mt19937 random(3);
  std::normal_distribution<double> gauss(0.0, 1.0);
  double sum = 0.0;
  int count = 0;
  for (int k = 0; k <= 800; k += 4) {
    const Eigen::VectorXd q = joints_at(k / kRate);
    Eigen::VectorXd noisy = q;
    for (int j = 0; j < kJoints; ++j) noisy[j] += 1e-3 * gauss(random);
    sum += (flange(noisy) - flange(q)).squaredNorm() / 3.0;
    ++count;
  }
  const double per_mrad = std::sqrt(sum / count);  // m per axis for 1 mrad on every joint
  LogSpec spec;
  spec.noise = 1e-3 * (1e-3 / per_mrad);
  spec.drop = 0.05;
  spec.seed = 11;
  std::printf("joint noise %.3g rad gives 1 mm RMS per axis at the flange\n", spec.noise);
  const std::string clean = write_log(scratch, "clean.lcm", {});
  const std::string noisy = write_log(scratch, "noisy.lcm", spec);
  // The same span of both recordings: the rollouts compare at the same times.
  const Result a =
      learn({clean, "--out", scratch.file("clean.json"), "--from", "0.3", "--to", "3.7"});
  const Result b =
      learn({noisy, "--out", scratch.file("noisy.json"), "--from", "0.3", "--to", "3.7"});
  assert_int_equal(a.code, 0);
  assert_int_equal(b.code, 0);
  std::printf("clean: %snoisy: %s", a.out.c_str(), b.out.c_str());
  ASSERT_CONTAINS(b.out, "\"gaps\": ");
  const auto pa = rollout_positions(dmpfield::load_model(scratch.file("clean.json")), 400);
  const auto pb = rollout_positions(dmpfield::load_model(scratch.file("noisy.json")), 400);
  double worst = 0.0;
  for (std::size_t i = 0; i < pa.size(); ++i) worst = std::max(worst, (pa[i] - pb[i]).norm());
  std::printf(
      "noisy vs noise-free rollout (--from 0.3 --to 3.7): largest distance %.3g mm "
      "(bound 3 mm)\n",
      worst * 1e3);
  assert_true(worst <= 3e-3);
  // The automatic segments of both: the noisy one is shorter (its slow ends are under the noise),
  // so its rollout is compared with the noise-free path (nearest point), not at equal times.
  const Result c = learn({clean, "--out", scratch.file("clean_auto.json")});
  const Result d = learn({noisy, "--out", scratch.file("noisy_auto.json")});
  assert_int_equal(c.code, 0);
  assert_int_equal(d.code, 0);
  std::printf("clean, automatic: %snoisy, automatic: %s", c.out.c_str(), d.out.c_str());
  const auto path = rollout_positions(dmpfield::load_model(scratch.file("clean_auto.json")), 2000);
  const auto pd = rollout_positions(dmpfield::load_model(scratch.file("noisy_auto.json")), 400);
  double farthest = 0.0;
  for (const Eigen::Vector3d& p : pd) {
    double nearest = INFINITY;
    for (const Eigen::Vector3d& r : path) nearest = std::min(nearest, (p - r).norm());
    farthest = std::max(farthest, nearest);
  }
  std::printf(
      "noisy vs noise-free rollout (automatic segments): largest distance to the path "
      "%.3g mm (bound 3 mm)\n",
      farthest * 1e3);
  assert_true(farthest <= 3e-3);
}

void bad_inputs_exit_2_with_the_reason(void**) {
  const ScratchDir scratch;
  LogSpec other;
  other.channel = "OTHER";
  const std::string out = scratch.file("m.json");
  expect_refused({write_log(scratch, "other.lcm", other), "--out", out},
                 "no message on channel IIWA_STATUS (801 events on OTHER)");
  const std::string log = write_log(scratch, "reach.lcm", {});
  expect_refused({log, "--out", out, "--from", "1", "--to", "1.02"},
                 "the segment 1-1.02 s holds 5 samples, expected at least 10");
  LogSpec still;
  still.stationary = true;
  expect_refused({write_log(scratch, "still.lcm", still), "--out", out},
                 "stationary: the joint speed never stays above 0.05 rad/s for 0.2 s");
  expect_refused({log, "--out", out, "--segment", "2"},
                 "--segment 2: the recording has 1 segments");
  expect_refused({scratch.file("missing.lcm"), "--out", out}, "cannot open it as an LCM log");
  expect_refused({log}, "--out: missing");
  expect_refused({log, "--out", out, "--mode", "cartesian"}, "--mode cartesian: expected pose");
  expect_refused({log, "--out", out, "--window", "4"}, "--window 4: expected an odd number");
}

}  // namespace

DMPFIELD_TEST_MAIN(cmocka_unit_test(a_log_learns_into_a_model_the_planner_loads),
                   cmocka_unit_test(a_drake_log_learns),
                   cmocka_unit_test(several_logs_learn_together),
                   cmocka_unit_test(noise_and_drops_stay_within_3_mm),
                   cmocka_unit_test(bad_inputs_exit_2_with_the_reason))
