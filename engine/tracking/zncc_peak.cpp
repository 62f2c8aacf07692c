#include "engine/tracking/zncc_peak.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include <opencv2/core/hal/intrin.hpp>

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#include <immintrin.h>
#define PM_ZNCC_AVX2 1
#endif

namespace pm {
namespace {

std::vector<int32_t> pairWeights(const cv::Mat& t) {
  const int pairs = (t.rows + 1) / 2;
  std::vector<int32_t> w(size_t(pairs) * t.cols);
  for (int p = 0; p < pairs; ++p) {
    const uchar* a = t.ptr<uchar>(2 * p);
    const uchar* b = 2 * p + 1 < t.rows ? t.ptr<uchar>(2 * p + 1) : nullptr;
    for (int x = 0; x < t.cols; ++x) {
      const uint32_t packed = uint32_t(a[x]) | (b ? uint32_t(b[x]) << 16 : 0u);
      std::memcpy(&w[size_t(p) * t.cols + x], &packed, sizeof packed);
    }
  }
  return w;
}

// The window's rows interleaved in vertical pairs: row r holds (w[r][x], w[r+1][x]) as two int16
// for every column x (0 past the last row and the last column), so that one 16-bit multiply-add
// against a template column's packed pair (ZnccTemplate::pair_weights) adds two taps of the
// correlation for each of several neighbouring placements, with no unpacking in the inner loop.
// The rows are padded with zeros to `placements` (a multiple of 8) + the template width - 1
// columns: the kernels compute whole blocks of 8 placements and the extra ones are ignored.
struct PairedRows {
  std::vector<int16_t> z;
  int stride = 0;  // int16 per row
  const int16_t* row(int r) const { return z.data() + size_t(r) * stride; }
};

void pairRows(const cv::Mat& w, int placements, int tw, PairedRows& out) {
  out.stride = 2 * (placements + tw - 1);
  out.z.assign(size_t(w.rows) * out.stride, 0);
  for (int r = 0; r < w.rows; ++r) {
    const uchar* a = w.ptr<uchar>(r);
    int16_t* z = out.z.data() + size_t(r) * out.stride;
    if (r + 1 < w.rows) {
      const uchar* b = w.ptr<uchar>(r + 1);
      for (int x = 0; x < w.cols; ++x) z[2 * x] = a[x], z[2 * x + 1] = b[x];
    } else {
      for (int x = 0; x < w.cols; ++x) z[2 * x] = a[x];
    }
  }
}

// corr[x] for x in [0, placements) of the placement row whose top window row is `z` (paired rows
// z, z + 2 stride, ...; `pairs` of them, `tw` template columns each). Exact in int32: a 21x21
// template correlates to at most 441 * 255^2 < 2^31.
void correlateRowScalar(const int16_t* z, int stride, const int32_t* w, int pairs, int tw, int placements,
                        int32_t* corr) {
  for (int x = 0; x < placements; ++x) {
    int32_t acc = 0;
    for (int p = 0; p < pairs; ++p) {
      const int16_t* zr = z + size_t(2 * p) * stride + 2 * x;
      const int32_t* wr = w + size_t(p) * tw;
      for (int tx = 0; tx < tw; ++tx) {
        const uint32_t packed = uint32_t(wr[tx]);
        acc += int32_t(zr[2 * tx]) * int32_t(packed & 0xffffu) + int32_t(zr[2 * tx + 1]) * int32_t(packed >> 16);
      }
    }
    corr[x] = acc;
  }
}

#if CV_SIMD128
// K registers of 4 placements each, from placement x0; the weights broadcast once per tap pair.
template <int K>
inline void blockSimd128(const int16_t* z, int stride, const int32_t* w, int pairs, int tw, int x0, int32_t* corr) {
  cv::v_int32x4 acc[K];
  for (int k = 0; k < K; ++k) acc[k] = cv::v_setzero_s32();
  for (int p = 0; p < pairs; ++p) {
    const int16_t* zr = z + size_t(2 * p) * stride + 2 * x0;
    const int32_t* wr = w + size_t(p) * tw;
    for (int tx = 0; tx < tw; ++tx) {
      const cv::v_int16x8 wv = cv::v_reinterpret_as_s16(cv::v_setall_s32(wr[tx]));
      for (int k = 0; k < K; ++k) acc[k] += cv::v_dotprod(cv::v_load(zr + 2 * tx + 8 * k), wv);
    }
  }
  for (int k = 0; k < K; ++k) cv::v_store(corr + x0 + 4 * k, acc[k]);
}

void correlateRowSimd128(const int16_t* z, int stride, const int32_t* w, int pairs, int tw, int placements,
                         int32_t* corr) {
  // Up to 8 accumulators (32 placements) per pass: the weights are loaded once per pass.
  for (int x0 = 0; x0 < placements;) {
    const int rem = placements - x0;  // a multiple of 8
    if (rem >= 32) blockSimd128<8>(z, stride, w, pairs, tw, x0, corr), x0 += 32;
    else if (rem == 24) blockSimd128<6>(z, stride, w, pairs, tw, x0, corr), x0 += 24;
    else if (rem == 16) blockSimd128<4>(z, stride, w, pairs, tw, x0, corr), x0 += 16;
    else blockSimd128<2>(z, stride, w, pairs, tw, x0, corr), x0 += 8;
  }
}
#endif

#ifdef PM_ZNCC_AVX2
template <int K>
__attribute__((target("avx2"))) inline void blockAvx2(const int16_t* z, int stride, const int32_t* w, int pairs,
                                                      int tw, int x0, int32_t* corr) {
  __m256i acc[K];
  for (int k = 0; k < K; ++k) acc[k] = _mm256_setzero_si256();
  for (int p = 0; p < pairs; ++p) {
    const int16_t* zr = z + size_t(2 * p) * stride + 2 * x0;
    const int32_t* wr = w + size_t(p) * tw;
    for (int tx = 0; tx < tw; ++tx) {
      const __m256i wv = _mm256_set1_epi32(wr[tx]);
      for (int k = 0; k < K; ++k)
        acc[k] = _mm256_add_epi32(
            acc[k], _mm256_madd_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(zr + 2 * tx + 16 * k)), wv));
    }
  }
  for (int k = 0; k < K; ++k) _mm256_storeu_si256(reinterpret_cast<__m256i*>(corr + x0 + 8 * k), acc[k]);
}

