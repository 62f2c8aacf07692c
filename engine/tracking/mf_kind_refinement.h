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
// frame; `guide` (may be null, used when Refined) edges that seed this view's fit instead of the
// 16-direction seed grid, which is most of a fit's cost: the same MF's accepted fit in the other
// view (the views, ~8 deg apart, see a silhouette's edges at the same image angles to ~1-2 deg,
// silhouette_corner_refinement.h), or the set-up's edges moved by the motion (movedSetupEdges).
// The fit then refines the edges with the vertex.
// A Corner kind is never refined here.
KindRefinement refineByKind(MfKind kind, const cv::Mat& grey, const cv::Mat& background, const Vec2& start,
                            const Vec2* corner, double window_half_px, double noise_sigma,
                            const HoleCentreOptions& hole, const SilhouetteCornerOptions& silhouette,
                            const SilhouetteCornerResult* guide = nullptr);

// The set-up's edges of a silhouette MF (InitializationData::silhouette_edges_*) moved into the
// current frame by `H`, the init -> current image homography around the MF (rigid_consensus.h,
// localMotionHomography), at the MF's init position: each normal n goes to J^-T n, J the
// homography's Jacobian there. As a `guide` for refineByKind (status Refined), or Disabled when
// the set-up did not fit the MF in that view or H is singular there.
SilhouetteCornerResult movedSetupEdges(const SilhouetteEdges& edges, const Mat3& H, const Vec2& init_px);

}  // namespace pm
