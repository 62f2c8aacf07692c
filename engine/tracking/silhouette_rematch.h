#pragma once
// Set-up's re-match of silhouette MFs in CamR (our addition beyond thesis 4.2.1 / 5.4.3.1).

#include <vector>

#include <opencv2/core.hpp>

#include "engine/geometry/stereo_rig.h"
#include "engine/tracking/events.h"
#include "engine/tracking/hole_centre_refinement.h"
#include "engine/tracking/setup_options.h"
#include "engine/tracking/silhouette_corner_refinement.h"

namespace pm {

// A silhouette MF refined in CamL whose CamR position came from the topology (its LK match was
// rejected and nothing refined the replenished point): LK's residual is no test of such a match,
// since most of the window is background at another depth, whose parallax differs from the
// panel's (fender seed 2: residual 690 and 1016 on seeds 2 and 1 against the gate's 350 while the
// match was 0.3-3.5 px from truth). The MF is matched again by LK from CamL's refined vertex and
// the match is kept under the same geometric test as stereo_restore_epipolar_px's: CamR's
// silhouette fit (disk guided by CamL's, or edge runs seeded by it) must converge there, on
// CamL's epipolar line within stereo_restore_epipolar_px. (On the renders with the corrected
// anti-aliasing CamR's silhouette fit from the topology's position succeeds on fender seeds 1-10,
// so set-up does not need the re-match there; test_fender_setup gives it a topology 6 px off.)
// `il`, `ir`: grey init frames, `br` CamR's background; `left`, `right`: the MFs (CamR's are
// replaced where re-matched, with refined_right and sil_right); `lk_valid`: the stereo LK
// matches' validity; an event "silhouette_rematched" per re-matched MF.
// The same holds for an MF whose LK match was accepted but made from another CamL point than the
// final one: the stereo match runs from the disk fits' points, and an edge run that refines CamL
// afterwards moves the vertex (fender seed 12 MF 6: a low-contrast corner in CamL, 3.1 px from
// the click); the CamR match, left unrefined, still carries the click's offset (3.5 px, Z 53 mm).
// `matched_from`: the CamL points the stereo match ran from (null: `left`).
void rematchSilhouettesInRight(const StereoRig& rig, const cv::Mat& il, const cv::Mat& ir, const cv::Mat& br,
                               const std::vector<Vec2>& left, std::vector<Vec2>& right,
                               const std::vector<bool>& lk_valid, std::vector<bool>& refined_right,
                               const std::vector<HoleCentreResult>& holes,
                               const std::vector<SilhouetteCornerResult>& sil_left,
                               std::vector<SilhouetteCornerResult>& sil_right, const SetupOptions& o,
                               std::vector<SupervisionEvent>& events,
                               const std::vector<Vec2>* matched_from = nullptr);

}  // namespace pm
