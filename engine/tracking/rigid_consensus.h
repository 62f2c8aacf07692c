#pragma once
// Rigid consensus of re-initialization matches (issue 5, our addition to thesis 5.4.3.2): the
// panel moves rigidly, and set-up stored each MF's 3D position, so the MF matches of BOTH views
// must be the projections of one rigid motion of the init MFs. Hypotheses from every MF triple
// matched in both views (stereo triangulation + Arun) and from each view's matches alone (RANSAC
// PnP) are scored on both views; the motion most matches agree with wins, and a Gauss-Newton
// refinement of
// the reprojection error in both views polishes it. Matches that disagree are outliers (a
// neighbouring corner, an occluder's edge); the motion predicts every MF, hidden or not, in both
// views, and a plane-induced homography per view gives each MF's local appearance change.

#include <vector>

#include "engine/geometry/stereo_rig.h"

namespace pm {

struct StereoMfMatches {
  std::vector<Vec2> left, right;          // image pixels, MF order
  std::vector<bool> valid_left, valid_right;
};

struct RigidConsensusParams {
  double inlier_px = 6.0;     // |projection - match| for a match to support a motion
  int min_inliers = 8;        // (MF, view) matches supporting it: the triple's 6 plus 2 more
  int refine_iterations = 10; // Gauss-Newton steps per refinement
  int rounds = 2;             // inliers -> refine -> inliers ...
  int pnp_iterations = 200;   // RANSAC PnP per view (one view's matches alone)
  bool stop_when_all_agree = true;  // stop the hypotheses once one is supported by every match
};

struct RigidConsensus {
  bool found = false;
  RigidTransform motion;                         // init -> current, CamR frame
  std::vector<Vec2> predicted_left, predicted_right;  // motion's projection of every init MF
  std::vector<bool> inlier_left, inlier_right;
  int inliers = 0;
  double rms_px = 0.0;                           // reprojection RMS over the inliers
};

// init_3d: the set-up's MFs (CamR, metres), one column per MF. `prior` motions (e.g. the motion
// whose predictions the matches were searched around) are scored as hypotheses too: matches found
// around a motion's predictions must be able to confirm it even when too few MFs are matched in
// both views for a triple, or in one view for a well-posed PnP (a few MFs hidden in each view).
RigidConsensus fitRigidConsensus(const StereoRig& rig, const Points3& init_3d,
                                 const StereoMfMatches& matches, const RigidConsensusParams& params,
                                 const std::vector<RigidTransform>& prior = {});

// Gauss-Newton of the reprojection error of the VALID matches from `motion`; robust_px > 0
// weights each (MF, view) residual by Cauchy's 1 / (1 + (e / robust_px)^2) (re-weighted each step).
RigidTransform refineRigidMotion(const StereoRig& rig, const Points3& init_3d,
                                 const StereoMfMatches& matches, const RigidTransform& motion,
                                 int iterations, double robust_px);

// How well the valid matches determine `motion`, as the largest 1-sigma image uncertainty (px)
// of any MF's projection in either view (matched or not), to first order: pose covariance
// sigma_px^2 (J^T J)^-1 from the reprojection Jacobian J of the valid matches, each match with
// isotropic noise sigma_px, propagated through each projection's Jacobian. Infinite when the
// matches do not fix the six degrees of freedom. Large values mean the matches fit a family of
// poses (e.g. the bas-relief ambiguity of a few clustered MFs seen from 3 m) that moves the
// unmatched MFs' predictions by that much.
double maxProjectionSigma(const StereoRig& rig, const Points3& init_3d, const StereoMfMatches& matches,
                          const RigidTransform& motion, double sigma_px);

// The motion's image-pixel projection of every init MF in both views.
void projectMotion(const StereoRig& rig, const Points3& init_3d, const RigidTransform& motion,
                   std::vector<Vec2>& left, std::vector<Vec2>& right);

// Image-pixel homography init frame -> current frame around MF i of `view`, induced by the
// motion on the plane fitted to the init MFs and moved to pass exactly through MF i's
// prediction (so that the MF maps onto its projected position). `init_px` is MF i in the init
// frame of that view.
Mat3 localMotionHomography(const StereoRig& rig, bool left_view, const Points3& init_3d,
                           const RigidTransform& motion, int i, const Vec2& init_px);

}  // namespace pm
