#pragma once
// The SLS <-> CamR link of one panel from the images (thesis 6.2.2): the SLS pair's MFs are
// matched (sls_mf_matching.h) and triangulated into the SLS left frame, and linked with the
// SSPME's re-initialized MFs by Arun and by the thesis's three-point variant (sls_link.h). MFs
// the SLS pair could not match are left out of both fits and reported.

#include <vector>

#include <opencv2/core.hpp>

#include "engine/calib/sls_link.h"
#include "engine/calib/sls_mf_matching.h"

namespace pm::calib {

struct SlsLinkSessionOptions {
  SlsMatchingOptions matching;  // the SLS pair's MF detection and matching (sls_mf_matching.h)
  SlsLinkOptions link;          // Arun / three-point link of the two clouds (sls_link.h)
};

struct SlsLinkReport {
  SlsMfMatches matches;               // the SLS pair, every MF
  Points3 mf_sls_left;                // 3 x N_MF, SLS left frame; NaN columns for unmatched MFs
  std::vector<int> mfs;               // MFs (click order) in the fits: matched in the SLS pair
  // points_used of each result are MF indices (click order); transfer_errors over `mfs`.
  SlsLinkResult arun, three_point;
};

// `mf_camR`: the SSPME's MFs of the panel (CamR, click order) at the moment the link refers to:
// the re-initialized MFs (in the simulator, the set-up's MFs at the initialization pose).
// Errors name the problem: SLS images/clicks (see matchSlsMfs), MF counts that differ between
// the SLS clicks and the SSPME, fewer than 3 MFs matched in the SLS pair, degenerate clouds.
Expected<SlsLinkReport> runSlsLink(const cv::Mat& sls_left, const cv::Mat& sls_right,
                                   const std::vector<Vec2>& sls_clicks, const StereoRig& sls,
                                   const Points3& mf_camR,
                                   const SlsLinkSessionOptions& options = {});

}  // namespace pm::calib
