#include "engine/tracking/object_detector.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "engine/tracking/signature_patch.h"

namespace pm {

Expected<ObjectDetector> ObjectDetector::create(const InitializationData& init,
                                                const DetectionOptions& options) {
  const int n = init.mfCount();
  if (n == 0) return makeError("object detection: the initialization data has no MFs");
  ObjectDetector d;
  d.options_ = options;
  d.required_ = options.required_mfs < 0 ? n : std::min(options.required_mfs, n);
  const cv::Mat* bgs[2] = {&init.background_left, &init.background_right};
  const std::vector<cv::Mat>* patches[2] = {&init.patches_left, &init.patches_right};
  const std::vector<cv::Rect>* rects[2] = {&init.patch_rects_left, &init.patch_rects_right};
  for (int v = 0; v < 2; ++v) {
    const char* name = viewName(static_cast<View>(v));
    if (bgs[v]->empty() || bgs[v]->type() != CV_8UC1)
      return makeError(std::string("object detection: the ") + name + " background is missing or not grey");
    if (static_cast<int>(patches[v]->size()) != n || static_cast<int>(rects[v]->size()) != n)
      return makeError(std::string("object detection: the initialization data has ") +
                       std::to_string(patches[v]->size()) + " " + name + " patches for " +
                       std::to_string(n) + " MFs");
    CameraModel& c = d.cams_[v];
    c.background = *bgs[v];
    c.patches = *patches[v];
    c.patch_rects = *rects[v];
    for (int i = 0; i < n; ++i) {
      const cv::Rect& r = c.patch_rects[i];
      if (r.area() == 0 || (r & cv::Rect(0, 0, c.background.cols, c.background.rows)) != r ||
          c.patches[i].size() != r.size())
        return makeError("object detection: " + std::string(name) + " patch of MF " +
                         std::to_string(i) + " does not match its rectangle");
      c.mf_roi = i == 0 ? r : (c.mf_roi | r);
    }
    // Per-MF thresholds from the init frame's own mask displaced by the tolerance.
    const cv::Mat& init_frame = v == 0 ? init.init_left : init.init_right;
    c.thresholds.assign(n, options.similarity_min);
    if (options.localization_tolerance_px > 0 && init_frame.size() == c.background.size()) {
      cv::Mat diff;
      cv::absdiff(init_frame, c.background, diff);
      const double t = backgroundThreshold(diff, options.patch,
                                           options.patch.max_over_mf_roi ? c.mf_roi : cv::Rect());
      const int d = static_cast<int>(std::lround(options.localization_tolerance_px));
      const cv::Rect image(0, 0, diff.cols, diff.rows);
      for (int i = 0; i < n; ++i) {
        double s_min = 1.0;
        for (const cv::Point shift : {cv::Point(d, 0), cv::Point(-d, 0), cv::Point(0, d), cv::Point(0, -d)}) {
          const cv::Rect moved = c.patch_rects[i] + shift;
          if ((moved & image) != moved) continue;
          s_min = std::min(s_min, patchSimilarity(binaryPatch(diff, moved, t), c.patches[i]));
        }
        c.thresholds[i] = std::clamp(s_min, options.similarity_min,
                                     std::max(options.similarity_min, options.max_similarity_threshold));
      }
    }
  }
  return d;
}

CameraDetection ObjectDetector::processCamera(View view, const cv::Mat& grey) const {
  const CameraModel& c = cams_[static_cast<int>(view)];
  CameraDetection out;
  out.processed = true;
  // Guided: the absolute difference is needed only where the threshold's maximum is taken
  // (whole image, as in 4.2.4, or the MF ROI) and inside the patches.
  const cv::Rect region = options_.patch.max_over_mf_roi ? c.mf_roi : cv::Rect(0, 0, grey.cols, grey.rows);
  cv::Mat diff(grey.size(), CV_8U);
  cv::Mat d = diff(region);
  cv::absdiff(grey(region), c.background(region), d);
  const double t = backgroundThreshold(diff, options_.patch, region);
  out.ratios.resize(c.patches.size());
  out.thresholds = c.thresholds;
  for (size_t i = 0; i < c.patches.size(); ++i) {
    const cv::Mat p = binaryPatch(diff, c.patch_rects[i], t);
    out.ratios[i] = patchSimilarity(p, c.patches[i]);
    if (out.ratios[i] >= c.thresholds[i]) ++out.confidence;
  }
  return out;
}

Expected<DetectionResult> ObjectDetector::process(const cv::Mat& left, const cv::Mat& right) const {
  cv::Mat grey[2];
  const cv::Mat* in[2] = {&left, &right};
  for (int v = 0; v < 2; ++v) {
    const cv::Mat& m = *in[v];
    const cv::Mat& bg = cams_[v].background;
    const char* name = viewName(static_cast<View>(v));
    if (m.empty()) return makeError(std::string("object detection: the ") + name + " frame is empty");
    if (m.size() != bg.size()) {
      std::ostringstream s;
      s << "object detection: the " << name << " frame is " << m.cols << "x" << m.rows
        << " but the panel type's background is " << bg.cols << "x" << bg.rows;
      return makeError(s.str());
    }
    if (m.type() == CV_8UC1) grey[v] = m;
    else if (m.type() == CV_8UC3) cv::cvtColor(m, grey[v], cv::COLOR_BGR2GRAY);
    else return makeError(std::string("object detection: the ") + name + " frame is not 8-bit grey or BGR");
  }
  DetectionResult r;
  const View first = options_.arrival_camera;
  const View second = first == View::Left ? View::Right : View::Left;
  CameraDetection& a = first == View::Left ? r.left : r.right;
  CameraDetection& b = first == View::Left ? r.right : r.left;
  a = processCamera(first, grey[static_cast<int>(first)]);
  if (a.confidence >= required_) {
    b = processCamera(second, grey[static_cast<int>(second)]);
    r.detected = b.confidence >= required_;
  }
  return r;
}

}  // namespace pm
