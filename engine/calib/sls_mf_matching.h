#pragma once
// The SLS side of the on-line SLS <-> CamR link (thesis 6.2.2): the MFs clicked on the SLS left
// image are refined to corners (4.2.1) and matched in the SLS right image by pyramidal LK
// (4.2.1's parameters), then refined there too; Sampson and triangulation follow
// (triangulateSlsMfs). DEPARTURE from 6.2.2: the thesis validates the SLS's LK disparities with
// the topology buffers of 5.4.3 (the coarse gate), reasoning that the SLS cameras are
// "approximately parallel". Our SLS (defaultSlsRig, the simulator's) is verged by 12 degrees and
// sees the door from ~1.4 m, so its disparities spread over ~25 px across the panel, and the
// gate's +-4 px topology tolerance "corrects" correct matches onto neighbouring corners
// (door-all seed 1: 6 of 10 MFs moved, one by 19.6 px -> 79 mm of depth error). The calibrated
// SLS geometry checks each match instead: the refined right corner must lie on the left MF's
// epipolar line, and LK back from it must return to the left MF.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/core/expected.h"
#include "engine/geometry/stereo_rig.h"
#include "engine/tracking/setup_options.h"

namespace pm::calib {

struct SlsMatchingOptions {
  // Shi-Tomasi + cornerSubPix in each MF's 9x9 window, 4.2.1's parameters. (Measured on door-all
  // seeds 1-3: a 3 px minimum corner distance, a 13x13 or 17x17 cornerSubPix window or the
  // edge-intersection refinement change the link's Z RMSE by -0.6..+0.3 mm, none on every seed.)
  MfRefinementOptions refinement;
  LkOptions stereo_lk;  // SLS left -> right, 4.2.1's parameters (7 levels, 7x7)
  // A match is kept when its refined right corner is within this distance of the left MF's
  // epipolar line (ideal pixels). Our addition: the SLS calibration's epipolar error plus the
  // corner's localization, ~0.3 px on the simulator, with a factor 3 of margin.
  double max_epipolar_px = 1.0;
  // LK back from the right match must land within this distance of the left MF (our addition:
  // forward-backward consistency; a mismatch onto a similar corner does not come back).
  double max_backward_px = 1.0;
};

struct SlsMfMatches {
  std::vector<Vec2> left, right;  // image pixels (distorted), refined; click order
  std::vector<bool> matched;      // passed the epipolar and forward-backward checks
  std::vector<std::string> why_not;  // per MF: "" when matched, else the failed check
  std::vector<double> epipolar_px;   // right corner to the left MF's epipolar line (ideal px)
  int matchedCount() const;
};

// Errors: clicks empty or outside the image, images not matching the SLS rig's size.
// An MF that fails a check is reported (matched = false, why_not), not an error.
Expected<SlsMfMatches> matchSlsMfs(const cv::Mat& left, const cv::Mat& right,
                                   const std::vector<Vec2>& clicks, const StereoRig& sls,
                                   const SlsMatchingOptions& options = {});

}  // namespace pm::calib
