// SPDX-License-Identifier: BSD-3-Clause
// dmp-learn: a demonstration recorded from the arm (an LCM log of IIWA_STATUS or
// drake.lcmt_iiwa_status, or a csv of joint or flange positions) into a model file
// (dmpfield/config/model_file.hpp). The steps (docs/teaching.md, EQUATIONS.md "From a recording
// to a demonstration"): read the joint positions and their message times, resample them to a
// fixed rate, smooth them (Savitzky-Golay), cut the motion out (--from/--to, or the automatic
// segments of the joint speed), map them to the mode (flange pose or position by forward
// kinematics, or the joints), learn, roll the model out and report the fit.
#pragma once

#include <limits>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace dmpfield::learn {

// A reason to stop with exit code 2 (bad input, bad command line): one line.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Options {
  std::vector<std::string> inputs;  // logs (.lcm or anything not .csv) and .csv files
  std::string out;                  // the model file written
  std::string channel = "IIWA_STATUS";
  std::string protocol = "dmpfield";  // dmpfield (iiwa_status_t) or drake (lcmt_iiwa_status)
  double from = std::numeric_limits<double>::quiet_NaN();  // s from the input's first message
  double to = std::numeric_limits<double>::quiet_NaN();
  int segment = 0;                // 1-based automatic segment, 0: the only one
  std::string mode;               // pose, position, joint; "": the config's planner.mode, else pose
  std::string config;             // a planner configuration: its dmp and planner sections
  double rate = 100.0;            // Hz of the resampled demonstration
  int window = 15;                // Savitzky-Golay window (samples at `rate`, odd)
  int order = 3;                  // Savitzky-Golay polynomial degree
  double speed_threshold = 0.05;  // rad/s, joint speed (2-norm) above which the arm moves
  double min_time = 0.2;          // s, how long the speed stays above (below) it to start (end)
  std::string plot;               // a PNG of demonstration against rollout ("": none)
};

// A recorded input after resampling: joint positions at uniform times.
struct Recording {
  std::string path;
  std::string sha256;
  Eigen::VectorXd t;            // s, from 0 at the first message, uniform at 1 / rate
  Eigen::MatrixXd q;            // samples x joints, rad, smoothed
  Eigen::MatrixXd q_resampled;  // the same before smoothing
  long long messages = 0;       // on the channel (or csv rows)
  long long dropped = 0;        // messages not decoded, of another joint count, or out of order
  long long gaps = 0;           // message intervals above 2.5 times the median interval
  double largest_gap = 0.0;     // s, the largest message interval
  // The raw message times (s from the first), for counting the samples of a segment.
  Eigen::VectorXd raw_t;
};

// A span of motion found by the automatic segmenting, in the recording's time (s).
struct Segment {
  double from = 0.0;
  double to = 0.0;
};

// The automatic segments: the joint speed (segment_speed) above
// threshold for at least min_time starts a motion, below it for at least min_time ends it; each
// segment is widened to where the speed falls below 5 % of the threshold (the slow start and end
// of the motion), then by min_time / 2 of rest on both sides (within the recording).
std::vector<Segment> find_segments(const Eigen::VectorXd& t, const Eigen::MatrixXd& q,
                                   double threshold, double min_time);

// Savitzky-Golay filter of each column of y (uniform samples dt apart): the value (derivative 0)
// or the first or second time derivative, at each sample, of the least-squares polynomial of
// degree order through the window samples around it (at the ends, the first or last window).
// window odd, > order, <= rows, derivative <= order (else std::invalid_argument).
Eigen::MatrixXd savitzky_golay(const Eigen::MatrixXd& y, int window, int order, int derivative = 0,
                               double dt = 1.0);

// The joint speed the segmenting thresholds (rad/s, 2-norm over the joints, per sample): the
// derivative of a quadratic Savitzky-Golay fit over min_time of the positions q (dt apart).
Eigen::VectorXd segment_speed(const Eigen::MatrixXd& q, double dt, double min_time);

// Parses the command line (argv without the program name); throws InputError.
Options parse_options(const std::vector<std::string>& args);

// Runs dmp-learn: writes the model and prints the report (one JSON object) on out. Returns the
// exit code: 0, or 2 with the reason on err (bad input, bad command line, bad configuration).
int run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace dmpfield::learn
