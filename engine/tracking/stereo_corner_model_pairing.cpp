#include "engine/tracking/stereo_corner_model_pairing.h"

#include <algorithm>

#include <opencv2/video/tracking.hpp>

namespace pm {
namespace {

// LK registration of `from_img` at `a` into `to_img`, started at `start`; false when it failed.
bool registerPoint(const cv::Mat& from_img, const cv::Mat& to_img, const Vec2& a, const Vec2& start, int window,
                   int levels, Vec2& out) {
  std::vector<cv::Point2f> from{cv::Point2f(static_cast<float>(a.x()), static_cast<float>(a.y()))};
  std::vector<cv::Point2f> to{cv::Point2f(static_cast<float>(start.x()), static_cast<float>(start.y()))};
  std::vector<uchar> status;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(from_img, to_img, from, to, status, err, cv::Size(window, window), levels,
                           cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 0.001),
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  out = Vec2(to[0].x, to[0].y);
  return !status.empty() && status[0] && out.allFinite();
}

bool fitFailed(CornerModelStatus s) {
  return s == CornerModelStatus::NoWedge || s == CornerModelStatus::NotConverged ||
         s == CornerModelStatus::BadResidual || s == CornerModelStatus::TooFar || s == CornerModelStatus::Sharp;
}

}  // namespace

CornerModelPairing pairCornerModels(const cv::Mat& left, std::vector<Vec2>& lp, std::vector<CornerModelStatus>& ls,
                                    const std::vector<Vec2>& lm, const cv::Mat& right, std::vector<Vec2>& rp,
                                    std::vector<CornerModelStatus>& rs, const std::vector<Vec2>& rm,
                                    const CornerModelOptions& o, int lk_window_px) {
  const size_t n = std::min({lp.size(), ls.size(), lm.size(), rp.size(), rs.size(), rm.size()});
  CornerModelPairing out{std::vector<bool>(n, false), std::vector<bool>(n, false)};
  if (!o.enabled || o.pair_max_move_px <= 0 || left.type() != CV_8UC1 || right.type() != CV_8UC1) return out;
  for (size_t i = 0; i < n; ++i) {
    const bool l = ls[i] == CornerModelStatus::Refined, r = rs[i] == CornerModelStatus::Refined;
    if (!lp[i].allFinite() || !rp[i].allFinite()) continue;
    if (l && r) {
      Vec2 b;
      if (!registerPoint(left, right, lp[i], rp[i], lk_window_px, 0, b) || (b - rp[i]).norm() > o.pair_max_move_px)
        continue;
      const Vec2 d = b - lp[i];
      const Vec2 m = 0.5 * (lp[i] + rp[i] - d);
      lp[i] = m;
      rp[i] = m + d;
      out.registered[i] = true;
      continue;
    }
    if (l == r || !fitFailed(l ? rs[i] : ls[i])) continue;
    const Vec2 a = l ? lp[i] : rp[i];
    const Vec2 start = (l ? rm[i] : lm[i]) + (a - (l ? lm[i] : rm[i]));
    Vec2 b;
    if (!start.allFinite() || !registerPoint(l ? left : right, l ? right : left, a, start, lk_window_px, 2, b) ||
        (b - start).norm() > o.pair_max_move_px)
      continue;
    (l ? rp[i] : lp[i]) = b;
    (l ? rs[i] : ls[i]) = CornerModelStatus::Transferred;
    out.transferred[i] = true;
  }
  return out;
}

}  // namespace pm
