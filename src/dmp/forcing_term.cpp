// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/dmp/forcing_term.hpp"

#include "dmpfield/dmp/window_exp.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <algorithm>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace dmpfield {

namespace {

// sum_k w[k] phi[k] for k < count: with SSE2 two pairs of partial sums (four products in flight),
// so the additions do not wait on each other; then the tail. No allocation.
double window_dot(const double* w, const double* phi, int count) {
  int k = 0;
  double sum = 0.0;
#if defined(__SSE2__)
  __m128d a0 = _mm_setzero_pd(), a1 = _mm_setzero_pd();
  for (; k + 4 <= count; k += 4) {
    a0 = _mm_add_pd(a0, _mm_mul_pd(_mm_loadu_pd(w + k), _mm_loadu_pd(phi + k)));
    a1 = _mm_add_pd(a1, _mm_mul_pd(_mm_loadu_pd(w + k + 2), _mm_loadu_pd(phi + k + 2)));
  }
  if (k + 2 <= count) {
    a0 = _mm_add_pd(a0, _mm_mul_pd(_mm_loadu_pd(w + k), _mm_loadu_pd(phi + k)));
    k += 2;
  }
  a0 = _mm_add_pd(a0, a1);
  sum = _mm_cvtsd_f64(_mm_add_sd(a0, _mm_unpackhi_pd(a0, a0)));
#endif
  for (; k < count; ++k) sum += w[k] * phi[k];
  return sum;
}

}  // namespace

ForcingTerm::ForcingTerm(const BasisFunctions& basis, const Eigen::MatrixXd& weights,
                         ForcingGate gate, double gate_window)
    : basis_(basis),
      weights_(weights),
      gate_(gate),
      // kNone: a gate that is always open (x >= -inf), so evaluate() has no branch on it.
      gate_open_(gate == ForcingGate::kNone ? -INFINITY : std::exp(-basis.alpha_x())),
      gate_closed_(std::exp(-basis.alpha_x() * (1.0 + gate_window))) {
  if (weights.rows() != basis.size() || weights.cols() < 1) {
    std::ostringstream message;
    message << "forcing weights: " << weights.rows() << " x " << weights.cols()
            << ", expected n_basis = " << basis.size() << " rows and at least one column";
    throw std::invalid_argument(message.str());
  }
  if (!weights.allFinite()) throw std::invalid_argument("forcing weights: not all finite");
  if (!(std::isfinite(gate_window) && gate_window > 0.0)) {
    std::ostringstream message;
    message << "DMP parameter gate_window = " << gate_window << ": expected a finite value > 0";
    throw std::invalid_argument(message.str());
  }
}

double ForcingTerm::gate(double x) const {
  if (x >= gate_open_) return 1.0;
  if (x <= gate_closed_) return 0.0;
  const double s = (x - gate_closed_) / (gate_open_ - gate_closed_);
  return s * s * s * (s * (6.0 * s - 15.0) + 10.0);
}

void ForcingTerm::evaluate(double x, Eigen::Ref<Eigen::VectorXd> f) const {
  const double g = gate(x);
  if (g == 0.0) {
    f.setZero();
    return;
  }
  BasisFunctions::Active active;
  basis_.activations(x, active);
  evaluate(x, g, active, f);
}

void ForcingTerm::evaluate(double x, double g, const BasisFunctions::Active& active,
                           Eigen::Ref<Eigen::VectorXd> f) const {
  const double scale = g * x;
  const int n = static_cast<int>(weights_.rows());
  const double* phi = active.phi.data();
  for (int d = 0; d < weights_.cols(); ++d) {
    const double* w = weights_.data() + static_cast<Eigen::Index>(d) * n + active.first;
    f[d] = scale * window_dot(w, phi, active.count);
  }
}

