#pragma once
// The rigid model of fine supervision from two stereo observations (our addition to 5.4.2.2;
// options: FineSupervisionOptions::start_fusion in tracking_options.h).
// With fine.setup_reference the model is the set-up's cloud. A stereo pair measures a point's
// depth (disparity) far worse than its position across the viewing ray, so the set-up cloud's
// depth errors (~4 mm RMS, up to ~7 mm) are invisible from the set-up viewpoint but become
// lateral errors once the panel has turned: door-rotated arrives turned 25 deg, where
// sin(25 deg) x 6.7 mm = 2.8 mm, ~1.7 px. The start frame (the re-initialization) sees each
// MF from that other viewpoint. Each start MF that the start frame measured in both views and
// that agrees with the set-up point moved by the fitted pose (chi-square test on the two
// estimates' covariances) is fused with it: the point minimizing both Mahalanobis distances,
// expressed back in the set-up frame. MFs that disagree (a re-initialization disturbed by an
// occluder) keep the set-up point.

#include <vector>

#include "engine/geometry/stereo_rig.h"
#include "engine/geometry/types.h"

namespace pm {

// Image noise of a triangulated MF: each view errs by view_sigma_px (per axis), but most of it
// is common to both views (the corner's appearance is nearly the same in both), so the
// disparity (left minus right) errs by only disparity_sigma_px. Requires
// disparity_sigma_px < sqrt(2) view_sigma_px.
struct StereoPointNoise {
  double view_sigma_px = 0.35;
  double disparity_sigma_px = 0.2;
};

// Fisher information of a CamR-frame point from its projections into both views (ideal pixels)
// under `noise` (4x4 covariance with the common part as the left/right correlation).
Mat3 stereoPointInformation(const StereoRig& rig, const Vec3& x, const StereoPointNoise& noise);

struct StartModelFusion {
  Points3 model;              // set-up frame: fused where `fused`, else the set-up point
  std::vector<bool> fused;
  std::vector<double> chi2;   // Mahalanobis distance^2 of the two estimates (NaN: not tested)
  // RMS per image axis (px, mean of both views) of the set-up point moved into the start frame,
  // from its covariance: what the set-up model errs by in the start frame's images.
  std::vector<double> setup_image_sigma_px;
  int fusedCount() const;
};

// `setup_cloud`: set-up frame; `start_cloud`: CamR at the start frame; `setup_to_start`: the
// fitted pose; `measured[i]`: MF i was measured in both views of the start frame (empty = all).
// MF i is fused when (1) the set-up point, moved into the start frame, is predicted to err more
// in the images than the start frame measures (setup_image_sigma_px > start.view_sigma_px):
// only there does the start frame know something the set-up does not (a turned panel; at the
// set-up's viewpoint the set-up's verified point stays); and (2) the two estimates agree:
// chi-square (3 degrees of freedom) at most `max_chi2`.
StartModelFusion fuseStartIntoModel(const StereoRig& rig, const Points3& setup_cloud, const Points3& start_cloud,
                                    const std::vector<bool>& measured, const RigidTransform& setup_to_start,
                                    const StereoPointNoise& setup_noise, const StereoPointNoise& start_noise,
                                    double max_chi2);

}  // namespace pm
