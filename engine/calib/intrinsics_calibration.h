#pragma once
// Intrinsic calibration of one camera from checkerboard views (Zhang 2000, via OpenCV's
// calibrateCamera; thesis 3.4), with per-view residuals, outlier-view rejection (reported)
// and a coverage measure.

#include <string>
#include <vector>

#include "engine/calib/checkerboard.h"
#include "engine/calib/coverage.h"
#include "engine/calib/view_rejection.h"
#include "engine/core/expected.h"
#include "engine/geometry/camera.h"

namespace pm::calib {

enum class DistortionModel {
  Radial3Tangential,  // k1 k2 p1 p2 k3 (OpenCV's default model)
  Rational,           // k1 k2 p1 p2 k3 k4 k5 k6
};

struct IntrinsicsOptions {
  // Zhang needs >= 3 views for K alone; with 5 distortion terms fewer than 5 well-spread
  // views leave k2/k3 unconstrained, so we refuse fewer.
  int min_views = 5;
  DistortionModel model = DistortionModel::Radial3Tangential;  // `calibrate --rational`: Rational
  bool zero_skew = true;   // OpenCV always estimates zero skew
  ViewRejectionOptions rejection;  // outlier views by their RMS residual (reported, not silent)
  // cv::calibrateCamera termination (not in the thesis, not tuned): this many Levenberg-
  // Marquardt iterations or a relative change below epsilon (OpenCV's default: 30, DBL_EPSILON).
  int max_iterations = 200;
  double epsilon = 1e-12;  // relative change that ends the iterations
};

struct ViewResidual {
  std::string source;
  double rms_px = 0.0;
  bool used = true;
};

struct IntrinsicsResult {
  PinholeCamera camera;
  double rms_px = 0.0;                 // over all corners of the views used
  int views_used = 0;
  std::vector<ViewResidual> views;     // every view given, in order
  std::vector<RejectedView> rejected;  // views dropped, with the reason
  Coverage coverage;                   // of the views used
  std::vector<RigidTransform> board_poses;  // board -> camera, per view used
};

// All views must share one image size. Errors name the offending view.
Expected<IntrinsicsResult> calibrateIntrinsics(const std::vector<BoardDetection>& views,
                                               const BoardSpec& board,
                                               const IntrinsicsOptions& options = {});

// RMS distance between the detected corners and the model projected with (camera, pose).
double viewRms(const PinholeCamera& camera, const RigidTransform& board_to_camera,
               const std::vector<cv::Point3f>& model, const std::vector<cv::Point2f>& corners);

}  // namespace pm::calib
