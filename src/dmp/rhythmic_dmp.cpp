// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/dmp/rhythmic_dmp.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace dmpfield {
namespace {

constexpr double kTwoPi = 2.0 * 3.14159265358979323846;
// Exponents this far below the largest are dropped from the fit's sums (e^-40 = 4e-18).
constexpr double kExponentCutoff = 40.0;
// Autocorrelation: the coarse grid's most samples, the smallest accepted peak.
constexpr int kMaxCoarseSamples = 4096;
constexpr double kMinPeakCorrelation = 0.3;
constexpr double kPeakRun = 0.9;
constexpr double kFitWindow = 0.05;

[[noreturn]] void reject(const char* name, double value, const std::string& expected) {
  std::ostringstream message;
  message << "rhythmic DMP " << name << " = " << value << ": expected " << expected;
  throw std::invalid_argument(message.str());
}

// phi mod 2 pi in [0, 2 pi).
double wrap(double phi) {
  double w = std::fmod(phi, kTwoPi);
  if (w < 0.0) w += kTwoPi;
  return w >= kTwoPi ? 0.0 : w;
}

// The correlation coefficient of the samples 0..n-k-1 with the samples k..n-1 (each with its own
// mean removed per column, summed over the columns): 1 at a lag of one period of a periodic
// signal, whatever part of a period the overlap holds.
double autocorrelation(const Eigen::MatrixXd& x, int k, Eigen::Index m = -1) {
  if (m < 0) m = x.rows() - k;
  double ab = 0.0, aa = 0.0, bb = 0.0;
  for (Eigen::Index d = 0; d < x.cols(); ++d) {
    const auto a = x.col(d).head(m).array() - x.col(d).head(m).mean();
    const auto b = x.col(d).segment(k, m).array() - x.col(d).segment(k, m).mean();
    ab += (a * b).sum();
    aa += a.square().sum();
    bb += b.square().sum();
  }
  return aa > 0.0 && bb > 0.0 ? ab / std::sqrt(aa * bb) : 0.0;
}

// The peak lag (in samples, fractional) of the autocorrelation of x after its first zero
// crossing, searched over integer lags [first, last] when given (else the whole range).
struct Peak {
  double lag = 0.0;
  double value = 0.0;
};

Peak autocorrelation_peak(const Eigen::MatrixXd& x, int first, int last) {
  const Eigen::Index n = x.rows();
  const int max_lag = static_cast<int>(3 * n / 4);
  const bool free_search = first < 0;
  if (free_search) {
    first = 1;
    while (first <= max_lag && autocorrelation(x, first) > 0.0) ++first;
    if (first > max_lag) {
      throw std::invalid_argument(
          "rhythmic DMP period: the demonstration's autocorrelation never crosses zero within 3/4 "
          "of its length, expected a periodic demonstration of at least two periods");
    }
    last = max_lag;
  }
  first = std::max(first, 1);
  last = std::min(last, max_lag);
  std::vector<double> r(static_cast<std::size_t>(last - first + 1));
  for (int k = first; k <= last; ++k) r[k - first] = autocorrelation(x, k);
  // The largest value of the first run of lags within kPeakRun of the global maximum: the first
  // period, not a multiple of it (whose correlation is as high up to noise).
  const double largest = *std::max_element(r.begin(), r.end());
  std::size_t start = 0;
  while (r[start] < kPeakRun * largest) ++start;
  std::size_t best_index = start;
  for (std::size_t k = start; k < r.size() && r[k] >= kPeakRun * largest; ++k) {
    if (r[k] > r[best_index]) best_index = k;
  }
  const int best = first + static_cast<int>(best_index);
  const double best_value = r[best_index];
  if (free_search && best == last) {
    throw std::invalid_argument(
        "rhythmic DMP period: the demonstration's autocorrelation has no peak within 3/4 of its "
        "length, expected a periodic demonstration of at least 1.5 periods");
  }
  Peak peak{static_cast<double>(best), best_value};
  // A parabola fitted by least squares to the lags within kFitWindow of the peak's (at least one
  // on each side): the noise of single lags averages out, and over +-5 % of a period a cosine is
  // a parabola to 1 %.
  const int half = std::max(1, static_cast<int>(std::lround(kFitWindow * best)));
  if (best - half < 1 || best + half > max_lag) return peak;
  // The vertex of the parabola through the correlations of the window's lags (overlap m: every
  // lag's own, n - k, when m < 0).
  const auto vertex = [&](Eigen::Index m) {
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    for (int k = -half; k <= half; ++k) {
      const double u = static_cast<double>(k) / half;
      const Eigen::Vector3d basis(1.0, u, u * u);
      const double value = m < 0 && k + best >= first && k + best <= last
                               ? r[static_cast<std::size_t>(k + best - first)]
                               : autocorrelation(x, k + best, m);
      normal += basis * basis.transpose();
      rhs += value * basis;
    }
    const Eigen::Vector3d c = normal.ldlt().solve(rhs);
    return c[2] < 0.0 ? best + std::clamp(-c[1] / (2.0 * c[2]), -1.0, 1.0) * half
                      : static_cast<double>(best);
  };
  peak.lag = vertex(-1);
  // Overlaps of different lengths that are not whole periods make the correlation lean to one
  // side of the peak (0.07 % of a period on a clean figure eight): once more with one overlap for
  // every lag of the window, a whole number of periods of the first estimate.
  const double whole = std::floor((n - best - half) / peak.lag) * peak.lag;
  peak.lag = vertex(whole >= peak.lag ? static_cast<Eigen::Index>(std::lround(whole))
                                      : static_cast<Eigen::Index>(n - best - half));
  return peak;
}

}  // namespace

