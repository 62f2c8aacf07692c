#pragma once
// A silhouette corner placed from its two edges' whole straight run (OUR ADDITION beyond thesis
// 4.2.1; the disk fit is silhouette_corner_refinement.h). The disk fit sees 9 px of each edge; where
// the panel's shading next to the vertex happens to match the background behind it (the fender's
// front bottom corner in CamL: 4-6 grey levels, 2-3 sigma_n, over the last ~15 px), it cannot place
// the vertex, although the same edge has 20-35 grey levels of contrast 20-70 px farther along. A
// panel outline edge is straight in the image as long as the panel's edge is straight in space, so
// the vertex is the intersection of two lines, each fitted over as much of its edge as stays
// straight within its noise:
//   I(x) = B(x) + Phi(d(x) / s) (P(x) - B(x)),  d = n . (x - x0) - rho,
// per edge: line (rho, theta), blur s, and the panel's grey P linear along each segment of
// segment_px (its shading may vary freely along the edge) plus one slope across the edge. The run
// starts next to the vertex and grows by one segment at a time while the new segment's own edge
// offset agrees with the line of the segments before it (straightness test); the vertex covariance
// follows from both lines' Gauss-Newton covariances. A curved edge (the wheel arch) stops the run
// within a segment or two and is refused by min_segments.

#include <opencv2/core.hpp>

#include "engine/tracking/silhouette_corner_refinement.h"

namespace pm {

struct SilhouetteEdgeRunOptions {
  // On by default: it runs only for silhouette MFs the disk fit (SilhouetteCornerOptions) left
  // unrefined in a view, and its result is accepted by the same precision bars.
  bool enabled = true;
  // Length of one run segment along the edge, px (its panel grey has its own offset and slope):
  // the disk fit's arm (SilhouetteCornerOptions::arm_px = 9 px) is the edge length over which the
  // shading is taken as linear there too.
  double segment_px = 8.0;
  // Segments at least: a line has 2 parameters, so straightness is testable only from the third
  // segment on (two segments always fit a line).
  int min_segments = 3;
  // Longest run per edge, px: as CornerEdgeOptions::arm_length_px (60) traces a door edge. The
  // vertex std falls as run^-1.5 and a straight 60 px run already fixes it to ~0.05 px at 3 sigma_n
  // of contrast; longer runs only add risk (other corners, occluders).
  double max_run_px = 60.0;
  // Half width of the band around the line, px: the MF window's half (4.5 px, a start anywhere in
  // the window keeps the edge inside the band) plus a pixel of blur.
  double band_px = 5.5;
  // Straightness test: the new segment's edge offset from the line of the run so far, in its own
  // standard deviations; 3.29 = two-sided 0.1 % of a normal (chi2(1) 10.83), the level the
  // tracking's brightness check uses.
  double straight_sigma = 3.29;
  // Standard deviation of the seed's edge directions, deg: the seed is the disk fit of either view,
  // and the two views see a silhouette edge at the same image angle to 0.1-2.5 deg (fender seeds
  // 1-2); it enters the run's fit as a prior measurement of each direction, which holds the
  // direction while the edge next to a faint vertex is at 2-3 sigma_n, and which a long run
  // overrides.
  double seed_direction_std_deg = 3.0;
  int max_iterations = 20;  // Gauss-Newton iterations per fit
};

// Fits the corner at `start` (within `window_half_px` per axis, as the disk fit) from edges seeded
// with the inward normals `normal_rad` (image angles; the panel is where both n . (x - v) > 0) and
// blur `blur_px` (clamped to the disk fit's blur bounds). Acceptance as the disk fit's
// (`corner`: min_angle_deg, min_contrast_sigma on the edge pixels, max_residual_sigma, vertex std
// <= max_vertex_std_px for a refined corner start, max_vertex_std_click_px for a click), plus both
// runs >= min_segments. `run_px` of the result holds each edge's run length.
SilhouetteCornerResult refineSilhouetteEdgeRun(const cv::Mat& grey, const cv::Mat& background, const Vec2& start,
                                               double window_half_px, double noise_sigma,
                                               const SilhouetteCornerOptions& corner,
                                               const SilhouetteEdgeRunOptions& options, bool start_is_corner,
                                               const double normal_rad[2], double blur_px);

}  // namespace pm
