#include "engine/tracking/stereo_corner_refinement.h"

#include <algorithm>
#include <limits>
#include <sstream>

#include <opencv2/video/tracking.hpp>

#include "engine/tracking/corner_edge_refinement.h"

namespace pm {

StereoCornerResult refineStereoCorners(const cv::Mat& left, const cv::Mat& right, std::vector<Vec2>& pl,
                                       std::vector<Vec2>& pr, const std::vector<bool>& use,
                                       const StereoCornerOptions& o, std::vector<SupervisionEvent>* events) {
  const size_t n = std::min({pl.size(), pr.size(), use.size()});
  StereoCornerResult out;
  out.applied.assign(n, false);
  out.edge_shift_left.assign(n, 0.0);
  out.edge_shift_right.assign(n, 0.0);
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  out.registered_right.assign(n, Vec2(kNaN, kNaN));
  out.disagreement_px.assign(n, kNaN);
  if (!o.enabled || n == 0 || left.type() != CV_8UC1 || right.type() != CV_8UC1) return out;
  CornerEdgeOptions edges = o.edges;
  edges.enabled = true;
  std::vector<Vec2> el(n), er(n);
  std::vector<cv::Point2f> from, to;
  std::vector<size_t> idx;
  for (size_t i = 0; i < n; ++i) {
    if (!use[i] || !pl[i].allFinite() || !pr[i].allFinite()) continue;
    el[i] = refineCornerByEdges(left, pl[i], edges).point;
    er[i] = refineCornerByEdges(right, pr[i], edges).point;
    out.edge_shift_left[i] = (el[i] - pl[i]).norm();
    out.edge_shift_right[i] = (er[i] - pr[i]).norm();
    from.emplace_back(static_cast<float>(el[i].x()), static_cast<float>(el[i].y()));
    to.emplace_back(static_cast<float>(er[i].x()), static_cast<float>(er[i].y()));
    idx.push_back(i);
  }
  if (idx.empty()) return out;
  std::vector<uchar> status;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(left, right, from, to, status, err, cv::Size(o.lk_window_px, o.lk_window_px), 0,
                           cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, o.lk_max_iterations,
                                            o.lk_epsilon),
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  for (size_t k = 0; k < idx.size(); ++k) {
    const size_t i = idx[k];
    const Vec2 per_view = er[i] - el[i];
    const Vec2 d(to[k].x - from[k].x, to[k].y - from[k].y);
    if (status[k] && d.allFinite()) {
      out.registered_right[i] = el[i] + d;
      out.disagreement_px[i] = (d - per_view).norm();
    }
    if (!status[k] || !d.allFinite() || (d - per_view).norm() > o.max_disagreement_px) {
      if (events) {
        std::ostringstream s;
        if (!status[k] || !d.allFinite()) s << "stereo registration failed: per-view corners kept";
        else s << "stereo registration disagrees with the per-view disparity by " << (d - per_view).norm()
               << " px (limit " << o.max_disagreement_px << "): per-view corners kept";
        events->push_back({"stereo_corner_kept", View::Right, static_cast<int>(i), s.str()});
      }
      continue;
    }
    // Both views' estimates of the CamL position (CamR's carried back by d), averaged; the
    // disparity given to them mixes the registration's with cornerSubPix's (the incoming points).
    const Vec2 m = 0.5 * (el[i] + er[i] - d);
    const double w = std::clamp(o.corner_disparity_weight, 0.0, 1.0);
    const Vec2 dm = w * (pr[i] - pl[i]) + (1.0 - w) * d;
    pl[i] = m - 0.5 * (dm - d);
    pr[i] = pl[i] + dm;
    out.applied[i] = true;
  }
  return out;
}

}  // namespace pm
