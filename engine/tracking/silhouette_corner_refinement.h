#pragma once
// Refinement of an MF that is a corner of the panel's SILHOUETTE against the station background
// (OUR ADDITION beyond thesis 4.2.1). Seven of the thesis fender's ten MFs "belong to the contour
// of the fender" (4.2.1). There the image is panel on one side and background on the other: the
// corner detector snaps to a stronger background corner in the 9x9 window (a wall bar meeting the
// fender's edge), or finds none where panel and background are of similar grey (5-10 grey levels
// of contrast), and the click's 2-4 px error stays. The set-up has the background frame (4.2.4),
// so the patch is modelled as that background outside a wedge and a planar panel shading inside it:
//   I(x) = B(x) + W(x) (P(x) - B(x)),  W = Phi(d1 / s) Phi(d2 / s),  P plane,
// d1, d2 the signed distances to the wedge's two edges through the vertex, s the blur. The fitted
// vertex replaces the MF only when the model explains the patch up to the noise of the two frames
// and fixes the vertex precisely (acceptance test of refineSilhouetteCorner); an interior corner
// (the door's, panel on both sides) fails the residual test and keeps its Shi-Tomasi point.

#include <opencv2/core.hpp>

#include "engine/geometry/types.h"

namespace pm {

struct SilhouetteCornerOptions {
  // On by default: an interior corner fails the residual test and is left as it is, so only MFs
  // on the silhouette change (the fender's seven contour MFs, 4.2.1).
  bool enabled = true;
  // Fit region: a disk of this radius around the vertex (second pass; the first pass covers the
  // whole window plus this). Longer arms fix the edges' directions better (vertex std ~ 1/arm^1.5)
  // but bend with a curved edge: the fender's wheel arch (radius ~58 px at 3.1 m) leaves its
  // tangent by arm^2 / 116 px (0.7 px at 9 px). Fender seed 1, arch corner vertex error vs truth:
  // 0.46 px at arm 6, 0.09 at 9, 0.81 at 12; straight corners: vertex std 0.08-0.17 at 6, 0.05-0.10 at 9.
  double arm_px = 9.0;
  // Seed grid: vertex positions every seed_step_px over the window, edge normals every
  // 360 / seed_directions degrees, the panel's grey fitted in closed form for each.
  double seed_step_px = 1.5;
  int seed_directions = 16;  // edge normals of the seed grid, 22.5 deg apart
  // Edge blur bounds (simulator optics 0.7 px plus the pixel; real lenses up to ~2 px).
  double min_blur_px = 0.3;
  double max_blur_px = 2.5;  // upper bound of the fitted edge blur (real lenses ~2 px)
  int max_iterations = 40;  // Levenberg-Marquardt iterations per pass
  // The vertex is defined only between edges at least this far from parallel: a normal error e of
  // one edge moves the vertex by e / sin(angle) (x2 at 30 deg); CornerEdgeOptions::min_angle_deg.
  double min_angle_deg = 30.0;
  // Acceptance, against the noise sigma_n of one frame (robust estimate, estimateNoiseSigma).
  // Contrast: |P - B| on the edge pixels (0.2 < W < 0.8) at least this many sigma_n; the fender's
  // faintest contour corners have 4-5 sigma_n.
  double min_contrast_sigma = 3.0;
  // Residual RMS at most this many sigma_n: on the background side the residual is the difference
  // of two noisy frames (sqrt(2) sigma_n), on the panel side one frame's noise (sigma_n), so a good
  // fit leaves ~1.2 sigma_n; a panel corner (no background in the patch) leaves its own structure.
  double max_residual_sigma = 1.8;
  // Standard deviation of the vertex (Gauss-Newton covariance, both frames' noise) at most this.
  // The fit replaces what the steps before it found, so the bar depends on that: a Shi-Tomasi
  // corner (cornerSubPix: ~0.2 px on a true corner) is replaced only by a vertex as precise;
  // an MF without a corner keeps the click, 1-4 px off (the simulator's clicks: 1.0-4.2 px), which
  // a vertex of 0.6 px std beats by 2-7x (and 4 std stay within the 2.5 px tolerance).
  double max_vertex_std_px = 0.25;       // bar when the MF is a Shi-Tomasi corner
  double max_vertex_std_click_px = 0.6;  // bar when the MF is still the click
};

enum class SilhouetteCornerStatus {
  Refined,       // the wedge vertex replaced the MF
  Disabled,      // options.enabled is false
  OutsideImage,  // the region does not fit in the image, or bad input (types, sizes, start)
  NoFit,         // no convergence, or the vertex left the window, or the edges are near parallel
  LowContrast,   // panel and background differ by less than min_contrast_sigma on the edges
  Residual,      // the patch is not background + panel wedge (residual test)
  Imprecise,     // the vertex's standard deviation exceeds max_vertex_std_px
};

const char* silhouetteCornerStatusName(SilhouetteCornerStatus s);

struct SilhouetteCornerResult {
  Vec2 vertex;                        // refined vertex, or the start point when not Refined
  SilhouetteCornerStatus status = SilhouetteCornerStatus::Disabled;
  double angle_deg = 0.0;             // interior angle of the wedge
  double contrast_sigma = 0.0;        // mean |P - B| on the edges / sigma_n
  double residual_sigma = 0.0;        // residual RMS / sigma_n
  double vertex_std_px = 0.0;         // larger axis standard deviation
  double normal_rad[2] = {0.0, 0.0};  // the edges' inward normals (image angles), when a fit ran
  double blur_px = 0.0;
  double run_px[2] = {0.0, 0.0};      // each edge's straight run (silhouette_edge_run.h); 0 = disk fit
};

// `grey` and `background` CV_8UC1 of the same size; the vertex must lie within `window_half_px` of
// `start` per axis (the MF's window, 4.2.1); `noise_sigma` of one frame; `start_is_corner`: the
// start point is a refined corner (max_vertex_std_px applies), not a click (..._click_px).
// `guide`: the same MF's Refined fit in the other view. Its edge directions and blur are then
// kept (the views, ~8 deg apart, see a silhouette's edges at the same image angles to ~1-2 deg:
// fender seed 1-2 interior angles differ by 0.1-2.5 deg), leaving the vertex and the panel's
// shading to fit: a corner too faint for the full fit in this view can still be placed.
// `guide_fixes_edges` false: the guide's edges only seed the fit (in place of the seed grid's 16
// directions, most of a fit's cost), and the fit refines them with the vertex.
SilhouetteCornerResult refineSilhouetteCorner(const cv::Mat& grey, const cv::Mat& background, const Vec2& start,
                                              double window_half_px, double noise_sigma,
                                              const SilhouetteCornerOptions& options, bool start_is_corner = true,
                                              const SilhouetteCornerResult* guide = nullptr,
                                              bool guide_fixes_edges = true);

}  // namespace pm
