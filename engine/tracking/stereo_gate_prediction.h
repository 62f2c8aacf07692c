#pragma once
// The coarse gate's prediction for its stereo use at set-up (our addition to thesis 5.4.3.1;
// option SetupOptions::stereo_gate_prediction). The thesis predicts every CamR MF as its CamL
// position plus the winning MF's disparity (Fig. 5.11): a translation. On the verged rig the
// disparity of a panel varies over the image by the vergence (points at one depth have
// different disparities left and right of the fixation point) and by the panel's own depth
// spread (tilt, curvature): ~6 px in x and ~2.5 px in y across the door at set-up, more than the
// gate's 3.5 px acceptance radius, so correct matches far from the winning pair were "corrected"
// onto a point with no corner. Here the prediction lies on the CamL MF's epipolar line (the rig
// is known at set-up) at the depth of the panel there: the anchors' (winning pair, then the
// matches it accepts) triangulated and fitted by a plane in CamR, whose inverse depth is exactly
// affine in CamR's normalized coordinates (n.X = 1 with X = Z (u, v, 1) gives 1/Z = n.(u, v, 1)),
// and kept within the anchors' depth range. With fewer than 3 anchors, or anchors along a line,
// the plane is CamR-fronto-parallel at their mean inverse depth (CamR looks at the fixation).

#include <string>
#include <vector>

#include "engine/geometry/stereo_rig.h"
#include "engine/tracking/setup_options.h"

namespace pm {

struct StereoGatePrediction {
  std::vector<Vec2> right;  // predicted CamR image pixel of every MF
  int anchors_used = 0;     // anchors that triangulated in front of both cameras
  int anchors_off_epipolar = 0;  // accepted matches left out: farther than anchor_epipolar_px
  bool plane = false;       // a plane was fitted (else CamR-fronto-parallel at the anchors' mean 1/Z)
  bool ok = false;          // false: no anchor triangulated (the caller keeps the translation)
};

// mf_left / matched_right: image pixels (distorted) per MF; winners: the MF indices whose
// matched_right is trusted (the gate's winning pair); accepted: further MFs whose match the gate
// accepted, used only when within options.anchor_epipolar_px of CamL's epipolar line. The plane is fitted when at least 3 anchors spread in 2D by
// options.min_plane_spread_ratio of the MF pattern; otherwise one depth is used.
StereoGatePrediction predictStereoFromAnchors(const StereoRig& rig, const std::vector<Vec2>& mf_left,
                                              const std::vector<Vec2>& matched_right,
                                              const std::vector<int>& winners,
                                              const std::vector<int>& accepted,
                                              const StereoGatePredictionOptions& options);

std::string describe(const StereoGatePrediction& p);

}  // namespace pm
