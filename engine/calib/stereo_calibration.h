#pragma once
// Stereo extrinsics from checkerboard pairs (thesis 3.4). Each camera is first calibrated on
// its own (intrinsics_calibration.h), then cv::stereoCalibrate estimates CamR -> CamL with
// the intrinsics refined jointly (default) or held fixed. CamR is passed as OpenCV's
// "camera 1", so its (R, T) is directly StereoRig::right_to_left (X_L = R X_R + T).

#include <string>
#include <vector>

#include "engine/calib/intrinsics_calibration.h"
#include "engine/geometry/stereo_rig.h"

namespace pm::calib {

struct StereoCalibrationOptions {
  IntrinsicsOptions intrinsics;     // per-camera stage (and its outlier-view rule)
  bool refine_intrinsics = true;    // false: cv::CALIB_FIX_INTRINSIC in the joint stage
  ViewRejectionOptions rejection;   // the same robust rule on the per-pair stereo RMS
  int min_pairs = 5;                // as IntrinsicsOptions::min_views
  // cv::stereoCalibrate termination (not in the thesis, not tuned): this many Levenberg-Marquardt
  // iterations or a relative change below epsilon (OpenCV's default 30, 1e-6; its stereo_calib
  // sample, which the real-data test compares with, 100, 1e-5).
  int max_iterations = 300;
  double epsilon = 1e-12;           // relative change that ends the iterations
};

struct StereoViewError {
  std::string left, right;
  double rms_left_px = 0.0;
  double rms_right_px = 0.0;
  double epipolar_px = 0.0;  // sample-style (sample_epipolar_error.h)
};

struct StereoCalibrationResult {
  StereoRig rig;
  int pairs_given = 0;
  int pairs_used = 0;
  double rms_left_px = 0.0;     // RMS reprojection error of CamL over the pairs used
  double rms_right_px = 0.0;
  double rms_stereo_px = 0.0;   // cv::stereoCalibrate's return: RMS over both cameras
  double epipolar_mean_px = 0.0;  // sample-style, over the pairs used
  std::vector<StereoViewError> views;  // pairs used, in order
  std::vector<RejectedView> rejected;  // pairs not used, with the reason ("left.png + right.png")
  IntrinsicsResult left_mono, right_mono;  // the per-camera stage
};

// left[i] and right[i] are one synchronized pair (same board pose).
Expected<StereoCalibrationResult> calibrateStereo(const std::vector<BoardDetection>& left,
                                                  const std::vector<BoardDetection>& right,
                                                  const BoardSpec& board,
                                                  const StereoCalibrationOptions& options = {});

struct DetectedPairs {
  std::vector<BoardDetection> left, right;
  std::vector<RejectedView> rejected;  // pairs where a board was not found (file named)
};

// Detects the board in every pair of files; a pair is rejected (reported) when either image
// has no board. Unreadable files and unequal list lengths are errors.
Expected<DetectedPairs> detectPairs(const std::vector<std::string>& left_files,
                                    const std::vector<std::string>& right_files,
                                    const BoardSpec& board,
                                    const CornerDetectionOptions& options = {});

}  // namespace pm::calib