double RhythmicParameters::beta() const { return std::isnan(beta_z) ? alpha_z / 4.0 : beta_z; }

double RhythmicParameters::width() const {
  return std::isnan(basis_width) ? 2.5 * n_basis : basis_width;
}

void RhythmicParameters::validate() const {
  if (!(std::isfinite(alpha_z) && alpha_z > 0.0)) reject("alpha_z", alpha_z, "a finite value > 0");
  if (!std::isnan(beta_z) && !(std::isfinite(beta_z) && beta_z > 0.0)) {
    reject("beta_z", beta_z, "a finite value > 0 (or unset for alpha_z / 4)");
  }
  if (n_basis < 2 || n_basis > kMaxBasisFunctions) {
    reject("n_basis", n_basis, "an integer in [2, " + std::to_string(kMaxBasisFunctions) + "]");
  }
  if (!std::isnan(basis_width) && !(std::isfinite(basis_width) && basis_width > 0.0)) {
    reject("basis_width", basis_width, "a finite value > 0 (or unset for 2.5 n_basis)");
  }
  if (!(std::isfinite(regularization) && regularization >= 0.0)) {
    reject("regularization", regularization, "a finite value >= 0");
  }
  if (substeps < 1) reject("substeps", substeps, "an integer >= 1");
  if (!(std::isfinite(retarget_gain) && retarget_gain > 0.0)) {
    reject("retarget_gain", retarget_gain, "a finite value > 0");
  }
}

PeriodEstimate estimate_period(const Trajectory& raw) {
  raw.validate();
  const int n = raw.size();
  const double spacing = raw.duration() / (n - 1);
  // Uniform grid of the mean spacing, linear interpolation, mean removed.
  Eigen::MatrixXd x(n, raw.dimensions());
  int j = 0;
  for (int k = 0; k < n; ++k) {
    const double t = raw.t[0] + k * spacing;
    while (j + 2 < n && raw.t[j + 1] <= t) ++j;
    const double s = std::clamp((t - raw.t[j]) / (raw.t[j + 1] - raw.t[j]), 0.0, 1.0);
    x.row(k) = (1.0 - s) * raw.y.row(j) + s * raw.y.row(j + 1);
  }
  const double scale = 1.0 + x.cwiseAbs().maxCoeff();
  x.rowwise() -= x.colwise().mean();
  if (!(x.cwiseAbs().maxCoeff() > 1e-12 * scale)) {
    throw std::invalid_argument(
        "rhythmic DMP period: the demonstration does not move, expected a periodic motion");
  }
  const int block = (n + kMaxCoarseSamples - 1) / kMaxCoarseSamples;
  Peak peak;
  if (block <= 1) {
    peak = autocorrelation_peak(x, -1, -1);
  } else {
    const int m = n / block;
    Eigen::MatrixXd coarse(m, x.cols());
    for (int k = 0; k < m; ++k) coarse.row(k) = x.middleRows(k * block, block).colwise().mean();
    coarse.rowwise() -= coarse.colwise().mean();
    // Block k averages samples k b .. k b + b - 1: a lag of L blocks is L b samples, and the
    // block means' autocorrelation is the samples' smoothed symmetrically (its peak stays).
    peak = autocorrelation_peak(coarse, -1, -1);
    peak.lag *= block;
  }
  if (!(peak.value >= kMinPeakCorrelation)) {
    std::ostringstream message;
    message << "rhythmic DMP period: the autocorrelation's peak is " << peak.value
            << ", expected a periodic demonstration (a peak >= " << kMinPeakCorrelation << ")";
    throw std::invalid_argument(message.str());
  }
  return PeriodEstimate{peak.lag * spacing, peak.value};
}

