#pragma once
// Object detection by guided background subtraction (thesis 4.2.4, Fig. 4.9). Per new frame
// pair: |current - background| thresholded at T_bdiff of its maximum gives a binary image; the
// 21x21 binary patch at every stored MF position is compared with the stored signature patch;
// MF i counts when its similarity 1 - d_H,i / A_patch >= T_ratio. The arrival camera is
// processed first; only when its confidence reaches N_MF is the other camera processed, and the
// part is detected when both reach N_MF.

#include <memory>
#include <vector>

#include "engine/core/expected.h"
#include "engine/tracking/initialization_data.h"
#include "engine/tracking/setup_options.h"

namespace pm {

struct CameraDetection {
  bool processed = false;         // false: not reached (the arrival camera was not full)
  std::vector<double> thresholds; // the per-MF threshold each ratio was compared with
  int confidence = 0;             // C_confidence: number of MFs with ratio >= T_ratio
  std::vector<double> ratios;     // similarity per MF (1 = identical patch), empty if !processed
};

struct DetectionResult {
  bool detected = false;
  CameraDetection left, right;
  const CameraDetection& camera(View v) const { return v == View::Left ? left : right; }
};

class ObjectDetector {
 public:
  // Fails when the initialization data has no MFs, no backgrounds or no patches.
  static Expected<ObjectDetector> create(const InitializationData& init,
                                         const DetectionOptions& options = {});

  // One frame pair (CV_8UC1, or CV_8UC3 converted to grey), each of the background's size.
  // Stateless between calls: every frame pair is judged on its own (Fig. 4.9 restarts at CamL).
  Expected<DetectionResult> process(const cv::Mat& left, const cv::Mat& right) const;

  const DetectionOptions& options() const { return options_; }

 private:
  ObjectDetector() = default;
  CameraDetection processCamera(View view, const cv::Mat& grey) const;

  struct CameraModel {
    cv::Mat background;
    std::vector<cv::Rect> patch_rects;  // in image pixels, clipped to the image
    std::vector<cv::Mat> patches;       // CV_8U 0/1, the rect's size
    std::vector<double> thresholds;     // per-MF similarity threshold (DetectionOptions)
    cv::Rect mf_roi;                    // union of the patch rects
  };
  CameraModel cams_[2];
  DetectionOptions options_;
  int required_ = 0;
};

}  // namespace pm
