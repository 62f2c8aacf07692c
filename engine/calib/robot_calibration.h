#pragma once
// Robot base <-> CamR (thesis 6.2.1). A checkerboard is mounted on the gripper, parallel to
// the tool's XY plane and offset along the tool Z; the robot visits ~15 poses. In every pose
// the corners are found in both views, corrected with Sampson's first-order correction twice,
// triangulated linearly (CamR), and placed in the base frame by forward kinematics (the TCP
// poses). Arun on the amalgamated set gives Q_CamR/Base (X_base = Q * X_CamR, eq. 6.2).
// For the report we also compute the average of the per-pose transforms (the thesis's
// alternative) and OpenCV's cv::calibrateRobotWorldHandEye (Shah), on the same data.
//
// Board model in the tool frame: corner (c, r) at ((c - (cols-1)/2) * s, (r - (rows-1)/2) * s,
// offset) - the board is centred on the tool axis.

#include <string>
#include <vector>

#include "engine/calib/checkerboard.h"
#include "engine/calib/robot_poses.h"
#include "engine/calib/view_rejection.h"
#include "engine/geometry/error_measures.h"
#include "engine/geometry/stereo_rig.h"
#include "engine/geometry/triangulation.h"

namespace pm::calib {

struct RobotCalibrationOptions {
  double board_offset_m = 0.0;   // along the tool Z
  int sampson_iterations = 2;    // thesis 6.2.1 applies the correction twice
  // Thesis 6.2.1's text uses linear triangulation, its Fig. 6.4 the mid-point: both offered.
  TriangulationMethod triangulation = TriangulationMethod::Linear;
  int min_poses = 3;             // Arun needs one non-degenerate set; 3 poses give rotation diversity for the comparisons
  // Beyond the thesis: refine the Arun result by minimizing the reprojection error of the
  // forward-kinematics corners in both images (Levenberg-Marquardt on the 6 pose parameters).
  // Triangulated depth is ~7x noisier than the lateral position at 3 m; the image residuals
  // weigh each direction by what the cameras actually measure.
  bool refine_reprojection = true;
  int max_refine_iterations = 30;  // LM bound of that refinement; it stops once a step gains < 1e-12
};

struct RobotPoseObservation {
  int index = 0;                 // the TCP pose index
  BoardDetection left, right;
};

struct TransformError {          // an estimate against a reference transform
  double rotation_deg = 0.0;
  double translation_m = 0.0;
};

struct RobotMethodResult {
  std::string method;                 // "arun_amalgamated", "per_pose_average", "opencv_shah"
  RigidTransform camR_to_base;        // Q_CamR/Base
  AxisErrors<3> residuals;            // FK corners vs transferred triangulated corners (base frame)
};

struct RobotCalibrationResult {
  RobotMethodResult arun, average, opencv;  // the thesis's method and the two comparisons
  RobotMethodResult refined;                // arun refined on the reprojection error (if enabled)
  double refined_rms_px = 0.0, arun_rms_px = 0.0;  // reprojection RMS of the FK corners
  const RobotMethodResult& best() const { return refined.method.empty() ? arun : refined; }
  int poses_used = 0;
  long points = 0;
  double epipolar_residual_before = 0.0;    // mean |x_L^T F x_R| before / after Sampson
  double epipolar_residual_after = 0.0;
  double sampson_shift_px = 0.0;            // mean corner displacement by the correction
  std::vector<int> flipped_poses;           // poses whose corner order was reversed to match the model
  std::vector<double> per_pose_rms_m;       // Arun residual of each pose's corners (base frame)
};

Points3 boardModelInTool(const BoardSpec& board, double offset_m);

Expected<RobotCalibrationResult> calibrateRobot(const StereoRig& rig,
                                                const std::vector<RobotPoseObservation>& obs,
                                                const RobotPoses& poses, const BoardSpec& board,
                                                const RobotCalibrationOptions& options);

TransformError compareTransforms(const RigidTransform& estimate, const RigidTransform& truth);

}  // namespace pm::calib
