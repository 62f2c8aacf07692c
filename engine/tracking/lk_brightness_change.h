#pragma once
// Brightness-change check of LK (our addition to thesis 4.4.1). LK assumes brightness constancy;
// the thesis (4.4.2, 5.4.1) names illumination changes among LK's error sources and leaves them
// to supervision. But a lighting change of a few % moves a 7x7 window of the ~100-200 grey skin
// by several grey levels, while an MF corner has only ~20-30 grey levels of contrast: plain LK
// shifts the window by up to ~2 px to absorb it (door-light), every MF sees a similar change,
// and the rigid model follows the drift. Jin et al. ([36] in the thesis) add a photometric term
// to LK's model. Here, after pyramidal LK, each MF's window is refitted at full resolution with
// one photometric parameter (a brightness offset, or a gain), and that fit replaces LK's only
// where the data show a change of the panel's lighting:
//  1. in each view, a likelihood-ratio test of "shift + photometric term" against "shift only"
//     (LK's own result) at the sensor noise (the SSD drop exceeds chi2(1) x 2 sigma^2);
//  2. across the views: the same MF's change must agree in CamL and CamR within the two
//     estimates' noise. Light falling on the dull panel changes its radiance the same way for
//     both cameras; an occluder (robot at ~2.7 m, people at 1.7-2.5 m, panel at 3.1 m) sits
//     >= 24 px of disparity away from the panel point, so it enters the two windows at different
//     times and changes them differently. Without this test the robot's own shading changes
//     (tens of grey levels) were "compensated" and accepted (door-robot).
//
// Why not gain and offset together: on a corner window a free gain trades against the shift
// (gain -> 0 flattens the template and frees the shift; measured on door-clean from truth: 1.1 px
// RMS against 0.18 px for plain LK). Either term alone is pinned by the window's mean. A global
// dimming is a gain; a lamp adds light, to first order an offset: the better-fitting one is used.

#include <vector>

#include <opencv2/core.hpp>

#include "engine/geometry/types.h"
#include "engine/tracking/tracking_options.h"

namespace pm {

struct BrightnessChange {
  bool significant = false;    // test 1 passed (and the fit stayed within the shift bound)
  Vec2 position;               // the refined position (valid where significant)
  double change_grey = 0;      // current - previous mean brightness of the window
  double change_sigma_grey = 0;  // its standard error at the sensor noise
  double gain = 1;             // the gain model's gain; 1 where the offset model fitted better
  double ssd_reduction = 0;    // SSD at LK's result - SSD(shift + photometric term), grey^2
  double threshold = 0;        // test 1's threshold on ssd_reduction, grey^2
  double residual = 0;         // sum |difference| over the window after the photometric term
};

// `previous`/`current`: CV_8UC1 full-resolution frames of one view; `from`: the MF in
// `previous`; `lk_position`: pyramidal LK's result in `current`.
BrightnessChange fitBrightnessChange(const cv::Mat& previous, const cv::Mat& current,
                                     const Vec2& from, const Vec2& lk_position,
                                     const TrackingLkOptions& options);

// Test 2: both views significant and their changes equal within
// sqrt(brightness_change_chi2) standard errors of the difference.
bool brightnessChangesAgree(const BrightnessChange& left, const BrightnessChange& right,
                            const TrackingLkOptions& options);

}  // namespace pm
