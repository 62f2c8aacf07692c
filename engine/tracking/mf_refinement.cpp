#include "engine/tracking/mf_refinement.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace pm {

cv::Rect mfRoi(const std::vector<Vec2>& points, int reserve, cv::Size image) {
  if (points.empty()) return {};
  double min_x = std::numeric_limits<double>::max(), min_y = min_x;
  double max_x = std::numeric_limits<double>::lowest(), max_y = max_x;
  for (const auto& p : points) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) continue;
    min_x = std::min(min_x, p.x()); max_x = std::max(max_x, p.x());
    min_y = std::min(min_y, p.y()); max_y = std::max(max_y, p.y());
  }
  if (min_x > max_x) return {};
  const int x0 = static_cast<int>(std::floor(min_x)) - reserve;
  const int y0 = static_cast<int>(std::floor(min_y)) - reserve;
  const int x1 = static_cast<int>(std::ceil(max_x)) + reserve + 1;
  const int y1 = static_cast<int>(std::ceil(max_y)) + reserve + 1;
  return cv::Rect(cv::Point(x0, y0), cv::Point(x1, y1)) & cv::Rect(0, 0, image.width, image.height);
}

namespace {

// `noise`: the ROI's noise sigma (estimateNoiseSigma), used by the corner model's acceptance.
RefinedMfs refineCornerMfs(const cv::Mat& grey, const std::vector<Vec2>& approx,
                           const MfRefinementOptions& o, double noise, const std::vector<bool>* model_mfs) {
  RefinedMfs out{approx, std::vector<bool>(approx.size(), false),
                 std::vector<CornerEdgeStatus>(approx.size(), CornerEdgeStatus::Disabled), approx,
                 std::vector<CornerModelStatus>(approx.size(), CornerModelStatus::Disabled), approx,
                 std::vector<double>(approx.size(), std::numeric_limits<double>::quiet_NaN()), {}};
  const cv::Rect roi = mfRoi(approx, o.roi_reserve_px, grey.size());
  // cornerSubPix needs its window (plus one pixel) inside the image it works on.
  if (roi.width < 2 * o.subpix_half_window + 3 || roi.height < 2 * o.subpix_half_window + 3)
    return out;
  const cv::Mat sub = grey(roi);
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(sub, corners, o.max_corners, o.quality_level, o.min_distance_px,
                          cv::noArray(), o.block_size, false);
  const double half = o.window_px / 2.0;  // 9x9 window: |dx|, |dy| <= 4.5
  // Only corners that can end in an MF's window are refined: cornerSubPix reverts any move of more
  // than its half window per axis, so a corner starting farther than half + subpix_half_window
  // from every MF can never be picked (same result, ~5 ms less at re-initialization).
  const double reach = half + o.subpix_half_window + 0.5;
  std::vector<cv::Point2f> near;
  for (const auto& c : corners)
    for (const auto& a : approx)
      if (std::abs(c.x + roi.x - a.x()) <= reach && std::abs(c.y + roi.y - a.y()) <= reach) {
        near.push_back(c);
        break;
      }
  corners.swap(near);
  if (corners.empty() && !o.corner_model.enabled) return out;
  // The corners' Shi-Tomasi responses at their detected (integer) positions, as
  // goodFeaturesToTrack ranked them; only needed when some window can hold two corners.
  std::vector<float> response(corners.size(), 0.0f);
  if (o.min_window_response_ratio > 0.0 && corners.size() > 1) {
    cv::Mat eig;
    cv::cornerMinEigenVal(sub, eig, o.block_size);
    for (size_t k = 0; k < corners.size(); ++k)
      response[k] = eig.at<float>(cvRound(corners[k].y), cvRound(corners[k].x));
  }
  if (!corners.empty())
    cv::cornerSubPix(sub, corners, cv::Size(o.subpix_half_window, o.subpix_half_window),
                   cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                    o.subpix_max_iterations, o.subpix_epsilon));
  const auto inWindow = [&](const cv::Point2f& c, const Vec2& a) {
    return std::abs(c.x + roi.x - a.x()) <= half && std::abs(c.y + roi.y - a.y()) <= half;
  };
  for (size_t i = 0; i < approx.size(); ++i) {
    float strongest = 0.0f;
    for (size_t k = 0; k < corners.size(); ++k)
      if (inWindow(corners[k], approx[i])) strongest = std::max(strongest, response[k]);
    const double min_response = o.min_window_response_ratio * strongest;
    double best = std::numeric_limits<double>::max();
    for (size_t k = 0; k < corners.size(); ++k) {
      const cv::Point2f& c = corners[k];
      if (!inWindow(c, approx[i]) || response[k] < min_response) continue;
      const double dx = c.x + roi.x - approx[i].x(), dy = c.y + roi.y - approx[i].y();
      const double d2 = dx * dx + dy * dy;
      if (d2 < best) {
        best = d2;
        out.points[i] = Vec2(c.x + roi.x, c.y + roi.y);
        out.refined[i] = true;
      }
    }
    // The model starts from the cornerSubPix point, or from the approximate position when blur
    // moved every Shi-Tomasi corner out of the window (then an accepted fit refines the MF).
    out.corner_points[i] = out.points[i];
    const bool model = o.corner_model.enabled && (!model_mfs || (i < model_mfs->size() && (*model_mfs)[i]));
    if (model && std::isfinite(approx[i].x()) && std::isfinite(approx[i].y())) {
      CornerModelFit m = fitCornerModel(grey, out.points[i], approx[i], half, noise, o.corner_model);
      // Under strong blur cornerSubPix can slide along an acute wedge's bisector farther than the
      // model may move from its start (max_shift_px) or onto a point whose ring is no wedge (door,
      // blur.sigma 2, seed 3: MF 3 of CamL 8.1 px off from a click 2.6 px off, model "too far").
      // The MF's window is defined around the approximate position (click or prediction), so a
      // fit that did not settle from the cornerSubPix point is tried once from there; it must pass
      // the same acceptance tests (a sharp corner stays Sharp and keeps cornerSubPix).
      if ((m.status == CornerModelStatus::TooFar || m.status == CornerModelStatus::NoWedge ||
           m.status == CornerModelStatus::NotConverged) &&
          (out.points[i] - approx[i]).norm() > o.corner_model.retry_from_window_centre_px) {
        const CornerModelFit c = fitCornerModel(grey, approx[i], approx[i], half, noise, o.corner_model);
        if (c.status == CornerModelStatus::Refined) m = c;
      }
      out.points[i] = m.point;
      out.model_status[i] = m.status;
      if (m.status == CornerModelStatus::Refined || m.status == CornerModelStatus::Sharp ||
          m.status == CornerModelStatus::TooFar)
        out.model_sigma_px[i] = m.sigma_px;
      if (m.status == CornerModelStatus::Refined) out.refined[i] = true;  // (may have had no corner)
    }
    out.subpix_points[i] = out.points[i];
    if (out.refined[i] && o.edge_intersection.enabled) {
      const CornerEdgeResult e = refineCornerByEdges(grey, out.points[i], o.edge_intersection);
      out.points[i] = e.point;
      out.edge_status[i] = e.status;
    }
  }
  return out;
}

}  // namespace

