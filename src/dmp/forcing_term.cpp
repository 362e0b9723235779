// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/dmp/forcing_term.hpp"

#include "dmpfield/dmp/window_exp.hpp"
#include "window_exp_avx2.hpp"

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

// A padded function's centre and width: its exponent -(x - 1e6)^2 is far below kWindowExpFloor
// for every phase in [0, 1], so its exponential is exp(kWindowExpFloor) = 3e-308: 0 next to the
// window's largest term (above e^-1), and its weights are 0.
constexpr double kPaddingCenter = 1e6;
constexpr double kPaddingWidth = 1.0;

// The step's window (ForcingTerm::evaluate with a cell), in two parts: window_psi writes
// psi_j = exp(-h_j (x - c_j)^2) for the P functions from c, h (P a multiple of 4) and returns
// their sum; window_rows writes f_d = factor sum_j psi_j w_{j d} for count (a multiple of 4)
// columns of the rows w (stride values apart) into f.
double window_psi_scalar(double x, const double* c, const double* h, int P, double* psi) {
  double sum = 0.0;
  for (int j = 0; j < P; ++j) {
    const double d = x - c[j];
    psi[j] = detail::window_exp_one(-(h[j] * d) * d);
    sum += psi[j];
  }
  return sum;
}

void window_rows_scalar(const double* psi, const double* w, int P, int stride, int count,
                        double factor, double* f) {
  for (int d = 0; d < count; ++d) {
    double acc = 0.0;
    for (int j = 0; j < P; ++j) acc += psi[j] * w[static_cast<std::ptrdiff_t>(j) * stride + d];
    f[d] = factor * acc;
  }
}

#if defined(DMPFIELD_WINDOW_EXP_AVX2)
// psi_j = exp(-h_j (x - c_j)^2) for the P functions from c, h (P a multiple of 4), four at a time;
// returns sum_j psi_j. The step's window and, unnormalised, one row of the fit's V (whose scaling
// by x / sum waits for the block's flush, off the exponentials' chain). psi need not be aligned.
__attribute__((target("avx2,fma"))) double window_psi_avx2(double x, const double* c,
                                                           const double* h, int P, double* psi) {
  const __m256d xv = _mm256_set1_pd(x);
  __m256d sum = _mm256_setzero_pd();
  for (int j = 0; j < P; j += 4) {
    const __m256d d = _mm256_sub_pd(xv, _mm256_loadu_pd(c + j));
    const __m256d hd = _mm256_mul_pd(_mm256_loadu_pd(h + j), d);
    const __m256d p =
        detail::window_exp_four(_mm256_sub_pd(_mm256_setzero_pd(), _mm256_mul_pd(hd, d)));
    _mm256_storeu_pd(psi + j, p);
    sum = _mm256_add_pd(sum, p);
  }
  const __m128d pair = _mm_add_pd(_mm256_castpd256_pd128(sum), _mm256_extractf128_pd(sum, 1));
  return _mm_cvtsd_f64(_mm_add_sd(pair, _mm_unpackhi_pd(pair, pair)));
}

// Four dimensions at a time, four partial sums (consecutive functions) so that the multiply-adds
// do not wait on each other.
__attribute__((target("avx2,fma"))) void window_rows_avx2(const double* psi, const double* w, int P,
                                                          int stride, int count, double factor,
                                                          double* f) {
  const __m256d scale = _mm256_set1_pd(factor);
  const std::ptrdiff_t s = stride;
  for (int d = 0; d < count; d += 4) {
    __m256d a0 = _mm256_setzero_pd(), a1 = a0, a2 = a0, a3 = a0;
    const double* row = w + d;
    for (int j = 0; j < P; j += 4, row += 4 * s) {
      a0 = _mm256_fmadd_pd(_mm256_broadcast_sd(psi + j), _mm256_loadu_pd(row), a0);
      a1 = _mm256_fmadd_pd(_mm256_broadcast_sd(psi + j + 1), _mm256_loadu_pd(row + s), a1);
      a2 = _mm256_fmadd_pd(_mm256_broadcast_sd(psi + j + 2), _mm256_loadu_pd(row + 2 * s), a2);
      a3 = _mm256_fmadd_pd(_mm256_broadcast_sd(psi + j + 3), _mm256_loadu_pd(row + 3 * s), a3);
    }
    const __m256d acc = _mm256_add_pd(_mm256_add_pd(a0, a1), _mm256_add_pd(a2, a3));
    _mm256_storeu_pd(f + d, _mm256_mul_pd(scale, acc));
  }
}
#endif