__attribute__((target("avx2"))) void correlateRowAvx2(const int16_t* z, int stride, const int32_t* w, int pairs,
                                                      int tw, int placements, int32_t* corr) {
  // Up to 4 accumulators (32 placements) per pass.
  for (int x0 = 0; x0 < placements;) {
    const int rem = placements - x0;  // a multiple of 8
    if (rem >= 32) blockAvx2<4>(z, stride, w, pairs, tw, x0, corr), x0 += 32;
    else if (rem == 24) blockAvx2<3>(z, stride, w, pairs, tw, x0, corr), x0 += 24;
    else if (rem == 16) blockAvx2<2>(z, stride, w, pairs, tw, x0, corr), x0 += 16;
    else blockAvx2<1>(z, stride, w, pairs, tw, x0, corr), x0 += 8;
  }
}

bool haveAvx2() {
  static const bool yes = __builtin_cpu_supports("avx2");
  return yes;
}
#endif

using RowKernel = void (*)(const int16_t*, int, const int32_t*, int, int, int, int32_t*);

RowKernel rowKernel(ZnccKernel k) {
#ifdef PM_ZNCC_AVX2
  if (k == ZnccKernel::Auto && haveAvx2()) return correlateRowAvx2;
#endif
#if CV_SIMD128
  if (k != ZnccKernel::Scalar) return correlateRowSimd128;
#endif
  (void)k;
  return correlateRowScalar;
}

struct Scratch {
  PairedRows rows;
  std::vector<int32_t> corr, col_sum, col_sq, prefix32;
  std::vector<int64_t> prefix64;
  std::vector<double> box_sum, box_sq, num, diff2;
};

// Box sums along one placement row: box[x] = sum of col[x .. x + tw - 1] for x < cols, as
// differences of the row's prefix sums in T (the caller picks T wide enough for the whole row's
// sum: exact). The running sums stay in registers; the differences vectorize.
template <typename T>
void boxSums(const int32_t* __restrict col_sum, const int32_t* __restrict col_sq, int wc, int tw, int cols,
             T* __restrict ps, T* __restrict pq, double* __restrict box_sum, double* __restrict box_sq) {
  T run_s = 0, run_q = 0;
  ps[0] = pq[0] = 0;
  for (int x = 0; x < wc; ++x) {
    run_s += col_sum[x], run_q += col_sq[x];
    ps[x + 1] = run_s, pq[x + 1] = run_q;
  }
  for (int x = 0; x < cols; ++x) box_sum[x] = double(ps[x + tw] - ps[x]);
  for (int x = 0; x < cols; ++x) box_sq[x] = double(pq[x + tw] - pq[x]);
}

