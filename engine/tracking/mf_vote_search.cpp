#include "engine/tracking/mf_vote_search.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace pm {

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
  // constant border correlates with nothing textured).
  cv::Mat padded;
  cv::copyMakeBorder(sc, padded, r + h, r + h, r + h, r + h, cv::BORDER_REPLICATE);
  Vec2 c = Vec2::Zero();
  for (const auto& m : mfs) c += m;
  c /= static_cast<double>(mfs.size());
  const int ns = std::max(1, p.scale_steps), nk = std::max(1, p.foreshortening_steps);
  double best = -1.0;
  for (int is = 0; is < ns; ++is) {
    const double s = ns == 1 ? 1.0 : p.scale_min + (p.scale_max - p.scale_min) * is / (ns - 1);
    for (int ik = 0; ik < nk; ++ik) {
      const double k = nk == 1 ? 1.0 : p.foreshortening_min + (1.0 - p.foreshortening_min) * ik / (nk - 1);
      // Full-resolution affinity about the centroid: x' = diag(s k, s) (x - c) + c.
      Mat3 A = Mat3::Identity();
      A(0, 0) = s * k; A(1, 1) = s;
      A(0, 2) = c.x() - s * k * c.x(); A(1, 2) = c.y() - s * c.y();
      cv::Mat M = (cv::Mat_<double>(2, 3) << A(0, 0), 0, A(0, 2) * f, 0, A(1, 1), A(1, 2) * f);
      cv::Mat warped;
      cv::warpAffine(si, warped, M, si.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
      cv::Mat acc = cv::Mat::zeros(2 * r + 1, 2 * r + 1, CV_32F);
      int voters = 0;
      for (const auto& m : mfs) {
        const Vec2 q = (A * m.homogeneous()).hnormalized() * f;
        const int qx = static_cast<int>(std::lround(q.x())), qy = static_cast<int>(std::lround(q.y()));
        const cv::Rect tr(qx - h, qy - h, side, side);
        if ((tr & cv::Rect(0, 0, warped.cols, warped.rows)) != tr) continue;
        const cv::Mat tpl = warped(tr);
        cv::Scalar mean, sd;
        cv::meanStdDev(tpl, mean, sd);
        if (sd[0] < p.min_contrast) continue;
        // Offsets -r..r around the template's own position (padded coordinates +r+h).
        const cv::Rect area(tr.x + h, tr.y + h, side + 2 * r, side + 2 * r);
        cv::Mat score;
        cv::matchTemplate(padded(area), tpl, score, cv::TM_CCOEFF_NORMED);
        cv::max(score, 0.0, score);
        acc += score;
        ++voters;
      }
      if (voters == 0) continue;
      double mx;
      cv::Point loc;
      cv::minMaxLoc(acc, nullptr, &mx, nullptr, &loc);
      if (mx > best) {
        best = mx;
        Mat3 T = Mat3::Identity();
        T(0, 2) = (loc.x - r) / f;
        T(1, 2) = (loc.y - r) / f;
        out.found = true;
        out.H = T * A;
        out.votes = mx;
        out.voters = voters;
      }
    }
  }
  return out;
}

}  // namespace pm