// C = U^T V for the rows of V = [U | G] (rows x Q, row-major; U its first P columns, P and Q
// multiples of 4): the 4 x 4 tiles of C (P x Q) on and above the diagonal blocks of U^T U, and
// every tile of U^T G. Tiles below are not written.
void gram_rows_scalar(const double* V, int rows, int P, int Q, double* C) {
  for (int a = 0; a < P; ++a) {
    double* c = C + static_cast<std::ptrdiff_t>(a) * Q;
    for (int b = a & ~3; b < Q; ++b) c[b] = 0.0;
  }
  for (int r = 0; r < rows; ++r) {
    const double* v = V + static_cast<std::ptrdiff_t>(r) * Q;
    for (int a = 0; a < P; ++a) {
      const double va = v[a];
      double* c = C + static_cast<std::ptrdiff_t>(a) * Q;
      for (int b = a & ~3; b < Q; ++b) c[b] += va * v[b];
    }
  }
}

#if defined(DMPFIELD_WINDOW_EXP_AVX2)
// Rows a0..a0+3 of C, columns c0..c0+4 NJ-1, over every row of V: 4 NJ accumulators.
template <int NJ>
__attribute__((target("avx2,fma"))) inline void gram_tile_avx2(const double* V, int rows, int Q,
                                                               int a0, int c0, double* C) {
  __m256d acc[4][NJ];
  for (int i = 0; i < 4; ++i) {
    for (int jj = 0; jj < NJ; ++jj) acc[i][jj] = _mm256_setzero_pd();
  }
  const double* v = V;
  for (int r = 0; r < rows; ++r, v += Q) {
    __m256d col[NJ];
    for (int jj = 0; jj < NJ; ++jj) col[jj] = _mm256_loadu_pd(v + c0 + 4 * jj);
    for (int i = 0; i < 4; ++i) {
      const __m256d b = _mm256_broadcast_sd(v + a0 + i);
      for (int jj = 0; jj < NJ; ++jj) acc[i][jj] = _mm256_fmadd_pd(b, col[jj], acc[i][jj]);
    }
  }
  for (int i = 0; i < 4; ++i) {
    for (int jj = 0; jj < NJ; ++jj) {
      _mm256_storeu_pd(C + static_cast<std::ptrdiff_t>(a0 + i) * Q + c0 + 4 * jj, acc[i][jj]);
    }
  }
}

__attribute__((target("avx2,fma"))) void gram_rows_avx2(const double* V, int rows, int P, int Q,
                                                        double* C) {
  for (int a0 = 0; a0 < P; a0 += 4) {
    int c0 = a0;
    for (; c0 + 8 <= Q; c0 += 8) gram_tile_avx2<2>(V, rows, Q, a0, c0, C);
    if (c0 < Q) gram_tile_avx2<1>(V, rows, Q, a0, c0, C);
  }
}

