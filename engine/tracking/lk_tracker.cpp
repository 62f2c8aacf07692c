#include "engine/tracking/lk_tracker.h"

#include <algorithm>
#include <cmath>

#include <opencv2/video/tracking.hpp>


namespace pm {

FramePyramid buildFramePyramid(const cv::Mat& grey, const TrackingLkOptions& options) {
  FramePyramid p;
  p.size = grey.size();
  cv::buildOpticalFlowPyramid(grey, p.levels, cv::Size(options.window_px, options.window_px),
                              options.pyramid_levels - 1, /*withDerivatives=*/true);
  return p;
}

LkTrack trackLk(const FramePyramid& previous, const FramePyramid& current,
                const std::vector<Vec2>& from, const std::vector<Vec2>& guess,
                const TrackingLkOptions& options) {
  const size_t n = from.size();
  LkTrack out;
  out.position = from;
  out.ok.assign(n, false);
  out.residual.assign(n, std::numeric_limits<double>::infinity());
  out.brightness.assign(n, BrightnessChange{});
  if (n == 0 || previous.empty() || current.empty()) return out;

  std::vector<cv::Point2f> p0, p1;
  std::vector<size_t> idx;
  for (size_t i = 0; i < n; ++i) {
    if (!from[i].allFinite()) continue;
    const Vec2& g = (guess.size() == n && guess[i].allFinite()) ? guess[i] : from[i];
    p0.emplace_back(float(from[i].x()), float(from[i].y()));
    p1.emplace_back(float(g.x()), float(g.y()));
    idx.push_back(i);
  }
  if (p0.empty()) return out;
  std::vector<uchar> status;
  std::vector<float> err;
  const cv::TermCriteria term(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                              options.max_iterations, options.epsilon_px);
  cv::calcOpticalFlowPyrLK(previous.levels, current.levels, p0, p1, status, err,
                           cv::Size(options.window_px, options.window_px),
                           options.pyramid_levels - 1, term, cv::OPTFLOW_USE_INITIAL_FLOW);
  const double area = double(options.window_px) * options.window_px;
  const double w = current.size.width, h = current.size.height;
  for (size_t k = 0; k < idx.size(); ++k) {
    const size_t i = idx[k];
    const Vec2 q(p1[k].x, p1[k].y);
    const double residual = double(err[k]) * area;  // OpenCV: mean |difference| per pixel
    const bool inside = q.allFinite() && q.x() >= 0 && q.y() >= 0 && q.x() <= w - 1 &&
                        q.y() <= h - 1;
    out.residual[i] = residual;
    if (status[k] && inside) {
      out.position[i] = q;
      out.ok[i] = residual <= options.residual_gate;
      if (options.brightness_change)
        out.brightness[i] = fitBrightnessChange(previous.levels[0], current.levels[0], from[i], q, options);
    }
  }
  return out;
}

std::vector<size_t> applyBrightnessChanges(LkTrack& left, LkTrack& right, const TrackingLkOptions& options) {
  std::vector<size_t> changed;
  const size_t n = std::min({left.brightness.size(), right.brightness.size(), left.position.size(),
                             right.position.size()});
  for (size_t i = 0; i < n; ++i) {
    if (!brightnessChangesAgree(left.brightness[i], right.brightness[i], options)) continue;
    for (LkTrack* t : {&left, &right}) {
      t->position[i] = t->brightness[i].position;
      t->residual[i] = t->brightness[i].residual;
      t->ok[i] = t->residual[i] <= options.residual_gate;
    }
    changed.push_back(i);
  }
  return changed;
}

}  // namespace pm