// Per placement of one row: num = corr - sum * mean, diff2 = max(sum2 - sum^2 / area, 0) (as
// cv::matchTemplate's common_matchTemplate). Returns whether any placement has num > 0 and
// num^2 >= prune * diff2 (a candidate to beat the best; with prune > 0 the others cannot). Element by element the same IEEE operations in the same order as the scalar
// tail, so the same values.
bool normalizeRow(const int32_t* corr, const double* box_sum, const double* box_sq, int cols, double mean,
                  double inv_area, double prune, double* nums, double* diff2s) {
  int x = 0;
  bool any = false;
#if CV_SIMD128_64F
  const cv::v_float64x2 vmean = cv::v_setall_f64(mean), vinv = cv::v_setall_f64(inv_area),
                        vprune = cv::v_setall_f64(prune), zero = cv::v_setzero_f64();
  cv::v_float64x2 cand = zero;
  for (; x + 4 <= cols; x += 4) {
    const cv::v_int32x4 c = cv::v_load(corr + x);
    const cv::v_float64x2 c2[2] = {cv::v_cvt_f64(c), cv::v_cvt_f64_high(c)};
    for (int h = 0; h < 2; ++h) {
      const cv::v_float64x2 sum = cv::v_load(box_sum + x + 2 * h), sq = cv::v_load(box_sq + x + 2 * h);
      const cv::v_float64x2 num = c2[h] - sum * vmean;
      const cv::v_float64x2 diff2 = cv::v_max(zero, sq - sum * sum * vinv);  // std::max(v, 0.0), -0 kept
      const cv::v_float64x2 m = num * num - vprune * diff2;
      cv::v_store(nums + x + 2 * h, num);
      cv::v_store(diff2s + x + 2 * h, diff2);
      cand = cand | ((num > zero) & (m >= zero));
    }
  }
  any = cv::v_check_any(cand);
#endif
  for (; x < cols; ++x) {
    const double sum = box_sum[x];
    const double num = double(corr[x]) - sum * mean;
    const double diff2 = std::max(box_sq[x] - sum * sum * inv_area, 0.0);
    nums[x] = num;
    diff2s[x] = diff2;
    any = any || (num > 0.0 && num * num - prune * diff2 >= 0.0);
  }
  return any;
}

}  // namespace

ZnccTemplate::ZnccTemplate(const cv::Mat& t) : pixels(t) {
  CV_Assert(t.empty() || t.type() == CV_8UC1);
  if (t.empty()) return;
  // As cv::matchTemplate (TM_CCOEFF_NORMED) derives them, so that the scores are the same.
  cv::Scalar m, sdv;
  cv::meanStdDev(t, m, sdv);
  const double var = sdv[0] * sdv[0];
  mean = m[0];
  flat = var < DBL_EPSILON;
  norm = std::sqrt(var) / std::sqrt(1.0 / (double(t.rows) * t.cols));
  pair_weights = pairWeights(t);
}

