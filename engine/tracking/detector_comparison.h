#pragma once
// The detector comparison of thesis 4.3.2: the success percentage
//   P_s = 100 / N_frames * sum_i (n_detected_i / n_detectable_i)
// where n_detected_i counts the detectable MFs of frame i that have a keypoint of the detector
// within their 5x5 neighbourhood, and each detector runs on the MFs' ROI (bounding box + r).
// Detectors: Harris & Stephens (threshold 0.01 of the ROI's max response), Harris with Noble's
// measure det/trace (0.01), Shi-Tomasi (0.02, 4.2.1), FAST (OpenCV, non-max suppression), SIFT.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/geometry/types.h"

namespace pm {

enum class FeatureDetector { Harris, HarrisNoble, ShiTomasi, Fast, Sift };
const char* featureDetectorName(FeatureDetector d);
inline constexpr FeatureDetector kAllFeatureDetectors[] = {
    FeatureDetector::Harris, FeatureDetector::HarrisNoble, FeatureDetector::ShiTomasi,
    FeatureDetector::Fast, FeatureDetector::Sift};

struct DetectorComparisonOptions {
  double harris_threshold = 0.01;   // T_Harris_Stephens, relative to the max response (4.3.2)
  double harris_k = 0.04;           // Harris' k (OpenCV's customary value)
  double noble_threshold = 0.01;    // T_Noble, relative to the max of det/trace (4.3.2)
  double shi_tomasi_quality = 0.02; // T_Shi_Tomasi (4.2.1, 4.3.2)
  double min_distance_px = 9.0;     // between corners, as in the refinement (4.2.1); Harris-type only
  int block_size = 3;               // structure tensor window
  int fast_threshold = 10;          // FAST intensity threshold (OpenCV default)
  double neighbourhood_px = 5.0;    // the 5x5 patch around each MF (4.3.2)
  int roi_reserve_px = 20;          // ROI = MFs' box grown by r (4.2.1)
};

struct ComparisonFrame {
  cv::Mat image;                    // CV_8UC1 (the thesis uses CamL's frames)
  std::vector<Vec2> mfs;            // where the MFs are in this frame (truth or tracking result)
  std::vector<bool> detectable;     // not occluded
};

struct DetectorScore {
  FeatureDetector detector;
  double success_percentage = 0.0;  // P_s in %
  int frames = 0;                   // frames with at least one detectable MF
  long detected = 0, detectable = 0;
  double mean_keypoints = 0.0;      // keypoints per ROI (a detector that fires everywhere wins
                                    // P_s cheaply; this shows it)
};

// Keypoints of one detector on a grey image (ROI coordinates).
std::vector<cv::Point2f> detectKeypoints(FeatureDetector d, const cv::Mat& grey,
                                         const DetectorComparisonOptions& options);

std::vector<DetectorScore> compareDetectors(const std::vector<ComparisonFrame>& frames,
                                            const DetectorComparisonOptions& options = {});

}  // namespace pm