RhythmicDmp::RhythmicDmp(const RhythmicParameters& parameters, const Trajectory& raw, double period)
    : parameters_(parameters) {
  parameters.validate();
  raw.validate();
  period_estimated_ = std::isnan(period);
  period_ = period_estimated_ ? estimate_period(raw).period : period;
  if (!(std::isfinite(period_) && period_ > 0.0)) {
    reject("period", period_, "a finite value > 0 (s)");
  }
  const Trajectory demo = with_derivatives(raw);
  const double T = demo.duration();
  const double cycles = std::floor(T / period_ * (1.0 + 1e-9));
  if (cycles < 1.0) {
    std::ostringstream expected;
    expected << "at most the demonstration's duration " << T << " s (it must hold a whole period)";
    reject("period", period_, expected.str());
  }
  const double end = demo.t[0] + cycles * period_ * (1.0 + 1e-12);
  int used = 0;
  while (used < demo.size() && demo.t[used] <= end) ++used;
  used = std::min(used, demo.size());
  // The last sample of a whole-period demonstration repeats the first: drop it from the mean.
  const double spacing = T / (demo.size() - 1);
  const int in_mean = used > 1 && demo.t[used - 1] - demo.t[0] >= cycles * period_ - 0.5 * spacing
                          ? used - 1
                          : used;
  const int dims = demo.dimensions();
  const int N = parameters.n_basis;
  const double h = parameters.width();
  const double tau = period_ / kTwoPi;
  const double alpha_z = parameters.alpha_z;
  const double beta_z = parameters.beta();

  centers_.resize(N);
  for (int i = 0; i < N; ++i) centers_[i] = kTwoPi * i / N;
  cos_centers_ = centers_.array().cos();
  sin_centers_ = centers_.array().sin();
  demo_anchor_ = demo.y.topRows(in_mean).colwise().mean().transpose();
  demo_start_ = demo.y.row(0).transpose();
  demo_start_velocity_ = demo.dy.row(0).transpose();

  // Normal equations A w = b of sum_j (phi_j . w - F_j)^2, phi_j the normalised activations, or
  // locally weighted regression on the unnormalised psi (one basis function at a time).
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(N, N);
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(N, dims);
  Eigen::VectorXd lwr_denominator = Eigen::VectorXd::Zero(N);
  Eigen::VectorXd e(N);
  std::vector<int> active;
  active.reserve(N);
  Eigen::RowVectorXd F(dims);
  for (int j = 0; j < used; ++j) {
    const double phi = wrap(kTwoPi * (demo.t[j] - demo.t[0]) / period_);
    F = tau * tau * demo.ddy.row(j) -
        alpha_z * (beta_z * (demo_anchor_.transpose() - demo.y.row(j)) - tau * demo.dy.row(j));
    const double c = std::cos(phi);
    const double s = std::sin(phi);
    double largest = -std::numeric_limits<double>::infinity();
    for (int i = 0; i < N; ++i) {
      e[i] = h * (c * cos_centers_[i] + s * sin_centers_[i] - 1.0);
      largest = std::max(largest, e[i]);
    }
    active.clear();
    double sum = 0.0;
    for (int i = 0; i < N; ++i) {
      if (e[i] < largest - kExponentCutoff) continue;
      e[i] = std::exp(e[i] - largest);
      sum += e[i];
      active.push_back(i);
    }
    if (parameters.regression == Regression::kLocallyWeighted) {
      for (int i : active) {
        b.row(i) += e[i] * F;
        lwr_denominator[i] += e[i];
      }
      continue;
    }
    for (int i : active) {
      const double pi = e[i] / sum;
      b.row(i) += pi * F;
      for (int k : active) A(i, k) += pi * e[k] / sum;
    }
  }
  if (parameters.regression == Regression::kLocallyWeighted) {
    weights_.resize(N, dims);
    for (int i = 0; i < N; ++i) {
      weights_.row(i) = lwr_denominator[i] > 0.0 ? Eigen::RowVectorXd(b.row(i) / lwr_denominator[i])
                                                 : Eigen::RowVectorXd::Zero(dims);
    }
  } else {
    const double ridge = parameters.regularization * A.diagonal().maxCoeff() + 1e-300;
    A.diagonal().array() += ridge;
    weights_ = A.ldlt().solve(b);
  }
  if (!weights_.allFinite()) {
    throw std::invalid_argument(
        "rhythmic DMP: the fitted weights are not finite, expected a demonstration with finite "
        "derivatives (try a larger regularization)");
  }
}