// GCC 12's AVX-512 intrinsics start from _mm512_undefined_pd(), which -W(maybe-)uninitialized
// reports once inlined (a false positive: those lanes are overwritten).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
// window_psi_avx2 and gram_rows_avx2 eight values at a time (AVX-512F), where the CPU has it:
// the same products and sums, grouped in wider vectors.
__attribute__((target("avx512f,avx2,fma"))) double window_row_avx512(double x, const double* c,
                                                                     const double* h, int P,
                                                                     double* v) {
  const __m512d xv = _mm512_set1_pd(x);
  __m512d sum = _mm512_setzero_pd();
  int a = 0;
  for (; a + 8 <= P; a += 8) {
    const __m512d d = _mm512_sub_pd(xv, _mm512_loadu_pd(c + a));
    const __m512d hd = _mm512_mul_pd(_mm512_loadu_pd(h + a), d);
    const __m512d e =
        detail::window_exp_eight(_mm512_sub_pd(_mm512_setzero_pd(), _mm512_mul_pd(hd, d)));
    _mm512_storeu_pd(v + a, e);
    sum = _mm512_add_pd(sum, e);
  }
  if (a < P) {  // the last 4 (P is a multiple of 4): the low half of a vector
    const __mmask8 low = 0x0F;
    const __m512d d = _mm512_sub_pd(xv, _mm512_maskz_loadu_pd(low, c + a));
    const __m512d hd = _mm512_mul_pd(_mm512_maskz_loadu_pd(low, h + a), d);
    const __m512d e =
        detail::window_exp_eight(_mm512_sub_pd(_mm512_setzero_pd(), _mm512_mul_pd(hd, d)));
    _mm512_mask_storeu_pd(v + a, low, e);
    sum = _mm512_mask_add_pd(sum, low, sum, e);
  }
  return _mm512_reduce_add_pd(sum);
}

template <int NJ>
__attribute__((target("avx512f,avx2,fma"))) inline void gram_tile_avx512(const double* V, int rows,
                                                                         int Q, int a0, int c0,
                                                                         double* C) {
  __m512d acc[4][NJ];
  for (int i = 0; i < 4; ++i) {
    for (int jj = 0; jj < NJ; ++jj) acc[i][jj] = _mm512_setzero_pd();
  }
  const double* v = V;
  for (int r = 0; r < rows; ++r, v += Q) {
    __m512d col[NJ];
    for (int jj = 0; jj < NJ; ++jj) col[jj] = _mm512_loadu_pd(v + c0 + 8 * jj);
    for (int i = 0; i < 4; ++i) {
      const __m512d b = _mm512_set1_pd(v[a0 + i]);
      for (int jj = 0; jj < NJ; ++jj) acc[i][jj] = _mm512_fmadd_pd(b, col[jj], acc[i][jj]);
    }
  }
  for (int i = 0; i < 4; ++i) {
    for (int jj = 0; jj < NJ; ++jj) {
      _mm512_storeu_pd(C + static_cast<std::ptrdiff_t>(a0 + i) * Q + c0 + 8 * jj, acc[i][jj]);
    }
  }
}

__attribute__((target("avx512f,avx2,fma"))) void gram_rows_avx512(const double* V, int rows, int P,
                                                                  int Q, double* C) {
  for (int a0 = 0; a0 < P; a0 += 4) {
    int c0 = a0;
    for (; c0 + 16 <= Q; c0 += 16) gram_tile_avx512<2>(V, rows, Q, a0, c0, C);
    if (c0 + 8 <= Q) {
      gram_tile_avx512<1>(V, rows, Q, a0, c0, C);
      c0 += 8;
    }
    if (c0 < Q) gram_tile_avx2<1>(V, rows, Q, a0, c0, C);
  }
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#endif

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
  const int n = basis.size();
  const int dims = static_cast<int>(weights.cols());
  const int window = basis.window_size();
  padded_window_ = window > 0 ? (window + 3) / 4 * 4 : 0;
  padded_dimensions_ = (dims + 3) / 4 * 4;
  padded_centers_.assign(n + 3, kPaddingCenter);
  padded_widths_.assign(n + 3, kPaddingWidth);
  padded_weights_.assign(static_cast<std::size_t>(n + 3) * padded_dimensions_, 0.0);
  for (int i = 0; i < n; ++i) {
    padded_centers_[i] = basis.centers()[i];
    padded_widths_[i] = basis.widths()[i];
    for (int d = 0; d < dims; ++d) {
      padded_weights_[static_cast<std::size_t>(i) * padded_dimensions_ + d] = weights(i, d);
    }
  }
}

