#pragma once
// Rigid pose of a reference MF cloud from its 2D positions in CamL and CamR (our addition to the
// fine supervision of thesis 5.4.2.2). Arun's fit works on triangulated points, whose depth error
// at the station's 3.1 m is ~7x their lateral error (Z^2 / (f B) against Z / f per pixel), so on a
// nearly planar panel its tilt, and the positions it re-projects, inherit that depth noise. This
// refinement minimizes the re-projection error in CamL and CamR instead, where LK measured the
// MFs, starting from Arun's fit (Gauss-Newton, Huber weights against a wrong MF).
//
// The observations are per view: an MF that LK measured in one view only (the other view hidden,
// or its position there an extrapolation of coarse supervision) contributes its two residuals in
// that view. Under an occluder this keeps the fit on measurements: with only 2-4 MFs measured in
// both views, leaving the one-view MFs out (or triangulating them with an extrapolated partner)
// lets the pose sink in depth.

#include <vector>

#include <Eigen/Core>

#include "engine/geometry/stereo_rig.h"

namespace pm {

struct PoseRefinementOptions {
  int max_iterations = 10;    // Gauss-Newton steps; converges in 2-4 from Arun's fit
  double huber_px = 1.0;      // residuals beyond this are down-weighted (a drifted MF)
  double step_epsilon = 1e-9; // stop when the update is this small (radians / metres)
};

// The MFs (indices into the cloud and the point lists) whose position in each view drives the fit.
struct PoseObservations {
  std::vector<int> left, right;
};

using Matrix6 = Eigen::Matrix<double, 6, 6>;

// A Gaussian prior on the pose (a prediction from the panel's recent motion; TrackingOptions::
// motion_prior). Its error is expressed about an anchor point of the reference cloud (its
// centroid), where rotation and translation are nearly uncorrelated:
//   e(pose) = [ rotation vector of R R_predicted^T ; pose(anchor) - predicted(anchor) ]
// (radians, metres). `information` is the inverse covariance of e times the variance of one
// image residual (px^2), so that it adds to the Gauss-Newton normal equations of the image
// residuals (px) directly.
struct PosePrior {
  RigidTransform predicted;
  Vec3 anchor = Vec3::Zero();
  Matrix6 information = Matrix6::Zero();
};

// d e / d update at `pose` for the refinement's update (rotation vector w left-multiplied, then
// translation dt): e changes by [w ; w x pose(anchor) + dt]. Converts an information matrix in
// update coordinates to anchor coordinates: H_e = B^-T H_update B^-1.
Matrix6 anchorJacobian(const RigidTransform& pose, const Vec3& anchor);
// The prior's error e(pose) above.
Eigen::Matrix<double, 6, 1> priorError(const RigidTransform& pose, const PosePrior& prior);

struct PoseRefinement {
  RigidTransform reference_to_current;
  // The Gauss-Newton information of the image observations at the final pose (sum of the
  // Huber-weighted J^T J, px^2 per update unit; update coordinates as anchorJacobian). Without
  // the prior: it says which pose directions the measurements fix.
  Matrix6 information = Matrix6::Zero();
  // Per MF and view: the distance between the re-projected reference point and the position given
  // (infinity where the position is not finite); residual_px is the larger of the two.
  std::vector<double> residual_left_px, residual_right_px, residual_px;
  double rms_px = 0.0;        // over the observations used
};

// Residuals are reported for every MF. Needs finite observations of >= 3 distinct MFs (six
// residuals for six parameters at the least); with fewer the initial pose is returned. With a
// prior, the fit minimizes the image residuals plus e^T information e (a MAP estimate).
PoseRefinement refinePoseByReprojection(const StereoRig& rig, const Points3& reference,
                                        const std::vector<Vec2>& mf_left,
                                        const std::vector<Vec2>& mf_right, const PoseObservations& used,
                                        const RigidTransform& initial,
                                        const PoseRefinementOptions& options = {},
                                        const PosePrior* prior = nullptr);

// Both views of every MF in `used`.
PoseRefinement refinePoseByReprojection(const StereoRig& rig, const Points3& reference,
                                        const std::vector<Vec2>& mf_left,
                                        const std::vector<Vec2>& mf_right, const std::vector<int>& used,
                                        const RigidTransform& initial,
                                        const PoseRefinementOptions& options = {});

}  // namespace pm