Eigen::MatrixXd fit_forcing_weights(const BasisFunctions& basis, const Eigen::VectorXd& x,
                                    const Eigen::MatrixXd& F, Regression regression,
                                    double regularization) {
  const int n = basis.size();
  const int dims = static_cast<int>(F.cols());
  if (F.rows() != x.size()) {
    throw std::invalid_argument("forcing fit: phase samples and targets differ in length");
  }
  const int samples = static_cast<int>(x.size());
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rhs =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>::Zero(n, dims);
  BasisFunctions::Active active;
  if (regression == Regression::kLocallyWeighted) {
    // w_i = sum_j psi_i(x_j) x_j F_j / sum_j psi_i(x_j) x_j^2: the local model f ~ w_i x near c_i,
    // summed over the window of each sample (the psi_i outside it are below e^-40 of the
    // largest psi at x_j, EQUATIONS.md "Windowed basis").
    // The targets row by row (each sample's D values contiguous).
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Fr = F;
    Eigen::VectorXd denominator = Eigen::VectorXd::Zero(n);
    for (int j = 0; j < samples; ++j) {
      basis.raw_activations(x[j], active);
      const double* Fj = Fr.data() + static_cast<Eigen::Index>(j) * dims;
      for (int a = 0; a < active.count; ++a) {
        const double u = active.phi[a] * x[j];
        double* r = rhs.data() + static_cast<Eigen::Index>(active.first + a) * dims;
        for (int d = 0; d < dims; ++d) r[d] += u * Fj[d];
        denominator[active.first + a] += u * x[j];
      }
    }
    Eigen::MatrixXd weights = Eigen::MatrixXd::Zero(n, dims);
    for (int i = 0; i < n; ++i) {
      if (denominator[i] > 0.0) weights.row(i) = rhs.row(i) / denominator[i];
    }
    return weights;
  }
  // Normal equations (Phi^T Phi + r I) W = Phi^T F, accumulated from the windowed activations of
  // each sample into band storage: band[i * S + m] = (Phi^T Phi)(i, i + m), m <= p, with p + 1
  // the widest window (EQUATIONS.md "Banded fit"). Phi is never formed.
  constexpr int S = BasisFunctions::kMaxActive;
  std::vector<double> band(static_cast<std::size_t>(n) * S, 0.0);
  int p = 0;
  // Consecutive samples with the same window are gathered (U: x_j phi_j rows; their targets are
  // the consecutive rows G of F from block_sample) and added as one block product U^T U (upper
  // triangle) and U^T G.
  constexpr int kBlock = 256;
  Eigen::MatrixXd U(kBlock, BasisFunctions::kMaxActive);
  Eigen::MatrixXd gram(BasisFunctions::kMaxActive, BasisFunctions::kMaxActive);
  Eigen::MatrixXd projected(BasisFunctions::kMaxActive, dims);
  int rows = 0, block_first = -1, block_count = 0, block_sample = 0;
  const auto flush = [&] {
    if (rows == 0) return;
    const int w = block_count;
    const auto u = U.topLeftCorner(rows, w);
    auto g = gram.topLeftCorner(w, w);
    g.setZero();
    g.selfadjointView<Eigen::Upper>().rankUpdate(u.transpose());
    auto r = projected.topRows(w);
    r.noalias() = u.transpose() * F.middleRows(block_sample, rows);
    for (int a = 0; a < w; ++a) {
      double* row = band.data() + static_cast<std::size_t>(block_first + a) * S;
      for (int b = a; b < w; ++b) row[b - a] += g(a, b);
      double* target = rhs.data() + static_cast<Eigen::Index>(block_first + a) * dims;
      for (int d = 0; d < dims; ++d) target[d] += r(a, d);
    }
    rows = 0;
  };
  // Samples inside the centres, a chunk at a time: the exponents of every sample's fixed window
  // as the columns of one W x C matrix, exponentiated (window_exp), each column normalised
  // and scaled by x_j (the rows of Phi); samples outside take the growing window one by one.
  const int W = basis.window_size();
  constexpr int kChunk = 256;  // W x 256 exponents: 35 KB at W = 17, in the cache
  Eigen::MatrixXd E(std::max(W, 1), kChunk);
  std::vector<int> starts(kChunk);
  const double* centers = basis.centers().data();
  const double* widths = basis.widths().data();
  for (int j0 = 0; j0 < samples; j0 += kChunk) {
    const int chunk = std::min(kChunk, samples - j0);
    for (int c = 0; c < chunk; ++c) {
      const double xj = x[j0 + c];
      const int start = basis.window_start(xj);
      starts[c] = start;
      if (start < 0) {
        E.col(c).setZero();  // exponentiated with the others, then ignored
        continue;
      }
      double* e = E.col(c).data();
      for (int a = 0; a < W; ++a) {
        const double d = xj - centers[start + a];
        e[a] = -widths[start + a] * d * d;
      }
      const double largest = E.col(c).maxCoeff();
      for (int a = 0; a < W; ++a) e[a] -= largest;
    }
    // Every column's window through one window_exp call (the columns are contiguous; those of
    // samples outside the centres are exponentiated too and ignored).
    window_exp(E.data(), W * chunk);
    for (int c = 0; c < chunk; ++c) {
      const int j = j0 + c;
      if (starts[c] >= 0) {
        const double scale = x[j] / E.col(c).sum();
        if (starts[c] != block_first || W != block_count || rows == kBlock) {
          flush();
          block_first = starts[c];
          block_count = W;
          p = std::max(p, W - 1);
        }
        U.row(rows).head(W) = scale * E.col(c).transpose();
      } else {
        basis.activations(x[j], active);
        if (active.first != block_first || active.count != block_count || rows == kBlock) {
          flush();
          block_first = active.first;
          block_count = active.count;
          p = std::max(p, active.count - 1);
        }
        for (int a = 0; a < active.count; ++a) U(rows, a) = x[j] * active.phi[a];
      }
      if (rows == 0) block_sample = j;  // the block's targets are F's rows from here
      ++rows;
    }
  }
  flush();
  double largest_diagonal = 0.0;
  for (int i = 0; i < n; ++i) largest_diagonal = std::max(largest_diagonal, band[i * S]);
  const double ridge = regularization * largest_diagonal + 1e-300;
  for (int i = 0; i < n; ++i) band[i * S] += ridge;
  // Banded Cholesky A = U^T U in place (U(k, k + m) = band[k * S + m]): N p^2 flops, one
  // factorisation for every dimension.
  for (int k = 0; k < n; ++k) {
    double* row = band.data() + static_cast<std::size_t>(k) * S;
    const double pivot = std::sqrt(row[0]);
    row[0] = pivot;
    const int reach = std::min(p, n - 1 - k);
    const double inverse = 1.0 / pivot;
    for (int m = 1; m <= reach; ++m) row[m] *= inverse;
    for (int m = 1; m <= reach; ++m) {
      double* target = row + static_cast<std::size_t>(m) * S;  // row k + m
      const double ukm = row[m];
      for (int mm = 0; mm <= reach - m; ++mm) target[mm] -= ukm * row[m + mm];
    }
  }
  // U^T y = rhs (forward), then U w = y (backward), every column at once.
  for (int k = 0; k < n; ++k) {
    const double* row = band.data() + static_cast<std::size_t>(k) * S;
    double* yk = rhs.data() + static_cast<Eigen::Index>(k) * dims;
    const double inverse = 1.0 / row[0];
    for (int d = 0; d < dims; ++d) yk[d] *= inverse;
    const int reach = std::min(p, n - 1 - k);
    for (int m = 1; m <= reach; ++m) {
      double* yi = yk + static_cast<Eigen::Index>(m) * dims;
      for (int d = 0; d < dims; ++d) yi[d] -= row[m] * yk[d];
    }
  }
  for (int k = n - 1; k >= 0; --k) {
    const double* row = band.data() + static_cast<std::size_t>(k) * S;
    double* wk = rhs.data() + static_cast<Eigen::Index>(k) * dims;
    const int reach = std::min(p, n - 1 - k);
    for (int m = 1; m <= reach; ++m) {
      const double* wi = wk + static_cast<Eigen::Index>(m) * dims;
      for (int d = 0; d < dims; ++d) wk[d] -= row[m] * wi[d];
    }
    const double inverse = 1.0 / row[0];
    for (int d = 0; d < dims; ++d) wk[d] *= inverse;
  }
  return rhs;
}

Eigen::VectorXd demonstration_phases(const Eigen::VectorXd& t, double alpha_x) {
  const double T = t[t.size() - 1] - t[0];
  return (-alpha_x / T * (t.array() - t[0])).exp().matrix();
}

ForcingTerm learn_forcing_term(const DmpParameters& parameters, const Eigen::VectorXd& x,
                               const Eigen::MatrixXd& F) {
  const BasisFunctions basis(parameters.n_basis, parameters.alpha_x);
  return ForcingTerm(
      basis, fit_forcing_weights(basis, x, F, parameters.regression, parameters.regularization),
      parameters.forcing_gate, parameters.gate_window);
}

}  // namespace dmpfield