void ForcingTerm::evaluate(double x, Eigen::Ref<Eigen::VectorXd> f, int& cell) const {
  const int start = basis_.window_start(x, cell);
  const double g = gate(x);
  if (g == 0.0) {
    f.setZero();
    return;
  }
  if (start < 0) {
    BasisFunctions::Active active;
    basis_.activations(x, active);
    evaluate(x, g, active, f);
    return;
  }
  const int n = basis_.size();
  const int P = padded_window_;
  const int first = std::max(0, std::min(start, n - P));
  const int D = padded_dimensions_;
  alignas(32) double psi[BasisFunctions::kMaxActive + 4];
  alignas(32) double out[64];
  double* fd = f.data();
  const int dims = dimensions();
  const double* c = padded_centers_.data() + first;
  const double* h = padded_widths_.data() + first;
  const double* w = padded_weights_.data() + static_cast<std::size_t>(first) * D;
#if defined(DMPFIELD_WINDOW_EXP_AVX2)
  [[maybe_unused]] const bool avx2 = detail::window_exp_avx2_fma();
#else
  [[maybe_unused]] constexpr bool avx2 = false;
#endif
  double sum;
#if defined(DMPFIELD_WINDOW_EXP_AVX2)
  if (avx2) {
    sum = window_psi_avx2(x, c, h, P, psi);
  } else
#endif
  {
    sum = window_psi_scalar(x, c, h, P, psi);
  }
  const double factor = g * x / sum;
  // f_d = g x sum_j w_{j d} psi_j / sum_j psi_j, 64 dimensions at a time through out.
  for (int d0 = 0; d0 < D; d0 += 64) {
    const int count = std::min(64, D - d0);
#if defined(DMPFIELD_WINDOW_EXP_AVX2)
    if (avx2) {
      window_rows_avx2(psi, w + d0, P, D, count, factor, out);
    } else
#endif
    {
      window_rows_scalar(psi, w + d0, P, D, count, factor, out);
    }
    for (int d = 0; d < count && d0 + d < dims; ++d) fd[d0 + d] = out[d];
  }
}

double ForcingTerm::gate(double x) const {
  if (x >= gate_open_) return 1.0;
  if (x <= gate_closed_) return 0.0;
  const double s = (x - gate_closed_) / (gate_open_ - gate_closed_);
  return s * s * s * (s * (6.0 * s - 15.0) + 10.0);
}

