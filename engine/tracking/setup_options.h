#pragma once
// Every threshold of panel-type set-up (thesis 4.2.1, 4.2.3, 4.2.4, 5.4.3.1), object detection
// (4.2.4) and re-initialization (4.2.2, 5.4.3.2), as a named field with its thesis section.
// A panel type's configuration (panel_type_config.h) can set any of them.

#include "engine/tracking/hole_centre_refinement.h"
#include "engine/tracking/initialization_data.h"
#include "engine/tracking/silhouette_corner_refinement.h"
#include "engine/tracking/setup_quality.h"
#include "engine/tracking/silhouette_edge_run.h"

namespace pm {

// Edge-intersection refinement of a cornerSubPix corner: OUR ADDITION beyond thesis 4.2.1.
// cornerSubPix weights every gradient of its window, so the blurred junction at the vertex and
// a third region meeting there (the mitre crease of a bevelled flange: skin, two sloping bands)
// pull it 0.2-0.9 px off the vertex, and LK keeps that offset for the whole track. Here the
// straight edges meeting at the corner are fitted to sub-pixel gradient-magnitude maxima on
// their arms away from the vertex and intersected (corner_edge_refinement.h). Any two edges
// through the vertex (two arms, or an arm and the crease) give the vertex.
struct CornerEdgeOptions {
  // Off by default: the bias goes (door 0.52 -> 0.25 px mean noise-free), but what remains is a
  // random error independent per view (~0.3 px at sigma 2 noise), which does not cancel in the
  // disparity as cornerSubPix's common bias does (door-clean seed 1 tracked Z 4.6 -> 13 mm; see
  // shareEdgeCorrection in mf_refinement.h), and the fender gets slightly worse (docs/estimator.md).
  bool enabled = false;
  // Edgels are taken in an annulus around the current estimate. Outer radius: as long as the
  // arms allow, since the lines are extrapolated to the vertex (their noise there grows with
  // 1/length^1.5), but below the 15.5 px diagonal of the 3 cm bevel band at 3.1 m (11 px): the
  // mitre crease ends at the band's inner corner, where other edges begin.
  double outer_radius_px = 12.0;
  // Inner radius: the vertex pixel itself, whose gradient belongs to no single edge.
  double inner_radius_px = 1.5;
  // Each line is fitted only to edgels at least this far from every other line through the
  // corner: two blurred edge profiles (image blur 0.7 px, 3x3 Sobel: ~0.9 px together) closer
  // than ~3 sigma bend each other's gradient ridge (by ~0.05 px at 2.5 px, 0.25 px at 1.8 px).
  double separation_px = 2.5;
  // Final position of each line from a blurred-step model fitted to the intensities of its strip
  // (this half width across: +-3 sigma of the blur plus a pixel, so both plateaus are seen).
  bool step_model = true;
  double strip_half_px = 3.0;   // the step model's strip, half width across the line
  // Edgel = local maximum of the Sobel gradient magnitude along its gradient direction, at least
  // this many grey levels per px (4.6x the 0.87 grey/px noise of the normalised Sobel on sigma 2
  // pixel noise) and this fraction of the annulus' strongest gradient (drops weak clutter).
  double min_gradient = 4.0;
  double min_gradient_ratio = 0.25;  // an edgel's fraction of the annulus' strongest gradient
  // A line's inliers: within this distance (~4x the 0.1-0.15 px edgel scatter at sigma 2 noise)
  // and with gradient directions within this angle of the line's normal (same polarity).
  double inlier_px = 0.5;
  double orientation_tol_deg = 20.0;  // an inlier's gradient direction vs the line's normal
  // A line needs this many inlier edgels spread over this length along it (one pixel each:
  // a 3-px arc of a small hole is not taken for a straight edge).
  int min_edgels = 5;
  double min_span_px = 4.0;  // the line's inliers must spread over this length
  // Both lines must pass within this distance of the cornerSubPix point: cornerSubPix stays
  // within ~1 px of a true vertex (its worst bias on synthetic wedges and on the door, 0.9 px).
  double max_line_offset_px = 2.0;
  // Below this angle between the two lines a normal error e moves the intersection by
  // e / sin(angle) (x2 at 30 deg); such corners keep cornerSubPix.
  double min_angle_deg = 30.0;
  // The intersection replaces cornerSubPix only within this distance of it (else: another
  // structure's edges were fitted).
  double max_shift_px = 1.5;
  // Each edge must end at the intersection: at most this fraction of its edgels may lie beyond
  // it (noise and the separation zone allow a few; a line through a T-junction has ~half).
  double max_through_fraction = 0.2;
  // Long arms (our addition; 0 = off): each of the two edges' step model is fitted over its
  // whole straight arm, not only the annulus. The edge is traced beyond its annulus inliers
  // (gradient ridge of its polarity within inlier_px of the line) up to this distance from the
  // corner, and the plateaus may then drift linearly along it (skin shading, a lamp's fall-off).
  // Why: on the door's bevel corners the annulus sees ~10 px of arm next to the crease and the
  // blurred junction, where the ridge is pulled toward the skin; that tilts the fit by 2-3 deg
  // and moves the intersection by 0.2-0.3 px noise-free. An endpoint's error falls with the
  // support length^1.5, so as long as the edge runs straight (the window flanges: 90-200 px).
  // Used by StereoCornerOptions (60 px); 0 here keeps the plain annulus fit.
  double arm_length_px = 0.0;
  // The traced ridge must keep this fraction of the inliers' mean gradient magnitude (an edge
  // whose contrast halves has met another region: the crease's end at the band's inner corner).
  double arm_min_gradient_ratio = 0.5;
  // Pixels of the trace without a ridge tolerated (noise dips one or two samples at sigma 2).
  double arm_max_gap_px = 2.0;
  // Re-centre the annulus on the intersection and fit again (the first annulus is centred on
  // the biased cornerSubPix point).
  int iterations = 2;
};

// Parametric corner-model fit (OUR ADDITION beyond thesis 4.2.1; Rohr 1992, "Recognizing corners
// by fitting parametric models", IJCV 9(3)): under defocus blur the Shi-Tomasi response maximum and
// cornerSubPix both move along a wedge's bisector into the wedge, by several px for the door's
// acute low-contrast wedges at blur sigma 2-3 px (door-clean blur 2: set-up errors up to 6-7 px).
// Here an ideal wedge (corner point, two edge directions, grey inside and outside) convolved with
// a Gaussian of unknown sigma is fitted to the pixels around the cornerSubPix point by
// Levenberg-Marquardt; its corner replaces cornerSubPix only when the fit is consistent with the
// image noise and stays in the MF's window (corner_model_fit.h).
struct CornerModelOptions {
  // On by default at set-up (blurred optics: see min_sigma_px, which keeps sharp corners on
  // cornerSubPix); off at re-initialization for its cost (ReinitializationOptions::refinement)
  // unless the set-up measured blurred optics (ReinitializationOptions::corner_model_when_blurred).
  bool enabled = true;
  // Fit only where the blur makes cornerSubPix's bias large: the fit measures the blur, and the
  // model's corner replaces cornerSubPix only when the fitted sigma is at least this. Below it
  // (the simulator's sharp optics 0.7 px fit as 0.6-1.0 px with the pixel box; blur 1 as
  // 0.95-1.4 px) cornerSubPix stays within ~1 px of the door's vertices with a bias common to
  // both views that cancels in the disparity, while the model's smaller error is independent per
  // view (door-clean blur 1: set-up disparity error 0.36 -> 0.74 px with the model from sigma
  // 1.2). At blur 2 (fitted 1.7-2.6 px) cornerSubPix is 2-6 px off.
  double min_sigma_px = 1.5;
  // Pixels within this radius of the cornerSubPix point are fitted: 3 sigma of blur 2 plus a pixel
  // on each side of the wedge's edges, and below the 11 px width of the door's 3 cm bevel band at
  // 3.1 m, where the next edges begin.
  double radius_px = 7.0;
  // A fit with a wider blur is repeated once on a disk of 3 sigma + 1.5 px, at most this radius
  // (blur 3: 10.5 px), within the door's bevel band diagonal (15.5 px).
  double max_radius_px = 10.5;
  // The edge directions and grey levels start from the grey profile on a ring of this radius
  // around the start point (far enough from the blurred, shifted vertex to see both edges).
  double ring_radius_px = 5.0;
  // The fit also starts with the corner moved this far along the wedge's bisector both ways:
  // cornerSubPix lies up to ~3-6 px inside a blurred acute wedge, a click or the blurred tip's
  // corner beyond the vertex; the least-cost converged fit wins.
  double bisector_start_px = 3.0;
  int max_iterations = 40;       // Levenberg-Marquardt iterations per start (or converge_px)
  double converge_px = 1e-3;     // stop when the corner moves less than this per step
  // Accepted only when the residual RMS is at most this factor times the image noise (robust
  // estimate on the MFs' ROI, Immerkaer 1996): a wrong model (a bar end, a third region, another
  // edge in the disk) leaves a structured residual well above the noise; 1.5 leaves room for the
  // model's approximation of the pixel box and 8-bit quantisation, and for sigma misestimation.
  double max_residual_ratio = 1.5;
  // Noise floor (grey levels): 8-bit quantisation (0.29) and the Gaussian's approximation of the
  // optics' pixel-box integration leave ~0.5 grey levels on a noise-free wedge.
  double min_noise_grey = 1.0;
  // The wedge's contrast must be at least this many noise sigmas (a 15-grey-level door MF at
  // sigma 2 noise is 7.5): below it the corner's position is not determined.
  double min_contrast_ratio = 4.0;
  // Opening angles outside this range are no wedge (a straight edge at 180 deg, a sliver).
  double min_opening_deg = 25.0;
  double max_opening_deg = 165.0;  // a wider opening is a straight edge, no wedge
  // The fitted blur must stay in the simulator's range 0..3 px plus margin (pixel box, optics).
  double max_sigma_px = 4.5;
  // The model's corner may move at most this far from the cornerSubPix point (inside the fitted
  // disk, so that data on both edges supports it); it must also lie in the MF's window.
  double max_shift_px = 6.0;
  // A fit from the cornerSubPix point that is too far, finds no wedge or does not converge is
  // tried once from the MF's window centre (the click or prediction) when cornerSubPix moved more
  // than this from it (mf_refinement.cpp): under blur 2 cornerSubPix slid 8 px along a wedge's
  // bisector, beyond max_shift_px. One pixel: below it the second start is the same start.
  double retry_from_window_centre_px = 1.0;
  // Stereo pairing (keepCornerModelInBothViews, mf_refinement.h): a view whose model was accepted
  // goes back to its cornerSubPix point for the other view's sake only when that point is within
  // this distance of the model's corner: a common cornerSubPix bias is at most ~0.9 px on the
  // door's sharp corners (CornerEdgeOptions::max_line_offset_px); a larger gap is cornerSubPix
  // sliding into a blurred wedge, which the other view need not share.
  double unpaired_max_shift_px = 1.0;
  // Three-sector junction (Rohr 1992 models junctions as superpositions of wedges): a mitred
  // bevel corner is skin plus two sloping facets meeting at the vertex, each facet its own grey.
  // The wedge fit takes the facet of less contrast for skin; a few grey levels of facet contrast
  // under blur 2 pull its corner ~1 px off (door, noise-free blur 2: MFs 1, 3, 5, 7 at 1.0-1.1 px
  // with sigma fitted 2.4 instead of 2.0). After the wedge fit a junction (the second sector on
  // either side of the wedge, one extra edge and one extra grey) is fitted on the same pixels.
  bool junction = true;
  // It replaces the wedge only when its cost is lower by at least this many noise variances:
  // two extra parameters fitted to pure noise lower the cost by ~2 sigma^2 (chi-square with 2
  // degrees of freedom); 10 sigma^2 is beyond its 99.3 % quantile.
  double junction_min_cost_drop = 10.0;
  // Each sector's opening is at least this (a narrower sector is a line, not a region).
  double junction_min_sector_deg = 10.0;
  // Bevel: the facets of a bevelled band end at inner edges parallel to the outer ones, meeting
  // on the mitre (the door's window bands are 11 px wide at 3.1 m, the handle pocket's 4.4 px):
  // under blur 3 the fitted disk (10.5 px) reaches them and the junction's facets are no longer
  // uniform. After an accepted junction the inner corner (distance along the mitre) and the
  // inner floor's grey are fitted too, kept by the same cost test.
  bool bevel = true;
  // The inner corner is at least this far along the mitre: a narrower band is a line.
  double bevel_min_inner_px = 1.5;
  // Stereo pairing of the model's corners (pairCornerModels, stereo_corner_model_pairing.h; at
  // set-up, and at re-initialization where the model is on there): the disparity of an MF accepted in both views comes from registering its neighbourhood between the
  // views, and an MF accepted in one view only takes that view's corner registered into the other.
  // A registration counts only when it ends within this distance of its start (0: no pairing).
  // The two views' model corners (the start of the first) disagree by up to ~2 x the fits' error
  // of 1-2 px at blur 3, and the transfer's start inherits the accepting view's move from its
  // cornerSubPix point, up to max_shift_px (door blur 3 seed 1 MF 1: start 5.7 px off, the
  // registration ended 1.4 px from the vertex); farther, the registration has left the fitted disk
  // and may have locked onto another structure.
  double pair_max_move_px = 6.0;
};

// Shi-Tomasi refinement of approximate MF positions inside a ROI around them (4.2.1).
struct MfRefinementOptions {
  double quality_level = 0.02;  // T_Shi_Tomasi, relative to the ROI's strongest corner (4.2.1)
  double min_distance_px = 9.0; // minimum distance between returned corners (4.2.1)
  int roi_reserve_px = 20;      // reserve r around the MFs' bounding box, clipped to image (4.2.1)
  int window_px = 9;            // a corner refines an MF when inside its 9x9 window (4.2.1)
  // Of the corners inside an MF's window, the nearest one whose Shi-Tomasi response is at least
  // this fraction of the window's strongest is taken (our addition; 0: the nearest, whatever its
  // response). The window gives the engineer's click room because it "may not pinpoint exactly
  // the location of the strong features" (4.2.1), so the MF is the window's strong corner: a
  // tenth of its response is under a third of its gradient contrast, the level of a noise blob
  // that passes T_Shi_Tomasi (relative to the whole ROI). Door, blur.sigma 1.2, seed 58, CamL
  // MF 9: the corner 3 px from the truth (response 0.95 of the ROI's strongest) lost to a noise
  // corner 0.9 px nearer the click (0.047), 8.4 px from the truth, 73 mm of depth error.
  double min_window_response_ratio = 0.1;
  int block_size = 3;           // Shi-Tomasi covariation block (OpenCV default, [21])
  int max_corners = 500;        // upper bound for the ROI's corner list (enough for 6-12 MFs)
  int subpix_half_window = 4;   // cv::cornerSubPix half window: 9x9, the MF window of 4.2.1
  // cv::cornerSubPix termination (not in the thesis): this many iterations, or a step below
  // subpix_epsilon.
  int subpix_max_iterations = 40;
  double subpix_epsilon = 0.01;  // px
  CornerModelOptions corner_model;      // after cornerSubPix; our addition (see above)
  CornerEdgeOptions edge_intersection;  // after cornerSubPix; our addition (see above)
  // Round-hole MFs: a fitted disk centre replaces the corner when the patch is a disk (our
  // addition; hole_centre_refinement.h).
  HoleCentreOptions hole_centre;
};

// Stereo-consistent corner refinement (our addition beyond 4.2.1 / 5.4.3.1;
// stereo_corner_refinement.h). Measured on the door (refined from the truth over a whole
// travel): cornerSubPix errs by 0.55 px per view and its disparity by 0.26 px RMS (0.15 px of it
// view-dependent bias even without noise: the verged views see the sloping bands and the mitre
// crease foreshortened differently, so the bias does not fully cancel); per-view edge
// intersection halves the 2D error but its independent per-view errors raise the disparity's to
// 0.3-0.39 px (door-clean Z 4.6 -> 13 mm). Here the two per-view edge corners are averaged
// through a disparity measured by registering CamL's MF neighbourhood into CamR: 0.29/0.34 px
// per view and 0.18 px of disparity error (seeds 1 and 2).
struct StereoCornerOptions {
  // On by default (set-up and re-initialization; docs/estimator.md): door-clean seeds 1-5
  // tracked 2D RMSE 0.50-0.60 -> 0.29-0.33 px, re-initialization over the arrival grid worst
  // 0.66 -> 0.47 px RMS, with the disparity mixed as below (corner_disparity_weight) so that
  // the depth keeps cornerSubPix's at the set-up pose. Enable it in set-up AND
  // re-initialization together: set-up alone mixes unbiased init MFs with cornerSubPix-biased
  // re-initialized ones (door-clean Z 4.6 -> 7.6 mm).
  bool enabled = true;
  // Per-view corners: the edge intersection with long arms (CornerEdgeOptions::arm_length_px;
  // `enabled` is implied). 60 px: measured 0.33 px per view at 24 and 40 px, 0.32 at 60 (door,
  // seed 1, noise); the trace stops earlier where the ridge ends (the crease at the band's inner
  // corner, 15 px), so only straight runs are used.
  CornerEdgeOptions edges{.enabled = true, .arm_length_px = 60.0};
  // Registration window: 9x9, the MF window of 4.2.1 (the thesis' 7x7 LK window + 1 px each
  // side). Larger windows take in the sloping band's inner edge and crease, whose disparity
  // differs from the vertex's by up to 0.45 px (8.4 mm deeper), and bias the disparity
  // (measured 0.18 px RMS at 9, 0.19 at 15, 0.21 at 21).
  int lk_window_px = 9;
  int lk_max_iterations = 50;  // one pyramid level (no pyramid): iterations to reach lk_epsilon
  double lk_epsilon = 0.001;  // px: the registration is the disparity, converge well below 0.1 px
  // The registered disparity may differ from the per-view corners' by at most this much, else
  // the per-view corners stay (a wrong registration, or a different corner picked in a view):
  // both per-view corners are within ~1 px of the vertex (cornerSubPix's worst door bias 0.9 px).
  double max_disagreement_px = 1.0;
  // The disparity given to both views: this weight on cornerSubPix's (the incoming points'),
  // the rest on the registration's. Both are biased per MF and pose by the rendering of the
  // recess (noise-free door, whole travel: 0.145 px RMS each, with different per-MF patterns;
  // registering without the recess wedge did not change it) and the registration is less noisy
  // (sigma 2 noise: 0.17-0.18 vs 0.25-0.27 px RMS over the travel, door-clean seeds 1-4). The
  // mean: 0.18-0.20 px over the travel and, at the set-up pose, cornerSubPix's smaller bias
  // (noise-free frame 10: 0.13 vs 0.17 px RMS over the 10 MFs). 0 = the registration alone.
  double corner_disparity_weight = 0.5;
  // Under heavy sensor noise (our addition; stereo_corner_noise.h): the two figures above hold
  // for the noise they were measured at; above noise_reference_sigma_grey, measured around the
  // MFs of the frames being refined (RMS of the views, noise_roi_margin_px around their bounding
  // box), with r = measured / noise_reference_sigma_grey, max_disagreement_px is multiplied by r
  // and corner_disparity_weight divided by r^2. Why: cornerSubPix fits each view alone over the
  // few strong-gradient pixels of a 9x9 window, so its disparity (the difference of two
  // independent errors) grows with the noise, while the registration takes all 81 pixels of both
  // views at once and stays dominated by the rendering's bias (the measurements above: noise-free
  // 0.145 px each; sigma 2 registration 0.17-0.18, cornerSubPix 0.25-0.27 px). Measured at
  // sigma 6 (door-clean seeds 21, 23: per-view corners vs registration, x-disparity error against
  // truth): cornerSubPix 0.1-2.3 px, the registration <= 0.33 px on every MF; the disagreement
  // of 1.6-2.9 px sent 4 MFs of seed 21 back to the per-view corners (Z 26-43 mm). An inverse-
  // variance weight falls as 1/sigma^2 where one estimate's noise term dominates; the disagreement
  // limit scales like the tracking tolerances (ImageNoiseOptions, tracking_options.h). At or below
  // the reference (every sigma-2 render: 1.96-2.20 grey) nothing changes. 0 = never scaled.
  double noise_reference_sigma_grey = 2.5;  // = ImageNoiseOptions::thresholds_sigma_grey
  int noise_roi_margin_px = 24;             // = ImageNoiseOptions::roi_margin_px: the panel, not the background
};

// A CamR corner refined around the coarse gate's prediction (5.4.3.1: a corrected or replenished
// MF takes the winning pair's position, CamL's topology carried across by the winners' disparity)
// is no measurement of the MF: the disparity varies over the panel (door: ~5 px between its
// sides, so door MF 1 is `corrected` on every render), and under heavy noise the Shi-Tomasi
// corner nearest the prediction can be another feature (v-door-all-noise4 seed 22, MF 1: a noise
// corner on the window band's top edge 10.7 px from the vertex, Z -183 mm). The stereo corner
// step's registration (stereo_corner_refinement.h) does measure where CamL's MF is in CamR; when
// it lands outside the window the predicted corner was refined in, CamR is measured again there
// (gate_prediction_remeasure.h; our addition, set-up only; events `gate_prediction_remeasured`
// and, when a check fails, `gate_prediction_kept`).
struct GatePredictionRemeasureOptions {
  // On by default: it changes nothing where the registration confirms the predicted corner (the
  // set-ups of every scenario on seeds 1-3 are byte-identical) and only fires on a wrong one.
  bool enabled = true;
  // The registration must land farther than this from the predicted CamR corner: half the 9x9 MF
  // window (4.2.1, MfRefinementOptions::window_px), i.e. on another feature than the one the
  // prediction refined to. Closer, the two are the same corner and the gap is the per-view bias
  // the stereo corner step's max_disagreement_px (1 px) stands for.
  double min_disagreement_px = 4.5;
};

// The coarse gate's prediction in its stereo use at set-up (stereo_gate_prediction.h; our
// addition to 5.4.3.1, set-up only: re-initialization's frame-to-frame gate keeps the thesis'
// translation). The thesis carries the winning MF's disparity to every MF; on the verged rig the
// door's disparities spread by ~6 px, beyond the 3.5 px acceptance radius, so correct matches
// were replaced. With the rig known, the prediction is on the CamL MF's epipolar line at the
// depth of a plane through the winning pair and the matches it accepts, clamped to their depth
// range; the acceptance radius (CoarseGateOptions) is unchanged.
struct StereoGatePredictionOptions {
  bool epipolar_plane = true;  // on CamL's epipolar line at the plane's depth; false: the thesis' translation (Fig. 5.11)
  // The plane is fitted only when the anchors spread in 2D: their smallest principal standard
  // deviation in CamL must be at least this fraction of the MF pattern's largest. Extrapolating
  // a plane k times beyond its anchors' spread multiplies their disparity error (LK, ~0.3 px) by
  // about k; 0.25 bounds that to ~1.2 px across the pattern, a third of the acceptance radius.
  // Fewer or collinear anchors: their mean inverse depth (still on the epipolar line).
  double min_plane_spread_ratio = 0.25;
  // A match the gate accepted anchors the plane only within this distance of CamL's epipolar
  // line (ideal pixels, CamR): a correct LK match of a refined CamL MF lies well within 1 px of
  // it (the calibration is known; the same bound as stereo_restore_epipolar_px), while the
  // acceptance box admits matches up to 3.5 px off, e.g. an unrefined click's LK match.
  double anchor_epipolar_px = 1.0;
};

// Pyramidal LK (Bouguet) as used between stereo views at set-up (4.2.1).
struct LkOptions {
  int pyramid_levels = 7;       // "a depth of 7 is selected for the image pyramids" (4.2.1)
  int window_px = 7;            // 7x7 search window (4.2.1)
  // T_residual_LK (4.2.1). Our residual is the SUM of absolute intensity differences over the
  // window (OpenCV's per-pixel mean L1 error times the window area): 350 over 7x7 = 7.1 grey
  // levels per pixel, ~3x the mean |difference| of two sigma-2 noisy views of the same patch.
  double residual_max = 350.0;
  int max_iterations = 30;      // per level (OpenCV default; not in the thesis)
  double epsilon = 0.01;        // px, per-level convergence (OpenCV default; not in the thesis)
};

// Coarse-level validation gate (Fig. 5.3) as used at initialization and re-initialization
// (5.4.3.1: +-4, +-4, +-2 px).
struct CoarseGateOptions {
  double distance_tol_px = 4.0;  // |d_ij - D_ij| (buffer of 2D distances)
  double relative_tol_px = 4.0;  // |delta_ij - Delta_ij| per axis (buffer of relative distances)
  double flow_tol_px = 2.0;      // |v_i - v_j| per axis (flow of the two MFs)
  // An LK match replaces the winning-pair estimate when within this radius of it: the 7x7
  // window of 5.4.3.1, half width 3.5 px.
  double accept_radius_px = 3.5;
};

// Binary signature patches (4.2.4).
struct SignaturePatchOptions {
  int patch_px = 21;            // 21x21 patch centred on each MF, clipped to the image (4.2.4)
  double bdiff_ratio = 0.15;    // T_bdiff: |I - B| / max|I - B| >= 0.15 -> 1 (4.2.4)
  // Where max|I - B| is taken. The thesis takes it over the whole difference image; "mf_roi"
  // (false here) would make it insensitive to occluders far from the panel.
  bool max_over_mf_roi = false;
  // Floor of the binarization threshold in grey levels (our addition): with no part in view the
  // maximum difference is noise, and 0.15 of it would mark half the noise pixels as "occupied".
  // 10 = 3.5 sigma of the difference of two sigma-2 noisy frames.
  double min_threshold_grey = 10.0;
};

struct SetupOptions {
  MfRefinementOptions refinement;  // CamL and CamR (4.2.1)
  LkOptions stereo_lk;             // CamL -> CamR correspondences (4.2.1)
  CoarseGateOptions gate;          // 5.4.3.1
  SignaturePatchOptions patch;     // 4.2.4
  int sampson_iterations = 2;      // Sampson's first-order correction, applied twice (5.4.3.1)
  StereoCornerOptions stereo_corner;  // before Sampson (our addition, see above)
  // Our addition: the gate predicts a moved CamR MF from CamL's topology, which differs from
  // CamR's by the spread of disparities over the panel. When the predicted position has no corner
  // in its window but the MF's own LK match refines to one lying within this distance of the CamL
  // MF's epipolar line (F from the calibration, ideal pixels), the LK match is kept. 0 = off.
  double stereo_restore_epipolar_px = 1.0;
  // Our addition: a CamR corner refined around the gate's prediction is measured again where the
  // stereo registration finds CamL's MF (see above); the re-measured corner must lie within
  // stereo_restore_epipolar_px of CamL's epipolar line (the same test as the LK restore's).
  GatePredictionRemeasureOptions gate_prediction_remeasure;
  StereoGatePredictionOptions stereo_gate_prediction;  // the gate's CamR prediction (above)
  // Our addition: MFs on the panel's silhouette are refined against the background frame, in
  // both views after the steps above (silhouette_corner_refinement.h).
  SilhouetteCornerOptions silhouette;
  // Our addition: a silhouette MF that the disk fit leaves unrefined in a view is placed from its
  // two edges' straight runs (silhouette_edge_run.h), seeded by either view's disk fit.
  SilhouetteEdgeRunOptions silhouette_run;
  SetupQualityOptions quality;  // our addition: the set-up reports its noise and weak MFs (setup_quality.h)
};

// Detection's arrival rule: the closest-approach prediction (ArrivalTrajectory, our addition).
struct ArrivalTrajectoryOptions {
  // Per frame and view, the matched MFs must agree on one affine image motion of the MF pattern
  // (consensus of 3-MF samples): the door's recess pattern repeats, so an MF whose true place is
  // outside the search window or hidden often matches a look-alike 23 px off diagonally at ZNCC
  // 0.9+, while the true matches agree within a pixel (integer peaks, +-0.5 px each).
  double consensus_inlier_px = 2.0;
  // The affine change of the MF pattern a real arrival shows is bounded by the range the thesis
  // claims for re-initialization: theta_Y = 30 deg foreshortens by cos 30 = 0.87, dz = +-45 cm at
  // 3.1 m scales by 0.87..1.17; a singular value of (I + A) outside [1/1.25, 1.25] is a look-alike.
  double consensus_max_scale = 1.25;
  // Over-determined: more MFs than the 3 of a sample (4 of 10 look-alikes rarely agree by chance).
  int consensus_min_mfs = 4;
  // Rigid consensus (our addition, issue 5; mf_pattern_pose.h), used when the detector knows the
  // stereo rig: a turned or depth-shifted arrival deforms the MF pattern projectively, and a
  // curved panel adds depth parallax, which an affine motion does not model (turned fender,
  // 15 deg: at most 4 of 10 MFs agree within 2 px even on truth). The affine sample that most
  // matched MFs agree with within consensus_seed_px seeds a rigid motion of the set-up's 3D MFs,
  // refitted to the MFs within consensus_inlier_px of its projection; it replaces the affine
  // consensus when more MFs agree with it. A straight arrival's affine consensus is kept as is.
  bool rigid_consensus = true;
  // The affine model's own error on a rigid panel within the thesis' re-initialization range
  // (4.2.2: theta_Y +-30 deg, dz +-45 cm), from truth: <= 6.8 px (fender, 15 deg, -20 cm, conveyor
  // at 10 deg), 6.2 px (fender, 30 deg, +40 cm), 2.9 px (door, 15 deg, 20 cm); plus the 2 px of
  // integer peaks. Still far below the 23 px of the door's look-alike recesses.
  double consensus_seed_px = 8.0;
  // A rigid consensus must be a pose change re-initialization can register (4.2.2): a rotation
  // within 30 deg plus 10 deg for the sled's tilt, a depth shift within 45 cm plus 15 cm.
  double rigid_max_rotation_deg = 40.0;
  double rigid_max_depth_shift_m = 0.6;  // |translation| of the MFs' centroid along the optical axis
  // A view whose frames had a rigid consensus is not affine-deformed: its trajectory models each
  // MF's own constant offset from its init position (c_i + b t; constant because the panel only
  // translates while it crosses the window), MFs never seen taking the consensus' projection.
  bool per_mf_deformation = true;
  // Residual scale floor, px: the offsets are integer ZNCC peaks (uniform quantization, 0.29 px
  // per axis) and a robust scale from few residuals can collapse to 0.
  double min_sigma_px = 0.5;
  // Observations farther than this many robust sigmas from the fit are outliers (an MF matched to
  // a look-alike corner for a frame, an occluder edge): sqrt(chi2_2(0.99)) = 3.03.
  double outlier_sigmas = 3.03;
  // The velocity of a view counts as measured when it exceeds this many of its standard errors
  // (two-sided 99.7%); below it the trajectory is noise and no closest approach is predicted.
  double min_velocity_sigmas = 3.0;
  // "Within one frame" of the closest approach: the predicted time must be known to half a frame
  // period (one standard error) before the nearest frame fires...
  double max_sigma_periods = 0.5;
  // ...unless the minimum is past by this many standard errors (99.9% one-sided).
  double passed_sigmas = 3.0;
  // Computation bound (detection <= 1 ms per frame pair): only the latest frames are fitted. At
  // 30 Hz and 1.5 cm/s (0.19 px/frame) 128 frames still span 24 px of the approach.
  int max_frames = 128;
};

struct DetectionOptions {
  SignaturePatchOptions patch;     // must equal the set-up's (the stored patches' threshold)
  double similarity_min = 0.5;     // T_ratio: MF counts when 1 - d_H / A_patch >= 0.5 (4.2.4)
  View arrival_camera = View::Left;  // processed first; the other view only once it is full (4.2.4)
  int required_mfs = -1;           // confidence needed per camera; -1 = N_MF (4.2.4)
  // Per-MF threshold (our addition): T_ratio = 0.5 localizes a patch split by one straight edge
  // to +-10.5 px (21 px x 10.5 px = half the area), but a corner-quadrant or uniform patch
  // reaches 0.5 much farther away, so detection fired early. Each MF's threshold is therefore
  // raised to the similarity its own init patch keeps when the init mask is displaced by this
  // tolerance in x or y (never below T_ratio, never above the cap). 0 = the thesis' fixed T_ratio.
  double localization_tolerance_px = 10.0;  // issue 5: "every MF within 10 px"
  double max_similarity_threshold = 0.95;   // leaves room for ~5% noise-flipped pixels
  // Arrival rule (our addition, issue 5). A panel that arrives turned or closer than at set-up
  // never brings every MF within the tolerance, and its binary signatures change with its
  // shading (door-rotated, 15 deg / 20 cm: MF 1's patch similarity falls from 0.93 to 0.07 as
  // the panel turns, and no per-MF threshold set is ever reached in CamL), while the thesis'
  // T_ratio alone fires ~4 frames early on a straight arrival. So when the signatures do not
  // fire, the panel's offset from its init pose is measured: each MF's init neighbourhood is
  // found by ZNCC within +-arrival_search_px of its init position (per view, median displacement
  // of the matched MFs). A full signature set counts only when that offset is within the
  // tolerance (a lighting change saturates |I - B| and fills the signatures anywhere).
  // The part "has arrived" at its closest approach to the init pose: the frame nearest the
  // minimum of the worst-MF offset predicted from the per-MF offsets of the frames it has been
  // present in (ArrivalTrajectory: a steady conveyor makes them linear in time, so the minimum
  // is predicted at any frame rate instead of being recognized some frames after it passed).
  // Re-initialization (4.2.2) then registers the actual pose, which it does for theta_Y +-30 deg
  // and dz +-45 cm.
  bool arrival_rule = true;
  // The MFs' offset at the closest approach of a turned / shifted arrival: theta_Y = 30 deg
  // foreshortens a 300 px MF spread by 13% (+-20 px at its ends), dz = 45 cm scales it by 15%.
  // Both at once, the corner of the range (fender, 30 deg, +40 cm): the worst MF is 35 px off at
  // the closest approach, the offsets span -35..+31 px, and +-32 px never held half of the MFs in
  // both views for two frames (never detected). 48 = that 35 px plus one 0.5 Hz frame of travel
  // (~11 px), so the frames either side of the minimum are measured too.
  int arrival_search_px = 48;
  // An MF is matched when its best ZNCC reaches the acceptance level of the thesis' variance-
  // normalized correlation (5.4.2.2, VncOptions::min_score). Measured on the simulator: a 21x21
  // MF neighbourhood finds 0.5-0.7 somewhere on a textureless panel (or background) within the
  // window before the panel has arrived, and 0.84-0.97 at its true place, turned 15 deg or not.
  double arrival_min_zncc = 0.8;
  // The 0.8 above was measured at the simulator's sensor noise, sigma = 2 grey levels. A true
  // match's expected ZNCC falls with noise: for a template of signal variance s^2 and noise sigma
  // in both frames it is s^2 / (s^2 + sigma^2). So each MF's acceptance level is arrival_min_zncc
  // scaled by that attenuation at the init frame's estimated noise (noise_estimate.h) relative to
  // the attenuation at this reference noise, never raised above arrival_min_zncc (look-alikes
  // lose correlation by the same factor). door-clean at noise sigma 6: the true matches' median
  // falls to 0.72-0.75 and the fixed 0.8 never fired. 0 = the fixed level.
  double arrival_reference_noise_grey = 2.0;
  // A view counts as "present" when at least this fraction of its MFs is matched. Not the 3 MFs
  // a pose needs: a look-alike recess pattern matched 4 of the door's 10 MFs at one wrong offset
  // (door-clean frame 6, 44 px before the init pose); the true pose has the majority, and while
  // an occluder hides more than half of the MFs re-initialization could not use the frame anyway.
  double arrival_min_matched_fraction = 0.5;
  ArrivalTrajectoryOptions trajectory;  // the arrival rule's closest-approach prediction (above)
};

struct ReinitializationOptions {
  // Registration of the stored init frames to the current ones (4.2.2). First pass: plain
  // pyramidal LK of every MF (thesis parameters); its results give a coarse alignment.
  LkOptions registration_lk;
  // Coarse alignment from the MF topology (our addition, issue 5): a homography init -> current
  // fitted by RANSAC to the first pass; the init frame is warped by it and LK is run again from
  // the warped frame, which removes the scale/foreshortening of theta_Y +-30 deg, dz +-45 cm
  // arrivals that plain 7x7 LK registration does not absorb.
  bool coarse_alignment = true;
  double alignment_inlier_px = 3.0;  // RANSAC reprojection threshold: a few px of LK error
  int alignment_min_inliers = 4;     // a homography needs 4 points; fewer -> affine, then none
  int alignment_iterations = 2;      // fit -> warp -> LK, repeated: the 2nd fit uses better matches
  double alignment_max_update_px = 10.0;  // a re-fit may move no MF prediction farther than this
  int alignment_margin_px = 40;      // warped region = MFs' box grown by this (LK pyramid context)
  // Before any LK: a coarse multi-scale search of the init frame's MF region in the current frame
  // (normalized cross-correlation at reduced resolution over scales x foreshortenings), because at
  // theta_Y = +-30 deg, dz = +-45 cm the MFs move ~50 px with ~17% scale change and a 7x7 LK
  // window no longer matches the init appearance (simulator: 0 of 10 MFs registered).
  bool coarse_search = true;
  double search_resolution = 0.25;   // image scale of the search (a 4x reduced pyramid level)
  double search_radius_px = 96.0;    // translation searched around the init position (full res)
  double search_scale_min = 0.82;    // image scales searched: dz in [-45, 45] cm at 3.1 m is
  double search_scale_max = 1.22;    // 0.87..1.17, plus margin
  int search_scale_steps = 6;        // scales sampled evenly over [min, max] (0.08 apart)
  double search_foreshortening_min = 0.84;  // cos(30 deg) = 0.87, plus margin
  int search_foreshortening_steps = 3;      // foreshortenings sampled evenly over [min, 1]
  int search_margin_px = 16;         // template = MFs' box grown by this (full res)
  // Occlusion-robust variant of that search (our addition, issue 5; mf_vote_search.h): each MF's
  // own patch votes with its clamped ZNCC map and the summed votes pick the alignment, so a robot
  // arm over part of the panel cannot pull it (door-robot: the whole-region correlation put every
  // MF 40-70 px off). Same scale/foreshortening grid, radius and resolution as above.
  bool vote_search = true;
  int vote_patch_px = 41;            // MF + its recess walls at 0.25 scale: a 10x10 template
  // Coarse to fine over the vote's translations (CPU budget, issue 5: re-init <= 30 ms): all
  // candidates at every 2nd offset (a 4x smaller search), then the 3 best at every offset within
  // +-2 of their coarse peak. An MF's ZNCC peak at 0.25 scale is a few px wide, so the lattice
  // still hits its flank; 3 candidates cover near ties between neighbouring scales. 1 = all.
  int vote_coarse_stride = 2;
  int vote_fine_candidates = 3;      // the best candidates refined at every offset
  // Then the search's affine is refined to a homography (the keystone of a turned panel) by
  // enhanced correlation (ECC, Evangelidis & Psarakis 2008) of the MF region at reduced resolution.
  bool ecc_refinement = true;
  double ecc_resolution = 0.5;       // image scale of the first ECC stage (after the 0.25 search)
  bool ecc_full_resolution = true;   // a second ECC stage at full resolution
  // cv::findTransformECC termination per stage (not tuned; OpenCV's defaults are 50 and 1e-3):
  // at most this many iterations, or a correlation increment below ecc_epsilon.
  int ecc_iterations = 60;
  double ecc_epsilon = 1e-5;         // ECC stops at a correlation increment below this
  // LK from the warped init frame: the residual motion after alignment is ~10 px at most, which 4
  // levels cover (the ROI-sized images are too small for 7).
  LkOptions refine_lk{.pyramid_levels = 4, .window_px = 7};
  // After the consensus path's Shi-Tomasi refinement, for MFs refined in both views: the set-up's
  // stereo-consistent corner refinement (StereoCornerOptions; the tracked MFs start here), with
  // one edge-fit pass instead of two (CornerEdgeOptions::iterations) for the 30 ms budget (issue
  // 5; bench_setup BM_Reinitialization variants 2 / 8 / 7: the second pass re-centres the annulus
  // on the first intersection, ~5 ms of CPU for the 20 MF views).
  StereoCornerOptions stereo_corner = [] {
    StereoCornerOptions s;
    s.edges.iterations = 1;
    return s;
  }();
  // Per-MF local search after the alignment (issue 5): one homography is 3-12 px off on the
  // curved skin, and LK from the warped frame fails where the recess shading changes with the
  // panel's angle. Each MF's init patch, warped by the homography, is found by ZNCC in a small
  // window of the current frame (normalization absorbs the shading's gain/offset); the corner
  // refinement below then takes the position from the CURRENT image, not from the template.
  bool local_search = true;
  int local_patch_px = 21;           // the MF's 21x21 neighbourhood (the 4.2.4 patch size)
  int local_radius_px = 12;          // covers the homography's 3-12 px error on the curved skin
  double local_min_zncc = 0.5;       // a weaker peak is no match (replenished by the gate)
  // ZNCC peaks within this of the best are ambiguous (a neighbouring corner of the same shape,
  // seen on the synthetic panel 17 px away at 0.976 vs 0.966): the nearest to the prediction wins.
  double local_ambiguity_zncc = 0.05;
  // A template flatter than this (grey-level std. dev.) cannot be correlated: the sensor
  // noise's sigma of ~2 grey levels (see LkOptions::residual_max).
  double local_min_contrast_grey = 2.0;
  // Optionally, CamR's search is restricted to a band around the epipolar line of the refined
  // CamL MF (F of the rig, ideal pixels; calibration + Shi-Tomasi error ~1 px, band twice it).
  // Off by default: on the simulator grid it never helped and it carries a wrong CamL MF into
  // CamR (theta_Y +30, dz 0: CamR 3.95 px RMS with the band, 0.56 without; docs/estimator.md).
  bool local_epipolar_band = false;
  double local_epipolar_band_px = 2.0;  // half width of that band, ideal px
  // Gate of the local matches (5.4.3.2 tolerances for the winning pair), but a match is kept
  // when within the search window of the winners' prediction: that prediction is the
  // homography's topology, itself up to local_radius_px off on the curved skin.
  CoarseGateOptions local_gate{.accept_radius_px = 12.0};
  CoarseGateOptions gate;            // same thresholds as 5.4.3.1 (5.4.3.2)
  // Rigid consensus of the local matches of BOTH views (our addition, issue 5; rigid_consensus.h)
  // in place of the per-view gate: the matches must be projections of one rigid motion of the
  // set-up's 3D MFs. It rejects matches that disagree (a neighbouring corner, an occluder), and
  // its motion predicts every MF for a second, narrow local search with the plane-induced warp;
  // an MF still unmatched there takes the motion's projection (event "predicted").
  bool rigid_consensus = true;
  // Inlier distance between a match and the motion's projection: the ZNCC match errs by up to
  // ~2 px before refinement, and a set-up depth error of ~20 mm (door-clean set-up: Z RMSE
  // ~9-14 mm) seen at theta_Y = 30 deg moves the projection by ~3.7 px.
  double consensus_inlier_px = 6.0;
  int consensus_min_inliers = 8;     // (MF, view) matches: the minimal triple's 6 and 2 more
  int consensus_search_radius_px = 6;  // the second local search: the inlier distance
  // Rounds of (local search around the motion's predictions, re-fit): the first motion, from
  // the coarse alignment's matches, can be several degrees off (an occluder pulled the alignment).
  int consensus_search_rounds = 2;
  // After refinement the motion is re-fitted to the refined positions with Cauchy weights of this
  // scale (~2 px: the registration's error before refinement), and a matched MF farther than
  // consensus_final_inlier_px from the re-fitted motion's projection is replaced by it.
  double consensus_robust_px = 2.0;
  double consensus_final_inlier_px = 4.0;  // farther from the re-fitted motion: replaced by it
  // A Shi-Tomasi corner may replace a registered position only within this distance of it (our
  // addition): the registration errs by <= ~2.5 px, and a corner farther away is a neighbouring
  // one (simulator theta_Y -30 deg: a recess-wall corner 6-7 px from the MF won the 9x9 window).
  double refinement_max_shift_px = 3.5;
  // How well the re-initialized pose is determined (our addition, issue 5): the largest 1-sigma
  // uncertainty of any MF's projection under the motion fitted to the MFs matched in BOTH views
  // (ReinitializationResult::stereo_pose_sigma_px). Single-view matches are left out because
  // nothing checks them: on door-all (seed 1, frame 9) an occluder hid 6 MFs in CamR, two wrong
  // CamL matches (ZNCC 0.56 and 0.62, on the occluder's edge) agreed with an 11 deg pose where the
  // truth is 4 deg, and the 4 MFs seen by both views, all in one column of the panel, could not
  // tell the two apart (the bas-relief ambiguity of a narrow cluster at 3 m).
  // Match noise: the refined re-init MFs' error on the arrival grid (<= 0.66 px RMS, issue 5).
  double match_sigma_px = 0.6;
  // A pose is poorly determined when some MF's prediction is uncertain by more than this: the
  // tracker's coarse supervision corrects an MF only within +-2 px (5.4.1), i.e. 2 sigma.
  double max_stereo_pose_sigma_px = 1.0;
  // Then the pipeline also re-initializes on the previous frame (the panel arriving, seen by the
  // detector) and, when that pose is better determined, tracks from it to the detection frame
  // (track_pipeline.h).
  bool previous_frame_fallback = true;
  // ... unless the MFs tracked from it miss this frame's own MFs matched in both views by more
  // than this: the coarse supervision's agreement tolerance (+-2 px, 5.4.1).
  double previous_frame_agreement_px = 2.0;
  // The tracker's start (TrackingStart::predicted_left/right): the MFs re-initialization did not
  // match but placed by its rigid motion (hidden ones) are not measurements, so they do not steer
  // the first frame's fine-supervision fit; the model re-projects them. Measured with the
  // reference correction on (tracking.reference): door-robot with a dropped frame (seed 4)
  // translation 3.95 -> 3.20 mm; door-all seeds 1-5, door-robot seeds 1-2 within +-0.2 mm of Z.
  // (Without the correction it was once seen to cost door-all seed 5 Z, 6.3 -> 10.9 mm; at
  // e64c424 with the correction off it is the other way round, 11.3 -> 5.4 mm.)
  bool start_fit_measured_only = true;
  // CamR guided by CamL (5.4.3.2): a CamR MF the gate did not keep is matched by stereo LK from
  // the refined current CamL MF (the set-up's 4.2.1 parameters), started at the gate's estimate.
  LkOptions stereo_lk;
  // Shi-Tomasi in the MFs' patches (4.2.2). Two set-up refinements are off here by default, for
  // the re-initialization budget of 30 ms (issue 5), and the set-up's MFs carry their correction
  // into tracking: the blur corner model costs ~1 ms per MF view (on only under blurred optics,
  // corner_model_when_blurred below); the round-hole centre fit (hole_centre_refinement.h) cost ~20 ms CPU
  // per re-initialization (bench_setup BM_Reinitialization variant 6 vs 2: 39.6 vs 19.0 ms median),
  // while the registration from the set-up's hole-centred patches already lands on the centres
  // (fender-people seeds 1/2 tracked: 2D max 2.98/4.68 px off, 3.15/4.82 on).
  MfRefinementOptions refinement = [] {
    MfRefinementOptions r;
    r.corner_model.enabled = false;
    r.hole_centre.enabled = false;
    return r;
  }();
  // The blur corner model at re-initialization under blurred optics (our addition): it is
  // switched on for a re-initialization when the set-up's measured blur (InitializationData::setup_blur_sigma_px,
  // optics_blur.h: the median fitted sigma of its corner-model fits) is at least
  // corner_model_min_setup_blur_px, and its corners are then paired across the views as at
  // set-up (refinement.corner_model.pair_max_move_px, stereo_corner_model_pairing.h;
  // keepCornerModelInBothViews). Why: thesis 4.2.2 re-refines "within the same refinement
  // technique presented in Section 4.2.1", and under blur the set-up's MFs are the model's corners
  // while cornerSubPix slides 2-6 px into a blurred wedge (door blur 2: tracked Z 21 mm against
  // the 10 mm bar; blur 3: 2D max 5.3 px).
  bool corner_model_when_blurred = true;
  // The set-up blur from which it is on: the model's own min_sigma_px (1.5 px), the fitted blur
  // from which the set-up puts the model's corner in place of cornerSubPix. A median at or above
  // it means at least half of the set-up's fitted corners are model corners; below it (the
  // default sharp optics fit 0.6-1.0 px, blur 1 0.95-1.4 px) the set-up's MFs are cornerSubPix
  // corners like re-initialization's, and re-initialization keeps its cost (~1 ms per MF view
  // for the model).
  double corner_model_min_setup_blur_px = 1.5;
  int sampson_iterations = 2;        // 5.4.3.2
  // Each MF refined as the set-up refined it (thesis 4.2.2: "within the same refinement technique
  // presented in Section 4.2.1"; InitializationData::mf_kind, mf_kind_refinement.h): the set-up's
  // hole MFs take the disk fit's centre and its silhouette MFs the vertex fitted against the
  // stored background, each only within refinement_max_shift_px of the registration; neither
  // takes the Shi-Tomasi corner nor the stereo corner refinement, as at set-up. An MF the
  // registration did not match is fitted from the rigid motion's projection, and an accepted fit
  // is a measurement (a model's acceptance test, not a patch correlation). Why: on the fender
  // (3 holes, 7 silhouette MFs) the nearest Shi-Tomasi corner of a hole is on its rim, 2.2-3.9 px
  // from the centre the registration had found within 0.4 px, and the ZNCC match of a
  // silhouette corner's init patch is pulled by its background; the motion re-fitted to those
  // put two unmatched silhouette MFs 2.3-3.5 px off (a fender turned 25 deg, door-rotated's path,
  // seed 12). The door's MFs are all corners: nothing changes there, nor its cost. Only the
  // set-up's hole / silhouette MFs are fitted (the hole test on every MF was the ~20 ms of
  // refinement.hole_centre, below): on the fender its 14 silhouette fits, each seeded by the
  // set-up's edges moved by the motion (InitializationData::silhouette_edges_*) or by CamL's fit,
  // raise re-initialization from ~20 to 38-47 ms of one core (above issue 5's 30 ms, which the
  // door meets); tracked 0.91/3.45 -> 0.29/0.83 px on that arrival.
  bool refine_by_setup_kind = true;
  HoleCentreOptions hole_centre;       // the set-up's hole MFs (the set-up's acceptance tests)
  SilhouetteCornerOptions silhouette;  // the set-up's silhouette MFs (the set-up's acceptance tests)
  // A silhouette MF whose vertex fit is not accepted takes the refined rigid motion's projection
  // instead of its registered position (event "not_refined"), unless that leaves fewer than
  // consensus_min_inliers matches to re-fit the motion. Why: half of its init patch is background
  // that moved against the panel, so the patch's ZNCC peak is not the vertex (turned fender,
  // seed 12: the two unrefined silhouette matches were 3.4 and 5.3 px off, every fitted one
  // within 0.4 px); a corner's or a hole's patch lies on the panel and keeps its match.
  bool unrefined_silhouette_from_motion = true;
  // Set-up depth carried through (our addition, issue 5; setup_depth_fusion.h): an MF matched in
  // both views is triangulated from its refined positions and fused with the set-up's 3D MF moved
  // by the re-initialization's rigid motion, each weighted by the information of its two image
  // observations; both views then take the fused point's projection. Why: the re-initialized MFs
  // fix the track's depth (the tracker keeps their disparity), and one re-initialization frame's
  // disparity errs like the set-up's (~0.2 px RMS, ~4 mm of Z), independently of it; two
  // independent estimates halve the variance. On a turned arrival the set-up point's uncertain
  // direction (its viewing ray at set-up) is turned away from the current one, so each estimate
  // fixes what the other does not.
  // Off by default: measured mixed (docs/estimator.md): on door-clean the re-initialization frame
  // is at the set-up pose, where both estimates share the rendering's per-MF disparity bias and
  // fusion changes nothing; elsewhere it helped some runs and hurt others (door-all seed 1 tracked
  // 2D 1.36 -> 0.93 px, seed 2 0.96 -> 1.07 px; door-robot seed 2 Z 4.6 -> 5.9 mm).
  bool setup_depth_fusion = false;
  // Per-view noise of the two estimates: measured MF errors vs truth on the door (door-clean
  // seeds 1-4): set-up and re-initialization corners both 0.3-0.35 px RMS per view. Equal
  // weights at an untilted arrival; their ratio matters, not their scale.
  double fusion_setup_sigma_px = 0.35;   // per-view noise of the set-up's corners
  double fusion_reinit_sigma_px = 0.35;  // per-view noise of the re-initialization's corners
};

}  // namespace pm
