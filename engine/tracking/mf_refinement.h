#pragma once
// Refinement of approximate MF positions by Shi-Tomasi corners (thesis 4.2.1): the corner
// detector runs once on a ROI around all MFs (bounding box grown by the reserve r, clipped to
// the image), corners are refined to sub-pixel accuracy, and each MF takes the corner nearest
// to it inside its 9x9 window, of those with at least options.min_window_response_ratio of the
// window's strongest response. An MF without a corner in its window keeps its position.
// Optionally (options.edge_intersection, our addition) the chosen corner is then moved to the
// intersection of the straight edges meeting there (corner_edge_refinement.h).
// With options.corner_model (our addition, on by default) the cornerSubPix corner is first
// replaced by the corner of a blurred-wedge model fitted to its neighbourhood when the fit is
// accepted (corner_model_fit.h): cornerSubPix moves into a blurred wedge.
// Last, an MF whose window holds a round hole takes the hole's fitted centre (options.hole_centre,
// our addition).

#include <vector>

#include <opencv2/core.hpp>

#include "engine/geometry/types.h"
#include "engine/tracking/corner_edge_refinement.h"
#include "engine/tracking/corner_model_fit.h"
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
  std::vector<Vec2> subpix_points;  // the positions before the edges (cornerSubPix or the model's)
  // Per MF: whether the corner model replaced the cornerSubPix point, or why not, and the
  // cornerSubPix (or unchanged) position before it.
  std::vector<CornerModelStatus> model_status;
  std::vector<Vec2> corner_points;
  // Per MF: the blur the model fitted (px) where the fit passed the wedge tests (Refined, Sharp,
  // TooFar: converged, a wedge, contrast and residual consistent with the noise), else NaN. The
  // set-up's measure of the optics' blur (optics_blur.h).
  std::vector<double> model_sigma_px;
  // Per MF: the round-hole test (hole_centre_refinement.h). When Refined, the disk centre is the
  // MF's point (and its subpix point), whatever the corner detector found.
  std::vector<HoleCentreResult> hole;
};

// `grey` is CV_8UC1. Positions outside the image stay unrefined. `corner_model_mfs` (may be null:
// every MF) restricts the corner model to the MFs it marks; the others are refined as with the
// model off (re-initialization: the set-up's hole and silhouette MFs have their own models).
RefinedMfs refineMfs(const cv::Mat& grey, const std::vector<Vec2>& approx,
                     const MfRefinementOptions& options, const std::vector<bool>* corner_model_mfs = nullptr);

// Stereo use of the edge refinement (our addition): cornerSubPix's bias at one MF is nearly the
// same in both views (same corner, ~8 deg apart), so it cancels in the disparity, while the
// edge intersection's remaining error is random and independent per view. This moves both views'
// cornerSubPix points by the same shift, the mean of the views' edge corrections (one view's if
// only it was refined): the common bias goes, the disparity keeps cornerSubPix's precision.
// `left` and `right` hold the same MFs in the same order.
void shareEdgeCorrection(RefinedMfs& left, RefinedMfs& right);

// Stereo use of the corner model (our addition): cornerSubPix's blur bias at one MF is nearly the
// same in both views and cancels in the disparity, so the model's corner is kept only for an MF
// where it was accepted in BOTH views; where only one view accepted it and the other view's point
// is a cornerSubPix corner (`*_corner_found`), the accepting view goes back to its cornerSubPix
// point (corner_points) and its status becomes Unpaired. Where the other view found no corner in
// its window, its point is no cornerSubPix point (the stereo match of this view's point, or the
// click): there is no common bias to keep, and the model's corner stays (door, blur 2, seed 3,
// MF 2: CamR had no corner, its point the LK match of CamL's model corner 1.0 px off; CamL's
// cornerSubPix had slid 3.4 px into the wedge). Nor where the accepting view's cornerSubPix point
// lies farther than `max_common_bias_px` from its model corner (CornerModelOptions::
// unpaired_max_shift_px): cornerSubPix slid into a blurred wedge there, the other view's
// cornerSubPix need not have slid alike, so there is no common bias either (door blur 2 seed 3
// MF 1: CamL's model corner 0.7 px off was sent back to a cornerSubPix point 1.7 px off, 0.9 px
// of disparity, 19 mm of depth). Same MFs, same order.
void keepCornerModelInBothViews(std::vector<Vec2>& left_points, std::vector<CornerModelStatus>& left_status,
                                const std::vector<Vec2>& left_corners, const std::vector<bool>& left_corner_found,
                                std::vector<Vec2>& right_points, std::vector<CornerModelStatus>& right_status,
                                const std::vector<Vec2>& right_corners, const std::vector<bool>& right_corner_found,
                                double max_common_bias_px);
void keepCornerModelInBothViews(RefinedMfs& left, RefinedMfs& right, double max_common_bias_px);

}  // namespace pm
