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

struct PoseRefinement {
  RigidTransform reference_to_current;
  // Per MF and view: the distance between the re-projected reference point and the position given
  // (infinity where the position is not finite); residual_px is the larger of the two.
  std::vector<double> residual_left_px, residual_right_px, residual_px;
  double rms_px = 0.0;        // over the observations used
};

// Residuals are reported for every MF. Needs finite observations of >= 3 distinct MFs (six
// residuals for six parameters at the least); with fewer the initial pose is returned.
PoseRefinement refinePoseByReprojection(const StereoRig& rig, const Points3& reference,
                                        const std::vector<Vec2>& mf_left,
                                        const std::vector<Vec2>& mf_right, const PoseObservations& used,
                                        const RigidTransform& initial,
                                        const PoseRefinementOptions& options = {});

// Both views of every MF in `used`.
PoseRefinement refinePoseByReprojection(const StereoRig& rig, const Points3& reference,
                                        const std::vector<Vec2>& mf_left,
                                        const std::vector<Vec2>& mf_right, const std::vector<int>& used,
                                        const RigidTransform& initial,
                                        const PoseRefinementOptions& options = {});

}  // namespace pm
