#include "engine/tracking/detector_comparison.h"

#include <algorithm>
#include <cmath>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/tracking/mf_refinement.h"

namespace pm {
namespace {

// Local maxima (3x3) of `response` >= rel * max, strongest first, at least min_dist apart.
std::vector<cv::Point2f> pickMaxima(const cv::Mat& response, double rel, double min_dist) {
  double max_v = 0.0;
  cv::minMaxLoc(response, nullptr, &max_v);
  std::vector<cv::Point2f> out;
  if (max_v <= 0.0) return out;
  cv::Mat dil;
  cv::dilate(response, dil, cv::Mat());
  std::vector<std::pair<float, cv::Point>> cand;
  const float t = static_cast<float>(rel * max_v);
  for (int y = 0; y < response.rows; ++y)
    for (int x = 0; x < response.cols; ++x) {
      const float v = response.at<float>(y, x);
      if (v >= t && v == dil.at<float>(y, x)) cand.push_back({v, {x, y}});
    }
  std::sort(cand.begin(), cand.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (const auto& [v, p] : cand) {
    bool far = true;
    for (const auto& q : out)
      if (std::hypot(q.x - p.x, q.y - p.y) < min_dist) { far = false; break; }
    if (far) out.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
  }
  return out;
}

// Noble's measure det(M) / trace(M) of the structure tensor.
cv::Mat nobleResponse(const cv::Mat& grey, int block) {
  cv::Mat f, ix, iy;
  grey.convertTo(f, CV_32F, 1.0 / 255.0);
  cv::Sobel(f, ix, CV_32F, 1, 0, 3);
  cv::Sobel(f, iy, CV_32F, 0, 1, 3);
  cv::Mat a = ix.mul(ix), b = ix.mul(iy), c = iy.mul(iy);
  cv::boxFilter(a, a, -1, cv::Size(block, block), cv::Point(-1, -1), false);
  cv::boxFilter(b, b, -1, cv::Size(block, block), cv::Point(-1, -1), false);
  cv::boxFilter(c, c, -1, cv::Size(block, block), cv::Point(-1, -1), false);
  cv::Mat det = a.mul(c) - b.mul(b), tr = a + c + 1e-12f;
  cv::Mat r;
  cv::divide(det, tr, r);
  return r;
}

}  // namespace

const char* featureDetectorName(FeatureDetector d) {
  switch (d) {
    case FeatureDetector::Harris: return "harris";
    case FeatureDetector::HarrisNoble: return "harris_noble";
    case FeatureDetector::ShiTomasi: return "shi_tomasi";
    case FeatureDetector::Fast: return "fast";
    case FeatureDetector::Sift: return "sift";
  }
  return "?";
}

std::vector<cv::Point2f> detectKeypoints(FeatureDetector d, const cv::Mat& grey,
                                         const DetectorComparisonOptions& o) {
  std::vector<cv::Point2f> pts;
  switch (d) {
    case FeatureDetector::Harris: {
      cv::Mat r;
      cv::cornerHarris(grey, r, o.block_size, 3, o.harris_k);
      return pickMaxima(r, o.harris_threshold, o.min_distance_px);
    }
    case FeatureDetector::HarrisNoble:
      return pickMaxima(nobleResponse(grey, o.block_size), o.noble_threshold, o.min_distance_px);
    case FeatureDetector::ShiTomasi:
      cv::goodFeaturesToTrack(grey, pts, 0, o.shi_tomasi_quality, o.min_distance_px, cv::noArray(),
                              o.block_size, false);
      return pts;
    case FeatureDetector::Fast: {
      std::vector<cv::KeyPoint> kp;
      cv::FAST(grey, kp, o.fast_threshold, true);
      for (const auto& k : kp) pts.push_back(k.pt);
      return pts;
    }
    case FeatureDetector::Sift: {
      std::vector<cv::KeyPoint> kp;
      cv::SIFT::create()->detect(grey, kp);
      for (const auto& k : kp) pts.push_back(k.pt);
      return pts;
    }
  }
  return pts;
}

std::vector<DetectorScore> compareDetectors(const std::vector<ComparisonFrame>& frames,
                                            const DetectorComparisonOptions& o) {
  std::vector<DetectorScore> scores;
  const double half = o.neighbourhood_px / 2.0;
  for (FeatureDetector d : kAllFeatureDetectors) {
    DetectorScore s{d};
    double sum = 0.0;
    long keypoints = 0;
    int rois = 0;
    for (const auto& f : frames) {
      std::vector<Vec2> visible;
      for (size_t i = 0; i < f.mfs.size(); ++i)
        if (i >= f.detectable.size() || f.detectable[i]) visible.push_back(f.mfs[i]);
      if (visible.empty()) continue;
      const cv::Rect roi = mfRoi(f.mfs, o.roi_reserve_px, f.image.size());
      if (roi.width < 8 || roi.height < 8) continue;
      const auto kp = detectKeypoints(d, f.image(roi), o);
      keypoints += static_cast<long>(kp.size());
      ++rois;
      int hit = 0;
      for (const auto& m : visible) {
        for (const auto& k : kp)
          if (std::abs(k.x + roi.x - m.x()) <= half && std::abs(k.y + roi.y - m.y()) <= half) {
            ++hit;
            break;
          }
      }
      s.detected += hit;
      s.detectable += static_cast<long>(visible.size());
      sum += static_cast<double>(hit) / static_cast<double>(visible.size());
      ++s.frames;
    }
    s.success_percentage = s.frames > 0 ? 100.0 * sum / s.frames : 0.0;
    s.mean_keypoints = rois > 0 ? static_cast<double>(keypoints) / rois : 0.0;
    scores.push_back(s);
  }
  return scores;
}

}  // namespace pm