RefinedMfs refineMfs(const cv::Mat& grey, const std::vector<Vec2>& approx, const MfRefinementOptions& o,
                     const std::vector<bool>* model_mfs) {
  // The image noise for the corner model's and the hole fit's acceptance tests, once per ROI
  // (mostly smooth panel).
  const bool fits = o.corner_model.enabled || o.hole_centre.enabled;
  const double noise =
      fits && !approx.empty() ? estimateNoiseSigma(grey(mfRoi(approx, o.roi_reserve_px, grey.size()))) : 0.0;
  RefinedMfs out = refineCornerMfs(grey, approx, o, noise, model_mfs);
  out.hole.assign(approx.size(), HoleCentreResult{});
  if (!o.hole_centre.enabled || approx.empty() || grey.type() != CV_8UC1) return out;
  for (size_t i = 0; i < approx.size(); ++i) {
    out.hole[i] = refineHoleCentre(grey, approx[i], o.window_px / 2.0, noise, o.hole_centre);
    if (out.hole[i].status != HoleCentreStatus::Refined) continue;
    out.points[i] = out.subpix_points[i] = out.hole[i].centre;
    out.refined[i] = true;
    out.edge_status[i] = CornerEdgeStatus::Disabled;
  }
  return out;
}

void shareEdgeCorrection(RefinedMfs& left, RefinedMfs& right) {
  const size_t n = std::min(left.points.size(), right.points.size());
  for (size_t i = 0; i < n; ++i) {
    const bool l = i < left.edge_status.size() && left.edge_status[i] == CornerEdgeStatus::Refined;
    const bool r = i < right.edge_status.size() && right.edge_status[i] == CornerEdgeStatus::Refined;
    if (!l && !r) continue;
    Vec2 shift = Vec2::Zero();
    if (l) shift += left.points[i] - left.subpix_points[i];
    if (r) shift += right.points[i] - right.subpix_points[i];
    shift /= (l && r) ? 2.0 : 1.0;
    left.points[i] = left.subpix_points[i] + shift;
    right.points[i] = right.subpix_points[i] + shift;
  }
}

void keepCornerModelInBothViews(std::vector<Vec2>& lp, std::vector<CornerModelStatus>& ls,
                                const std::vector<Vec2>& lc, const std::vector<bool>& lf, std::vector<Vec2>& rp,
                                std::vector<CornerModelStatus>& rs, const std::vector<Vec2>& rc,
                                const std::vector<bool>& rf, double max_common_bias_px) {
  const size_t n = std::min({lp.size(), ls.size(), lc.size(), lf.size(), rp.size(), rs.size(), rc.size(), rf.size()});
  for (size_t i = 0; i < n; ++i) {
    // A transferred corner is the other view's model corner (pairCornerModels): alike already.
    const auto accepted = [](CornerModelStatus s) {
      return s == CornerModelStatus::Refined || s == CornerModelStatus::Transferred;
    };
    const bool l = accepted(ls[i]), r = accepted(rs[i]);
    if (l == r) continue;
    if (l && rf[i] && (lc[i] - lp[i]).norm() <= max_common_bias_px) { lp[i] = lc[i]; ls[i] = CornerModelStatus::Unpaired; }
    else if (r && lf[i] && (rc[i] - rp[i]).norm() <= max_common_bias_px) { rp[i] = rc[i]; rs[i] = CornerModelStatus::Unpaired; }
  }
}

void keepCornerModelInBothViews(RefinedMfs& left, RefinedMfs& right, double max_common_bias_px) {
  keepCornerModelInBothViews(left.points, left.model_status, left.corner_points, left.refined, right.points,
                             right.model_status, right.corner_points, right.refined, max_common_bias_px);
}

}  // namespace pm
