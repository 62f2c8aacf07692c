#pragma once
// Re-initialization's refinement of the MFs the set-up did not refine as corners (thesis 4.2.2:
// the rough matches are refined "within the same refinement technique presented in Section
// 4.2.1", i.e. as at set-up; InitializationData::mf_kind). A round hole is a blob: the nearest
// Shi-Tomasi corner lies on its rim, 2-4 px from the centre, so it takes the disk fit's centre
// (hole_centre_refinement.h) or keeps its registered position. A silhouette corner holds the
// background, which the registration's init patch does not share once the panel has moved: it
// takes the vertex fitted against the stored background frame (silhouette_corner_refinement.h).

#include <string>

#include <opencv2/core.hpp>

#include "engine/geometry/types.h"
#include "engine/tracking/hole_centre_refinement.h"
#include "engine/tracking/initialization_data.h"
#include "engine/tracking/silhouette_corner_refinement.h"

namespace pm {

struct KindRefinement {
  bool refined = false;  // the kind's model was accepted: `point` is its centre / vertex
  Vec2 point;            // the refined point, or the start when not refined
  std::string detail;    // what was fitted, or why not (for the event)
  SilhouetteCornerResult silhouette;  // the silhouette fit, when one ran (a guide for the other view)
};

// `grey` and `background` CV_8UC1 of one view (background: the set-up's empty scene, used for
// silhouettes only); `start` the registered (or predicted) MF; `corner` the Shi-Tomasi corner
// next to it, or nullptr (a silhouette fit then starts from `start` with the click's bar);
// `window_half_px` bounds the fitted point's offset from `start` per axis; `noise_sigma` of the
// frame; `guide` (may be null) the same silhouette MF's accepted fit in the other view, whose
// edges seed this view's fit (the views, ~8 deg apart, see a silhouette's edges at the same image
// angles to ~1-2 deg, silhouette_corner_refinement.h) instead of the 16-direction seed grid.
// A Corner kind is never refined here.
KindRefinement refineByKind(MfKind kind, const cv::Mat& grey, const cv::Mat& background, const Vec2& start,
                            const Vec2* corner, double window_half_px, double noise_sigma,
                            const HoleCentreOptions& hole, const SilhouetteCornerOptions& silhouette,
                            const SilhouetteCornerResult* guide = nullptr);

}  // namespace pm
