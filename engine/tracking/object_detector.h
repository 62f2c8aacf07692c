#pragma once
// Object detection by guided background subtraction (thesis 4.2.4, Fig. 4.9). Per new frame
// pair: |current - background| thresholded at T_bdiff of its maximum gives a binary image; the
// 21x21 binary patch at every stored MF position is compared with the stored signature patch;
// MF i counts when its similarity 1 - d_H,i / A_patch >= T_ratio. The arrival camera is
// processed first; only when its confidence reaches N_MF is the other camera processed, and the
// part is detected when both reach N_MF.

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/expected.h"
#include "engine/geometry/stereo_rig.h"
#include "engine/tracking/arrival_trajectory.h"
#include "engine/tracking/initialization_data.h"
#include "engine/tracking/setup_options.h"
#include "engine/tracking/zncc_peak.h"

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

// The panel's image offset from its init pose in one view (DetectionOptions::arrival_rule):
// every MF's init neighbourhood is found by ZNCC near its init position; medians over the MFs
// that match.
struct PanelOffset {
  int matched = 0;             // MFs whose best ZNCC reaches arrival_min_zncc
  Vec2 offset = Vec2::Zero();  // px, their median displacement (current = init + offset)
  double offset_px = 0.0;      // |offset|
  double similarity = 0.0;     // their median ZNCC
  bool interior = false;       // the offset lies strictly inside the searched window
  std::vector<Vec2> mf_offset;   // per MF, its own best displacement (px)
  std::vector<char> mf_matched;  // per MF: ZNCC >= its arrival level and strictly inside the window
};

// Why the part counted as detected this frame.
enum class DetectionReason { None, Localized, Arrived };

struct ArrivalDecision {
  DetectionResult signatures;   // the thesis rule with per-MF thresholds (ObjectDetector::process)
  bool measured = false;        // offsets below were measured (the signatures did not fire)
  PanelOffset offset[2];        // per view
  double offset_px = 0.0;       // the worse view's |offset|
  bool present = false;         // both views: enough MFs matched, offset inside the window
  FrameConsensus consensus;     // this frame's MF consensus (present frames only)
  ClosestApproach approach;     // predicted from the present frames so far (ArrivalTrajectory)
  DetectionReason reason = DetectionReason::None;
  bool detected() const { return reason != DetectionReason::None; }
};

// "confidence C/N; ratio/threshold per MF", for the detection_check event.
std::string describeDetection(const CameraDetection& c);

class ObjectDetector {
 public:
  // Fails when the initialization data has no MFs, no backgrounds or no patches.
  static Expected<ObjectDetector> create(const InitializationData& init,
                                         const DetectionOptions& options = {});

  // One frame pair (CV_8UC1, or CV_8UC3 converted to grey), each of the background's size.
  // Stateless between calls: every frame pair is judged on its own (Fig. 4.9 restarts at CamL).
  Expected<DetectionResult> process(const cv::Mat& left, const cv::Mat& right) const;

  // The panel's offset from its init pose in one view (grey frame of the background's size).
  PanelOffset measureOffset(View view, const cv::Mat& grey) const;

  const DetectionOptions& options() const { return options_; }
  int mfCount() const { return int(cams_[0].patches.size()); }

 private:
  friend class ArrivalDetector;
  ObjectDetector() = default;
  CameraDetection processCamera(View view, const cv::Mat& grey) const;
  Expected<cv::Mat> toGrey(View view, const cv::Mat& frame) const;

  struct CameraModel {
    cv::Mat background;
    std::vector<cv::Rect> patch_rects;  // in image pixels, clipped to the image
    std::vector<cv::Mat> patches;       // CV_8U 0/1, the rect's size
    std::vector<double> thresholds;     // per-MF similarity threshold (DetectionOptions)
    cv::Rect mf_roi;                    // union of the patch rects
    cv::Mat init_frame, init_half;      // grey init frame and its pyrDown (arrival rule)
    std::vector<cv::Rect> half_rects;   // the patch rects at half resolution (arrival rule)
    std::vector<ZnccTemplate> full_templates, half_templates;  // init_frame / init_half there
    std::vector<double> arrival_min_zncc;  // per MF, noise-scaled (arrival_reference_noise_grey)
  };
  CameraModel cams_[2];
  std::vector<Vec2> init_mfs_[2];  // the MFs' init positions per view (arrival rule)
  Points3 mf_3d_;                  // the set-up's 3D MFs (CamR, metres; rigid consensus)
  DetectionOptions options_;
  int required_ = 0;
};

// Detection over a sequence (DetectionOptions::arrival_rule): "localized" when the signatures
// (ObjectDetector::process, thesis 4.2.4) are all reached and the measured offset confirms it
// (<= localization_tolerance_px in both views); "arrived" in the frame nearest the predicted
// closest approach (ArrivalTrajectory over the present frames' per-MF offsets): the first frame
// whose time is within half a frame period of the predicted minimum, or past it. Without
// arrival_rule: the signatures alone.
class ArrivalDetector {
 public:
  explicit ArrivalDetector(ObjectDetector detector)
      : detector_(std::move(detector)),
        trajectory_(detector_.init_mfs_[0], detector_.init_mfs_[1], detector_.options().trajectory) {}
  // With the station's rig, the per-frame MF consensus may be the rigid motion of the set-up's 3D
  // MFs (ArrivalTrajectoryOptions::rigid_consensus; without 3D MFs in the initialization data, the
  // affine consensus alone).
  ArrivalDetector(ObjectDetector detector, const StereoRig& rig);
  // One frame pair at capture time t (s), in time order. Errors as ObjectDetector::process
  // (state untouched).
  Expected<ArrivalDecision> process(const cv::Mat& left, const cv::Mat& right, double t);
  const ObjectDetector& detector() const { return detector_; }

 private:
  ObjectDetector detector_;
  ArrivalTrajectory trajectory_;
  double last_t_ = std::numeric_limits<double>::quiet_NaN();
  double period_ = std::numeric_limits<double>::quiet_NaN();  // shortest interval seen: the frame period
  // Smallest arrival-camera offset of the frames with the panel in the search window (px).
  double closest_present_px_ = std::numeric_limits<double>::infinity();
  // The previous frame's prediction (the one it waited on; object_detector.cpp).
  ClosestApproach previous_approach_;
  bool movedAway(const PanelOffset& arrival_view) const;
};

// "offset L (dx, dy) sim s, R ...; best b", for the detection_check event.
std::string describeArrival(const ArrivalDecision& d);

}  // namespace pm
