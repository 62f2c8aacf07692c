#pragma once
// Refinement of approximate MF positions by Shi-Tomasi corners (thesis 4.2.1): the corner
// detector runs once on a ROI around all MFs (bounding box grown by the reserve r, clipped to
// the image), corners are refined to sub-pixel accuracy, and each MF takes the corner nearest
// to it inside its 9x9 window. An MF without a corner in its window keeps its position.
// Optionally (options.edge_intersection, our addition) the chosen corner is then moved to the
// intersection of the straight edges meeting there (corner_edge_refinement.h). Last, an MF whose
// window holds a round hole takes the hole's fitted centre (options.hole_centre, our addition).

#include <vector>

#include <opencv2/core.hpp>

#include "engine/geometry/types.h"
#include "engine/tracking/corner_edge_refinement.h"
#include "engine/tracking/hole_centre_refinement.h"
#include "engine/tracking/setup_options.h"

namespace pm {

// Bounding box of the points grown by `reserve` px on every side and clipped to the image.
cv::Rect mfRoi(const std::vector<Vec2>& points, int reserve, cv::Size image);

struct RefinedMfs {
  std::vector<Vec2> points;   // refined (or unchanged) positions, image pixels
  std::vector<bool> refined;  // a corner was found in the MF's window
  // Per MF: whether the edge intersection replaced the cornerSubPix point, or why not
  // (Disabled also for an MF without a corner).
  std::vector<CornerEdgeStatus> edge_status;
  std::vector<Vec2> subpix_points;  // the cornerSubPix (or unchanged) positions, before the edges
  // Per MF: the round-hole test (hole_centre_refinement.h). When Refined, the disk centre is the
  // MF's point (and its subpix point), whatever the corner detector found.
  std::vector<HoleCentreResult> hole;
};

// `grey` is CV_8UC1. Positions outside the image stay unrefined.
RefinedMfs refineMfs(const cv::Mat& grey, const std::vector<Vec2>& approx,
                     const MfRefinementOptions& options);

// Stereo use of the edge refinement (our addition): cornerSubPix's bias at one MF is nearly the
// same in both views (same corner, ~8 deg apart), so it cancels in the disparity, while the
// edge intersection's remaining error is random and independent per view. This moves both views'
// cornerSubPix points by the same shift, the mean of the views' edge corrections (one view's if
// only it was refined): the common bias goes, the disparity keeps cornerSubPix's precision.
// `left` and `right` hold the same MFs in the same order.
void shareEdgeCorrection(RefinedMfs& left, RefinedMfs& right);

}  // namespace pm