void ForcingTerm::evaluate(double x, Eigen::Ref<Eigen::VectorXd> f) const {
  int cell = -1;  // no hint: the binary search
  evaluate(x, f, cell);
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
  // Consecutive samples with the same window (its first function and count W) are gathered as
  // the rows of V = [U | G]: row j holds x_j phi(x_j) (W values, zeros to P = W rounded up to 4)
  // and F's row j (D values, zeros to D' = D rounded up to 4). One product C = U^T V a block
  // (gram_rows: 4 x 4 tiles, the upper triangle's and U^T G's) adds U^T U to the band and U^T G to
  // the right-hand sides. Phi is never formed.
  const int Dp = (dims + 3) / 4 * 4;
  constexpr int kBlock = 128;
  constexpr int kMaxPadded = BasisFunctions::kMaxActive;  // a multiple of 4
  std::vector<double> V(static_cast<std::size_t>(kBlock) * (kMaxPadded + Dp));
  std::vector<double> C(static_cast<std::size_t>(kMaxPadded) * (kMaxPadded + Dp));
  [[maybe_unused]] const bool avx2 = detail::window_exp_avx2_fma();
  [[maybe_unused]] const bool avx512 = detail::window_exp_avx512();
  int rows = 0, block_first = -1, block_count = 0, block_padded = 0;
  // Rows of the fused path wait for their normalisation v *= x_j / sum (pending_x, pending_sum;
  // 1 and 1 for the rows that are normalised already).
  std::vector<double> pending_x(kBlock), pending_sum(kBlock);
  const auto flush = [&] {
    if (rows == 0) return;
    const int w = block_count;
    const int Q = block_padded + Dp;
    for (int r = 0; r < rows; ++r) pending_x[r] /= pending_sum[r];
    for (int r = 0; r < rows; ++r) {
      double* v = V.data() + static_cast<std::size_t>(r) * Q;
      const double scale = pending_x[r];
      for (int a = 0; a < block_padded; ++a) v[a] *= scale;
    }
#if defined(DMPFIELD_WINDOW_EXP_AVX2)
    if (avx512) {
      gram_rows_avx512(V.data(), rows, block_padded, Q, C.data());
    } else if (avx2) {
      gram_rows_avx2(V.data(), rows, block_padded, Q, C.data());
    } else
#endif
    {
      gram_rows_scalar(V.data(), rows, block_padded, Q, C.data());
    }
    for (int a = 0; a < w; ++a) {
      const double* c = C.data() + static_cast<std::size_t>(a) * Q;
      double* row = band.data() + static_cast<std::size_t>(block_first + a) * S;
      for (int b = a; b < w; ++b) row[b - a] += c[b];
      double* target = rhs.data() + static_cast<Eigen::Index>(block_first + a) * dims;
      for (int d = 0; d < dims; ++d) target[d] += c[block_padded + d];
    }
    p = std::max(p, w - 1);
    rows = 0;
  };
  // A new block when the window changes or the block is full; returns V's next row.
  const auto next_row = [&](int first, int count) {
    if (first != block_first || count != block_count || rows == kBlock) {
      flush();
      block_first = first;
      block_count = count;
      block_padded = (count + 3) / 4 * 4;
    }
    return V.data() + static_cast<std::size_t>(rows) * (block_padded + Dp);
  };
  constexpr int kChunk = 256;
  // The targets of a chunk's samples as rows of D' values (zeros after D), read from F column by
  // column; each sample's row is copied after its P window values in V.
  std::vector<double> G(static_cast<std::size_t>(kChunk) * Dp, 0.0);
  const auto put_targets = [&](int c, double* v, double x_j = 1.0, double sum = 1.0) {
    const double* g = G.data() + static_cast<std::size_t>(c) * Dp;
    for (int d = 0; d < Dp; ++d) v[block_padded + d] = g[d];
    pending_x[rows] = x_j;
    pending_sum[rows] = sum;
    ++rows;
  };
  // A sample outside the centres: the growing window (normalised activations) one by one.
  const auto growing = [&](int j, int c) {
    basis.activations(x[j], active);
    double* v = next_row(active.first, active.count);
    for (int a = 0; a < active.count; ++a) v[a] = x[j] * active.phi[a];
    for (int a = active.count; a < block_padded; ++a) v[a] = 0.0;
    put_targets(c, v);
  };
  // Samples inside the centres. Their nearest function's exponent is above -1 (EQUATIONS.md,
  // "Windowed basis"), so the exponentials need no shift by the largest. With AVX2 and N >= P
  // (P = W rounded up to 4): the P functions from min(start, N - P), which hold the fixed window,
  // in one pass a sample (window_psi_avx2). Otherwise the exponents of a chunk's windows as the
  // columns of one P x C matrix (P - W padding rows at kWindowExpFloor: exponentials of 3e-308,
  // nothing in the sum, zeros in V), one window_exp call, then each column normalised and scaled
  // by x_j.
  const int W = basis.window_size();
  const int P0 = (W + 3) / 4 * 4;
  [[maybe_unused]] const bool fused = avx2 && W > 0 && n >= P0;
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(std::max(P0, 4), kChunk);
  std::vector<int> starts(kChunk);
  const double* centers = basis.centers().data();
  const double* widths = basis.widths().data();
  int cell = 0;  // the nearest centre of the last sample: consecutive samples are near
  for (int j0 = 0; j0 < samples; j0 += kChunk) {
    const int chunk = std::min(kChunk, samples - j0);
    for (int d = 0; d < dims; ++d) {
      const double* column = F.col(d).data() + j0;
      for (int c = 0; c < chunk; ++c) G[static_cast<std::size_t>(c) * Dp + d] = column[c];
    }
#if defined(DMPFIELD_WINDOW_EXP_AVX2)
    if (fused) {
      for (int c = 0; c < chunk; ++c) {
        const int j = j0 + c;
        const int start = basis.window_start(x[j], cell);
        if (start < 0) {
          growing(j, c);
          continue;
        }
        const int first = std::min(start, n - P0);
        double* v = next_row(first, P0);
        const double sum = avx512 ? window_row_avx512(x[j], centers + first, widths + first, P0, v)
                                  : window_psi_avx2(x[j], centers + first, widths + first, P0, v);
        put_targets(c, v, x[j], sum);
      }
      continue;
    }
#endif
    for (int c = 0; c < chunk; ++c) {
      const double xj = x[j0 + c];
      const int start = basis.window_start(xj, cell);
      starts[c] = start;
      if (start < 0) continue;  // exponentiated with the others, then ignored
      double* e = E.col(c).data();
      for (int a = 0; a < W; ++a) {
        const double d = xj - centers[start + a];
        e[a] = -(widths[start + a] * d) * d;
      }
      for (int a = W; a < P0; ++a) e[a] = kWindowExpFloor;  // exponentiated in place each chunk
    }
    // Every column's window through one window_exp call (the columns are contiguous; those of
    // samples outside the centres are exponentiated too and ignored).
    window_exp(E.data(), P0 * chunk);
    for (int c = 0; c < chunk; ++c) {
      const int j = j0 + c;
      if (starts[c] < 0) {
        growing(j, c);
        continue;
      }
      double* v = next_row(starts[c], W);
      const double* e = E.col(c).data();
      // Four partial sums (the padding adds nothing), then V's row: P values.
      double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
      for (int a = 0; a < P0; a += 4) {
        s0 += e[a];
        s1 += e[a + 1];
        s2 += e[a + 2];
        s3 += e[a + 3];
      }
      const double scale = x[j] / ((s0 + s1) + (s2 + s3));
      // The padding as zeros: scale * 3e-308 would be subnormal, and slow in the products.
      for (int a = 0; a < W; ++a) v[a] = scale * e[a];
      for (int a = W; a < P0; ++a) v[a] = 0.0;
      put_targets(c, v);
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
  Eigen::VectorXd x = -alpha_x / T * (t.array() - t[0]);
  // The exponents lie in [-alpha_x, 0]: window_exp's range (within 2 ulp of std::exp) down to
  // kWindowExpFloor; beyond it the library's exp.
  if (-alpha_x >= kWindowExpFloor) {
    window_exp(x.data(), static_cast<int>(x.size()));
  } else {
    x = x.array().exp().matrix();
  }
  return x;
}

ForcingTerm learn_forcing_term(const DmpParameters& parameters, const Eigen::VectorXd& x,
                               const Eigen::MatrixXd& F) {
  const BasisFunctions basis(parameters.n_basis, parameters.alpha_x);
  return ForcingTerm(
      basis, fit_forcing_weights(basis, x, F, parameters.regression, parameters.regularization),
      parameters.forcing_gate, parameters.gate_window);
}

}  // namespace dmpfield
