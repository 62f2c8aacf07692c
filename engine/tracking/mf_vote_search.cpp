#include "engine/tracking/mf_vote_search.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace pm {
namespace {

// Column phases of the padded current frame for a strided search: phase[q] column j = frame
// column j * stride + q (contiguous rows for the vectorized correlation below).
std::vector<cv::Mat> columnPhases(const cv::Mat& img, int stride) {
  std::vector<cv::Mat> ph(static_cast<size_t>(stride));
  for (int q = 0; q < stride; ++q) {
    const int cols = (img.cols - q + stride - 1) / stride;
    ph[static_cast<size_t>(q)].create(img.rows, cols, CV_32F);
    for (int y = 0; y < img.rows; ++y) {
      const float* s = img.ptr<float>(y);
      float* d = ph[static_cast<size_t>(q)].ptr<float>(y);
      for (int j = 0; j < cols; ++j) d[j] = s[j * stride + q];
    }
  }
  return ph;
}

// Zero-mean template of a CV_8U patch; false when flatter than min_contrast (it does not vote).
bool zeroMeanTemplate(const cv::Mat& tpl, double min_contrast, std::vector<float>& t, double& norm) {
  const int side = tpl.rows, n = side * side;
  double mean = 0.0;
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) mean += tpl.at<uchar>(y, x);
  mean /= n;
  double tss = 0.0;
  t.resize(static_cast<size_t>(n));
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) {
      const double d = tpl.at<uchar>(y, x) - mean;
      t[static_cast<size_t>(y * side + x)] = static_cast<float>(d);
      tss += d * d;
    }
  norm = std::sqrt(tss);
  return std::sqrt(tss / n) >= min_contrast;
}

// ZNCC of the zero-mean side x side template `t` with the window at offsets (ox, oy) of the
// padded frame, origin `o`, for ox = x0, x0 + stride, ... <= x1 (same in y), clamped at 0 and
// added to acc(oy, ox). The score of cv::matchTemplate(TM_CCOEFF_NORMED) (zero-mean template
// times the window, over the norms; a flat window scores 0), computed directly: the template is
// ~11x11 at the search resolution, where matchTemplate's DFT and per-call set-up cost more.
// Also built for AVX2 (picked at run time where the CPU has it): the numerator is the search's cost.
__attribute__((target_clones("avx2", "default")))
void addZnccVotes(const std::vector<float>& t, double tnorm, int side, const std::vector<cv::Mat>& phases,
                  const cv::Mat& inv_norm, cv::Point o, int x0, int x1, int y0, int y1,
                  int stride, cv::Mat& acc, std::vector<float>& row) {
  const int cols = (x1 - x0) / stride + 1;
  row.resize(static_cast<size_t>(cols));
  for (int oy = y0; oy <= y1; oy += stride) {
    std::fill(row.begin(), row.end(), 0.0f);
    // Numerator: sum of the zero-mean template times the window (the window's mean cancels).
    for (int ty = 0; ty < side; ++ty) {
      const float* tr = &t[static_cast<size_t>(ty * side)];
      for (int tx = 0; tx < side; ++tx) {
        const int base = o.x + x0 + tx;
        const cv::Mat& ph = phases[static_cast<size_t>(base % stride)];
        const float* __restrict s = ph.ptr<float>(o.y + oy + ty) + base / stride;
        float* __restrict r = row.data();
        const float w = tr[tx];
        for (int j = 0; j < cols; ++j) r[j] += w * s[j];
      }
    }
    const float* inv = inv_norm.ptr<float>(o.y + oy) + o.x + x0;
    float* a = acc.ptr<float>(oy);
    const float it = static_cast<float>(1.0 / tnorm);
    for (int j = 0; j < cols; ++j) {
      const float z = row[static_cast<size_t>(j)] * it * inv[j * stride];
      if (z > 0.0f) a[x0 + j * stride] += std::min(z, 1.0f);
    }
  }
}

}  // namespace

std::vector<Mat3> centroidAffinityGrid(const Vec2& c, double scale_min, double scale_max, int scale_steps,
                                       double foreshortening_min, int foreshortening_steps) {
  const int ns = std::max(1, scale_steps), nk = std::max(1, foreshortening_steps);
  std::vector<Mat3> grid;
  for (int is = 0; is < ns; ++is) {
    const double s = ns == 1 ? 1.0 : scale_min + (scale_max - scale_min) * is / (ns - 1);
    for (int ik = 0; ik < nk; ++ik) {
      const double k = nk == 1 ? 1.0 : foreshortening_min + (1.0 - foreshortening_min) * ik / (nk - 1);
      Mat3 A = Mat3::Identity();
      A(0, 0) = s * k; A(1, 1) = s;
      A(0, 2) = c.x() - s * k * c.x(); A(1, 2) = c.y() - s * c.y();
      grid.push_back(A);
    }
  }
  return grid;
}

