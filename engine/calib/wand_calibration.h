#pragma once
// Stereo extrinsics from an LED wand (thesis 3.4, after Chen et al. and Ihrke et al.): two
// LEDs a known distance apart are waved in front of the synchronized, intrinsically
// calibrated cameras. The relative pose comes from the essential matrix of the LED
// centroids (RANSAC + cv::recoverPose), the scale from the LED distance, and a bundle
// adjustment then minimizes the reprojection error over the pose and every wand position
// with the LED distance as a hard constraint (each wand = centre + unit direction).

#include <string>
#include <vector>

#include "engine/calib/view_rejection.h"
#include "engine/calib/wand_detection.h"
#include "engine/geometry/stereo_rig.h"

namespace pm::calib {

struct WandFrame {
  std::string left_source, right_source;
  WandBlobs left, right;
};

struct WandCalibrationOptions {
  // Distance between the two LEDs, which fixes the rig's scale (thesis 3.4): `calibrate wand
  // --led-distance`, or the session's own value with --dataset.
  double led_distance_m = 0.5;
  // Essential-matrix RANSAC threshold. Blob centroids are good to a few tenths of a pixel;
  // 1 px keeps them and drops mislabelled or reflected blobs.
  double ransac_threshold_px = 1.0;
  double ransac_confidence = 0.999;  // of cv::findEssentialMat's RANSAC (OpenCV's default)
  int min_frames = 10;        // 5 points fix E; 10 frames = 20 points, 4x that
  int max_refine_iterations = 50;  // bundle adjustment (LM) bound; it stops once no step gains
  WandDetectionOptions detection;  // the two LED blobs per image (wand_detection.h)
};

struct WandFrameError {
  std::string source;
  double rms_px = 0.0;  // reprojection RMS of the two LEDs in both images after refinement
};

struct WandCalibrationResult {
  StereoRig rig;                      // the given intrinsics + the estimated CamR -> CamL
  int frames_given = 0;
  int frames_used = 0;
  std::vector<RejectedView> skipped;  // frames not used, with the reason (LED hidden, outlier)
  double baseline_m = 0.0;
  double initial_baseline_m = 0.0;    // before the bundle adjustment
  double rms_left_px = 0.0, rms_right_px = 0.0;  // reprojection RMS after refinement
  double initial_rms_px = 0.0;        // both images, before refinement
  double led_distance_rms_m = 0.0;    // RMS of (triangulated LED distance - led_distance_m)
  std::vector<WandFrameError> frames;
};

Expected<WandCalibrationResult> calibrateWand(const std::vector<WandFrame>& frames,
                                              const PinholeCamera& left,
                                              const PinholeCamera& right,
                                              const WandCalibrationOptions& options);

// Detects the wand in every pair of files: frames where either image does not show exactly
// two LEDs are skipped and reported (file named), unreadable files are errors.
struct DetectedWandFrames {
  std::vector<WandFrame> frames;
  std::vector<RejectedView> skipped;
};
Expected<DetectedWandFrames> detectWandFrames(const std::vector<std::string>& left_files,
                                              const std::vector<std::string>& right_files,
                                              const WandDetectionOptions& options = {});

}  // namespace pm::calib