RhythmicDmp::RhythmicDmp(const RhythmicParameters& parameters, const Eigen::MatrixXd& weights,
                         double period, const Eigen::VectorXd& anchor, const Eigen::VectorXd& start,
                         const Eigen::VectorXd& start_velocity)
    : parameters_(parameters), period_(period) {
  parameters.validate();
  if (!(std::isfinite(period) && period > 0.0)) reject("period", period, "a finite value > 0 (s)");
  const int N = parameters.n_basis;
  if (weights.rows() != N || weights.cols() < 1 || !weights.allFinite()) {
    reject("weights rows", static_cast<double>(weights.rows()),
           "n_basis rows of finite weights, one column per dimension");
  }
  const Eigen::Index dims = weights.cols();
  for (const Eigen::VectorXd* v : {&anchor, &start, &start_velocity}) {
    if (v->size() != dims || !v->allFinite()) {
      reject("anchor, start or start velocity size", static_cast<double>(v->size()),
             "one finite value per dimension of the weights");
    }
  }
  centers_.resize(N);
  for (int i = 0; i < N; ++i) centers_[i] = kTwoPi * i / N;
  cos_centers_ = centers_.array().cos();
  sin_centers_ = centers_.array().sin();
  weights_ = weights;
  demo_anchor_ = anchor;
  demo_start_ = start;
  demo_start_velocity_ = start_velocity;
}

void RhythmicDmp::evaluate(double phi, Eigen::Ref<Eigen::VectorXd> psi,
                           Eigen::Ref<Eigen::VectorXd> f) const {
  const int N = static_cast<int>(centers_.size());
  const int dims = dimensions();
  const double h = parameters_.width();
  const double c = std::cos(phi);
  const double s = std::sin(phi);
  double largest = -std::numeric_limits<double>::infinity();
  double* p = psi.data();
  for (int i = 0; i < N; ++i) {
    p[i] = h * (c * cos_centers_[i] + s * sin_centers_[i] - 1.0);
    largest = std::max(largest, p[i]);
  }
  double sum = 0.0;
  for (int i = 0; i < N; ++i) {
    p[i] = std::exp(p[i] - largest);
    sum += p[i];
  }
  const double inverse = 1.0 / sum;
  for (int d = 0; d < dims; ++d) {
    const double* w = weights_.col(d).data();
    double value = 0.0;
    for (int i = 0; i < N; ++i) value += p[i] * w[i];
    f[d] = value * inverse;
  }
}

RhythmicDmpRollout::RhythmicDmpRollout(const RhythmicDmp& dmp, double time_scale)
    : dmp_(dmp),
      alpha_z_(dmp.parameters().alpha_z),
      beta_z_(dmp.parameters().beta()),
      alpha_g_(dmp.parameters().retarget_gain),
      time_scale_(time_scale),
      tau_(time_scale * dmp.tau()),
      y_(dmp.demo_start()),
      z_(Eigen::VectorXd::Zero(dmp.dimensions())),
      dy_(Eigen::VectorXd::Zero(dmp.dimensions())),
      ddy_(Eigen::VectorXd::Zero(dmp.dimensions())),
      anchor_(dmp.demo_anchor()),
      anchor_target_(dmp.demo_anchor()),
      amplitude_(Eigen::VectorXd::Ones(dmp.dimensions())),
      amplitude_target_(Eigen::VectorXd::Ones(dmp.dimensions())),
      anchor_rate_(Eigen::VectorXd::Zero(dmp.dimensions())),
      amplitude_rate_(Eigen::VectorXd::Zero(dmp.dimensions())),
      f_(dmp.dimensions()),
      psi_(dmp.parameters().n_basis) {
  if (!(std::isfinite(time_scale) && time_scale > 0.0)) {
    std::ostringstream message;
    message << "time_scale = " << time_scale << ": expected a finite value > 0";
    throw std::invalid_argument(message.str());
  }
  reset(dmp.demo_start(), dmp.demo_start_velocity() / time_scale, 0.0);
}