VoteSearchResult voteAlignment(const cv::Mat& init, const cv::Mat& cur, const std::vector<Vec2>& mfs,
                               const VoteSearchParams& p) {
  VoteSearchResult out;
  if (mfs.empty()) return out;
  const double f = p.resolution;
  cv::Mat si, sc;
  cv::resize(init, si, cv::Size(), f, f, cv::INTER_AREA);
  cv::resize(cur, sc, cv::Size(), f, f, cv::INTER_AREA);
  const int r = std::max(1, static_cast<int>(std::ceil(p.radius_px * f)));
  const int h = std::max(2, static_cast<int>(std::lround(p.patch_px * f / 2.0)));
  const int side = 2 * h + 1;
  // The current frame padded so that every search area is inside it (outside: no vote, as the
  // constant border correlates with nothing textured); its float copy and integral images are
  // shared by every candidate and MF.
  cv::Mat padded, padded_f, sum, sqsum;
  cv::copyMakeBorder(sc, padded, r + h, r + h, r + h, r + h, cv::BORDER_REPLICATE);
  padded.convertTo(padded_f, CV_32F);
  cv::integral(padded, sum, sqsum, CV_64F, CV_64F);
  // 1 / the zero-mean norm of every side x side window (by its top-left corner); 0 for a flat
  // window (ZNCC undefined: no vote). Shared by every candidate and MF.
  cv::Mat inv_norm = cv::Mat::zeros(padded.rows - side + 1, padded.cols - side + 1, CV_32F);
  for (int y = 0; y < inv_norm.rows; ++y)
    for (int x = 0; x < inv_norm.cols; ++x) {
      const int yb = y + side, xb = x + side;
      const double s = sum.at<double>(yb, xb) - sum.at<double>(y, xb) - sum.at<double>(yb, x) + sum.at<double>(y, x);
      const double s2 = sqsum.at<double>(yb, xb) - sqsum.at<double>(y, xb) - sqsum.at<double>(yb, x) + sqsum.at<double>(y, x);
      const double var = s2 - s * s / (side * side);
      if (var > 1e-9) inv_norm.at<float>(y, x) = static_cast<float>(1.0 / std::sqrt(var));
    }
  const int stride = std::max(1, p.coarse_stride);
  const std::vector<cv::Mat> coarse_ph = columnPhases(padded_f, stride);
  const std::vector<cv::Mat> fine_ph{padded_f};
  Vec2 c = Vec2::Zero();
  for (const auto& m : mfs) c += m;
  c /= static_cast<double>(mfs.size());
  const int ns = std::max(1, p.scale_steps), nk = std::max(1, p.foreshortening_steps);
  const cv::Rect small(0, 0, si.cols, si.rows);
  cv::Mat acc(2 * r + 1, 2 * r + 1, CV_32F), tpl;
  std::vector<float> row, t;
  // One candidate's votes over the offsets [x0, x1] x [y0, y1] (step `st`, 0..2r = -r..r).
  const auto vote = [&](const Mat3& A, int x0, int x1, int y0, int y1, int st,
                        const std::vector<cv::Mat>& ph, double& mx, cv::Point& loc) {
    acc.setTo(0.0f);
    int voters = 0;
    for (const auto& m : mfs) {
      const Vec2 q = (A * m.homogeneous()).hnormalized() * f;
      const int qx = static_cast<int>(std::lround(q.x())), qy = static_cast<int>(std::lround(q.y()));
      const cv::Rect tr(qx - h, qy - h, side, side);
      if ((tr & small) != tr) continue;
      // Only the MF's patch of the warped init frame is needed: warp straight into it.
      const cv::Mat M = (cv::Mat_<double>(2, 3) << A(0, 0), 0, A(0, 2) * f - tr.x, 0, A(1, 1), A(1, 2) * f - tr.y);
      cv::warpAffine(si, tpl, M, cv::Size(side, side), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
      double tnorm;
      if (!zeroMeanTemplate(tpl, p.min_contrast, t, tnorm)) continue;
      // Offsets -r..r around the template's own position (padded coordinates +r+h).
      addZnccVotes(t, tnorm, side, ph, inv_norm, cv::Point(tr.x + h, tr.y + h), x0, x1, y0, y1, st, acc, row);
      ++voters;
    }
    mx = -1.0;
    if (voters > 0) cv::minMaxLoc(acc, nullptr, &mx, nullptr, &loc);
    return voters;
  };
  struct Candidate { Mat3 A; double votes; cv::Point loc; int voters; };
  std::vector<Candidate> cands;
  for (const Mat3& A : centroidAffinityGrid(c, p.scale_min, p.scale_max, ns, p.foreshortening_min, nk)) {
    // Coarse pass: every stride-th offset (a 4x reduced search at stride 2).
    double mx;
    cv::Point loc;
    const int last = 2 * r - (2 * r) % stride;
    const int voters = vote(A, 0, last, 0, last, stride, coarse_ph, mx, loc);
    if (voters > 0) cands.push_back({A, mx, loc, voters});
  }
  if (cands.empty()) return out;
  // Fine pass: the best candidates of the coarse pass at every offset around their coarse peak.
  std::sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) { return a.votes > b.votes; });
  const size_t keep = stride == 1 ? 1 : std::min(cands.size(), static_cast<size_t>(std::max(1, p.fine_candidates)));
  double best = -1.0;
  for (size_t ci = 0; ci < keep; ++ci) {
    const Candidate& cd = cands[ci];
    double mx = cd.votes;
    cv::Point loc = cd.loc;
    int voters = cd.voters;
    if (stride > 1) {
      const int x0 = std::max(0, cd.loc.x - stride), x1 = std::min(2 * r, cd.loc.x + stride);
      const int y0 = std::max(0, cd.loc.y - stride), y1 = std::min(2 * r, cd.loc.y + stride);
      voters = vote(cd.A, x0, x1, y0, y1, 1, fine_ph, mx, loc);
    }
    if (voters > 0 && mx > best) {
      best = mx;
      Mat3 T = Mat3::Identity();
      T(0, 2) = (loc.x - r) / f;
      T(1, 2) = (loc.y - r) / f;
      out.found = true;
      out.H = T * cd.A;
      out.votes = mx;
      out.voters = voters;
    }
  }
  return out;
}

}  // namespace pm
