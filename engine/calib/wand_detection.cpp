#include "engine/calib/wand_detection.h"

#include <algorithm>

#include <opencv2/imgproc.hpp>

namespace pm::calib {

Expected<WandBlobs> detectWandBlobs(const cv::Mat& grey_in, const std::string& source,
                                    const WandDetectionOptions& o) {
  if (grey_in.empty()) return makeError(source + ": empty image");
  cv::Mat grey = grey_in;
  if (grey.channels() == 3) cv::cvtColor(grey_in, grey, cv::COLOR_BGR2GRAY);
  cv::Mat bin, labels, stats, centroids;
  cv::threshold(grey, bin, o.threshold, 255, cv::THRESH_BINARY);
  const int n = cv::connectedComponentsWithStats(bin, labels, stats, centroids, 8, CV_32S);
  struct Blob { Vec2 c; double area; };
  std::vector<Blob> blobs;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < o.min_area_px || area > o.max_area_px) continue;
    // Intensity-weighted centroid over the blob's bounding box (+1 px so the skirt counts),
    // with the threshold subtracted so the dark surround weighs nothing.
    const int x0 = std::max(0, stats.at<int>(i, cv::CC_STAT_LEFT) - 1);
    const int y0 = std::max(0, stats.at<int>(i, cv::CC_STAT_TOP) - 1);
    const int x1 = std::min(grey.cols - 1, stats.at<int>(i, cv::CC_STAT_LEFT) + stats.at<int>(i, cv::CC_STAT_WIDTH));
    const int y1 = std::min(grey.rows - 1, stats.at<int>(i, cv::CC_STAT_TOP) + stats.at<int>(i, cv::CC_STAT_HEIGHT));
    double sw = 0, sx = 0, sy = 0;
    const double base = o.threshold * 0.5;
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double w = std::max(0.0, double(grey.at<uchar>(y, x)) - base);
        sw += w; sx += w * x; sy += w * y;
      }
    if (sw <= 0) continue;
    blobs.push_back({Vec2(sx / sw, sy / sw), double(area)});
  }
  if (blobs.size() != 2)
    return makeError(source + ": " + std::to_string(blobs.size()) +
                     " LED blob(s) found, the wand needs exactly 2" +
                     (blobs.size() == 1 ? " (one LED hidden?)" : ""));
  if (blobs[0].area < blobs[1].area) std::swap(blobs[0], blobs[1]);
  return WandBlobs{blobs[0].c, blobs[1].c, blobs[0].area, blobs[1].area};
}

}  // namespace pm::calib
