#pragma once
// Rigid pose of a reference MF cloud from its 2D positions in both views (our addition to the
// fine supervision of thesis 5.4.2.2). Arun's fit works on triangulated points, whose depth error
// at the station's 3.1 m is ~7x their lateral error (Z^2 / (f B) against Z / f per pixel), so on a
// nearly planar panel its tilt, and the positions it re-projects, inherit that depth noise. This
// refinement minimizes the re-projection error in CamL and CamR instead, where LK measured the
// MFs, starting from Arun's fit (Gauss-Newton, Huber weights against a wrong MF).

#include <vector>

#include "engine/geometry/stereo_rig.h"

namespace pm {

struct PoseRefinementOptions {
  int max_iterations = 10;    // Gauss-Newton steps; converges in 2-4 from Arun's fit
  double huber_px = 1.0;      // residuals beyond this are down-weighted (a drifted MF)
  double step_epsilon = 1e-9; // stop when the update is this small (radians / metres)
};

struct PoseRefinement {
  RigidTransform reference_to_current;
  std::vector<double> residual_px;  // per MF: the larger of its CamL and CamR re-projection error
  double rms_px = 0.0;              // over the MFs used
};

// `used` selects the MFs (indices into the cloud and both point lists) that drive the fit;
// residuals are reported for every MF. Needs >= 3 used MFs with finite positions.
PoseRefinement refinePoseByReprojection(const StereoRig& rig, const Points3& reference,
                                        const std::vector<Vec2>& mf_left,
                                        const std::vector<Vec2>& mf_right, const std::vector<int>& used,
                                        const RigidTransform& initial,
                                        const PoseRefinementOptions& options = {});

}  // namespace pm