Status RhythmicDmpRollout::reset(const Eigen::Ref<const Eigen::VectorXd>& y0,
                                 const Eigen::Ref<const Eigen::VectorXd>& dy0, double phi) {
  if (y0.size() != dimensions() || dy0.size() != dimensions() || !y0.allFinite() ||
      !dy0.allFinite() || !std::isfinite(phi)) {
    return Status::kInvalidArgument;
  }
  phi_ = wrap(phi);
  cycles_ = 0.0;
  t_ = 0.0;
  y_ = y0;
  dy_ = dy0;
  z_ = tau_ * dy0;
  ddy_.setZero();
  anchor_ = anchor_target_;
  amplitude_ = amplitude_target_;
  anchor_rate_.setZero();
  amplitude_rate_.setZero();
  return Status::kOk;
}

Status RhythmicDmpRollout::set_anchor(const Eigen::Ref<const Eigen::VectorXd>& anchor) {
  if (anchor.size() != dimensions() || !anchor.allFinite()) return Status::kInvalidArgument;
  anchor_target_ = anchor;
  return Status::kOk;
}

Status RhythmicDmpRollout::set_amplitude(const Eigen::Ref<const Eigen::VectorXd>& amplitude) {
  if (amplitude.size() != dimensions() || !amplitude.allFinite() || amplitude.minCoeff() < 0.0) {
    return Status::kInvalidArgument;
  }
  amplitude_target_ = amplitude;
  return Status::kOk;
}

Status RhythmicDmpRollout::set_amplitude(double amplitude) {
  if (!(std::isfinite(amplitude) && amplitude >= 0.0)) return Status::kInvalidArgument;
  amplitude_target_.setConstant(amplitude);
  return Status::kOk;
}

Status RhythmicDmpRollout::set_time_scale(double time_scale) {
  if (!(std::isfinite(time_scale) && time_scale > 0.0)) return Status::kInvalidArgument;
  time_scale_ = time_scale;
  tau_ = time_scale * dmp_.tau();
  z_ = tau_ * dy_;
  return Status::kOk;
}

double RhythmicDmpRollout::period() const { return kTwoPi * tau_; }

template <bool kCoupled>
void RhythmicDmpRollout::advance(double dt, const double* coupling) {
  const int substeps = dmp_.parameters().substeps;
  const int dims = dimensions();
  const double h = dt / substeps;
  const double tau = tau_;
  // The critically damped filters tau^2 d2g/dt2 = alpha_g^2 (g_target - g) - 2 alpha_g tau dg/dt
  // (the same for r), advanced exactly over a sub-step: with e = g - g_target, w = alpha_g / tau,
  // e(h) = (e + (de + w e) h) exp(-w h), de(h) = (de - w (de + w e) h) exp(-w h).
  const double w = alpha_g_ / tau;
  const double decay = std::exp(-w * h);
  const auto filter = [&](double& value, double& rate, double target) {
    const double e = value - target;
    const double c = rate + w * e;
    value = target + (e + c * h) * decay;
    rate = (rate - w * c * h) * decay;
  };
  for (int s = 0; s < substeps; ++s) {
    dmp_.evaluate(phi_, psi_, f_);
    for (int d = 0; d < dims; ++d) {
      double force = alpha_z_ * (beta_z_ * (anchor_[d] - y_[d]) - z_[d]) + amplitude_[d] * f_[d];
      if (kCoupled) force += coupling[d];
      const double dz = force / tau;
      z_[d] += h * dz;
      y_[d] += h * z_[d] / tau;
      dy_[d] = z_[d] / tau;
      ddy_[d] = dz / tau;
      filter(anchor_[d], anchor_rate_[d], anchor_target_[d]);
      filter(amplitude_[d], amplitude_rate_[d], amplitude_target_[d]);
    }
    phi_ = wrap(phi_ + h / tau);
  }
  t_ += dt;
  cycles_ += dt / (kTwoPi * tau);
}

Status RhythmicDmpRollout::step(double dt, const Eigen::Ref<const Eigen::VectorXd>& coupling) {
  if (!(std::isfinite(dt) && dt > 0.0) || coupling.size() != dimensions() ||
      !coupling.allFinite()) {
    return Status::kInvalidArgument;
  }
  advance<true>(dt, coupling.data());
  return Status::kOk;
}

Status RhythmicDmpRollout::step(double dt) {
  if (!(std::isfinite(dt) && dt > 0.0)) return Status::kInvalidArgument;
  advance<false>(dt, nullptr);
  return Status::kOk;
}

}  // namespace dmpfield
