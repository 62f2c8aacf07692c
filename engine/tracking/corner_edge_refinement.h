#pragma once
// Edge-intersection refinement of a corner (our addition beyond thesis 4.2.1; why and every
// parameter: CornerEdgeOptions in setup_options.h). The straight edges meeting at the corner are
// fitted to sub-pixel gradient-magnitude maxima ("edgels") in an annulus around the start point,
// away from the blurred vertex; the two strongest lines through the start point's neighbourhood
// at a safe angle are intersected.

#include <opencv2/core.hpp>

#include "engine/geometry/types.h"
#include "engine/tracking/setup_options.h"

namespace pm {

enum class CornerEdgeStatus {
  Refined,       // the intersection replaced the start point
  Disabled,      // options.enabled is false
  OutsideImage,  // the annulus does not fit in the image (or no CV_8UC1 image, no finite start)
  FewEdgels,     // fewer than min_edgels strong edgels: no straight edge
  NoSecondLine,  // one straight edge only (or none) passes near the start point
  NearParallel,  // a second line exists but below min_angle_deg
  TooFar,        // the intersection is more than max_shift_px from the start point
  ThroughLine,   // an edge runs on through the intersection: a T- or X-junction, not a corner
};

const char* cornerEdgeStatusName(CornerEdgeStatus s);

struct CornerEdgeResult {
  Vec2 point;                 // refined point, or the start point when not Refined
  CornerEdgeStatus status = CornerEdgeStatus::Disabled;
  double angle_deg = 0.0;     // angle between the two lines (0..90)
  int inliers[2] = {0, 0};    // edgels on each line
};

// `grey` is CV_8UC1; `start` in image pixels (the cornerSubPix result).
CornerEdgeResult refineCornerByEdges(const cv::Mat& grey, const Vec2& start, const CornerEdgeOptions& options);

}  // namespace pm