ZnccPeak bestZncc(const cv::Mat& window, const ZnccTemplate& templ, ZnccKernel kernel) {
  const cv::Mat& t = templ.pixels;
  CV_Assert(window.type() == CV_8UC1 && !t.empty() && window.rows >= t.rows && window.cols >= t.cols);
  const int th = t.rows, tw = t.cols, rows = window.rows - th + 1, cols = window.cols - tw + 1;
  if (templ.flat) return {cv::Point(0, 0), 1.0f};  // cv::matchTemplate fills the result with 1
  // The correlation is exact in int32 up to 33025 template pixels (a 181x181 template).
  CV_Assert(int64_t(th) * tw * 255 * 255 < (int64_t(1) << 31));
  const int pairs = (th + 1) / 2;
  std::vector<int32_t> own_weights;
  const int32_t* weights = templ.pair_weights.data();
  if (templ.pair_weights.size() != size_t(pairs) * tw) own_weights = pairWeights(t), weights = own_weights.data();
  // Scratch buffers kept per thread: the arrival rule calls this 40 times per frame pair.
  thread_local Scratch s;
  const int padded = (cols + 7) & ~7;  // whole blocks of 8 placements
  pairRows(window, padded, tw, s.rows);
  const RowKernel correlate = rowKernel(kernel);
  const int wc = window.cols;
  // The row prefix sums fit int32 when a whole row of squares does (wc * th * 255^2 < 2^31).
  const bool narrow = int64_t(wc) * th * 255 * 255 < (int64_t(1) << 31);
  for (auto* v : {&s.corr, &s.col_sum, &s.col_sq}) v->assign(size_t(std::max(padded, window.cols)), 0);
  s.prefix32.resize(2 * size_t(wc + 1));
  s.prefix64.resize(2 * size_t(wc + 1));
  for (auto* v : {&s.box_sum, &s.box_sq, &s.num, &s.diff2}) v->resize(size_t(cols));
  int32_t* const corr = s.corr.data();
  int32_t* const col_sum = s.col_sum.data();
  int32_t* const col_sq = s.col_sq.data();
  double* const box_sum = s.box_sum.data();
  double* const box_sq = s.box_sq.data();
  double* const nums = s.num.data();
  double* const diff2s = s.diff2.data();
  // Box sums of the window's grey levels and their squares: per-column sums over the template's
  // rows (int32: at most rows * 255^2), slid down one row per placement row, then along the row.
  // The same integers as integral images, so the same scores.
  for (int r = 0; r < th; ++r) {
    const uchar* p = window.ptr<uchar>(r);
    for (int x = 0; x < wc; ++x) col_sum[x] += p[x], col_sq[x] += int32_t(p[x]) * p[x];
  }
  const double inv_area = 1.0 / (double(th) * tw);
  ZnccPeak best{cv::Point(0, 0), -std::numeric_limits<float>::infinity()};
  // Once the best score b is positive, a placement with num <= 0 or num^2 < (b (1 - 1e-6))^2 *
  // norm^2 * diff2 scores below b (the float rounding of num / d cannot reach b from 1e-6 below
  // it), so its square root and division are skipped: most placements, and the same peak. Each
  // row uses the level reached before it (never above the current one: still exact), and a row
  // without a candidate is not scanned at all.
  double prune = 0.0;  // (b (1 - 1e-6) norm)^2, 0 while b <= 0
  for (int y = 0; y < rows; ++y) {
    if (y > 0) {
      const uchar* out = window.ptr<uchar>(y - 1);
      const uchar* in = window.ptr<uchar>(y + th - 1);
      for (int x = 0; x < wc; ++x)
        col_sum[x] += int32_t(in[x]) - out[x], col_sq[x] += int32_t(in[x]) * in[x] - int32_t(out[x]) * out[x];
    }
    correlate(s.rows.row(y), s.rows.stride, weights, pairs, tw, padded, corr);
    if (narrow)
      boxSums(col_sum, col_sq, wc, tw, cols, s.prefix32.data(), s.prefix32.data() + wc + 1, box_sum, box_sq);
    else
      boxSums(col_sum, col_sq, wc, tw, cols, s.prefix64.data(), s.prefix64.data() + wc + 1, box_sum, box_sq);
    const double prune_row = prune;
    const bool any = normalizeRow(corr, box_sum, box_sq, cols, templ.mean, inv_area, prune_row, nums, diff2s);
    if (prune_row > 0.0 && !any) continue;
    for (int x = 0; x < cols; ++x) {
      double num = nums[x];
      const double diff2 = diff2s[x];
      if (prune > 0.0 && (num <= 0.0 || num * num < prune * diff2)) continue;  // the level reached so far
      // The guards of common_matchTemplate.
      const double d = diff2 <= std::min(0.5, 10 * FLT_EPSILON * box_sq[x]) ? 0.0 : std::sqrt(diff2) * templ.norm;
      if (std::abs(num) < d)
        num /= d;
      else if (std::abs(num) < d * 1.125)
        num = num > 0 ? 1 : -1;
      else
        num = 0;
      const float score = float(num);
      if (score > best.score) {  // the first maximum, as cv::minMaxLoc
        best = {cv::Point(x, y), score};
        const double b = double(score) * (1.0 - 1e-6) * templ.norm;
        prune = score > 0.f ? b * b : 0.0;
      }
    }
  }
  return best;
}

}  // namespace pm
