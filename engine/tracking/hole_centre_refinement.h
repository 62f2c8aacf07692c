#pragma once
// Centre refinement of an MF that is a round hole, not a corner (OUR ADDITION beyond thesis
// 4.2.1). The thesis' fender has "seven [MFs on] the contour of the fender, whereas the other
// three MFs are associated to the circular regions present over the surface" (4.2.1), and
// refines all of them with Shi-Tomasi. A small hole (5-6 px across at 3.1 m) is a blob: Shi-
// Tomasi either finds no corner in the 9x9 window (the click is kept, with its 2-4 px error) or a
// corner on the rim, and LK then tracks that offset for the whole run. Here the patch around the
// approximate MF is fitted with a blurred disk on a planar background; the disk's centre replaces
// the MF only when the fit says the patch IS a disk: contrast, residual and centre precision are
// tested against the image noise (acceptance test of refineHoleCentre). Otherwise nothing changes.

#include <opencv2/core.hpp>

#include "engine/geometry/types.h"
#include "engine/tracking/noise_estimate.h"

namespace pm {

struct HoleCentreOptions {
  // On by default: on a corner MF the disk model is rejected by the residual test, so door set-ups
  // are unchanged (every door MF fails the test: tests/engine/tracking/test_hole_centre.cpp).
  bool enabled = true;
  // Radii of holes the model accepts. Lower bound: below 1 px radius a blurred disk (image blur
  // ~0.7 px + pixel) is indistinguishable from a Gaussian spot of any radius. Upper bound: a hole
  // as wide as the MF's 9x9 window (5 px = a 2.7 cm hole at 3.1 m); a larger round feature is not
  // a point MF. It also bounds the cost (refineMfs runs at every re-initialization step: the
  // LoG scales below cost ~0.1 ms per MF and view).
  double min_radius_px = 1.0;
  double max_radius_px = 5.0;    // a hole as wide as the MF's 9x9 window
  // Scale-normalized Laplacian-of-Gaussian scales that seed the fit (a disk of radius r peaks at
  // sigma = r / sqrt(2)); the fit then takes the radius itself, so three scales suffice.
  double log_sigma_min_px = 0.8;  // peaks for a disk of radius 1.1 px (~ min_radius_px)
  double log_sigma_max_px = 3.5;  // peaks for radius 4.9 px (~ max_radius_px)
  int log_scales = 3;             // geometric steps from min to max
  // The disk's edge profile: a Gaussian-blurred step whose blur is fitted within these bounds
  // (simulator: optics 0.7 px plus the pixel's box ~0.3 px; a real lens: up to ~2 px).
  double min_blur_px = 0.3;
  double max_blur_px = 2.5;  // upper bound of the fitted edge blur (real lenses ~2 px)
  // Fit patch: the disk plus this many blur widths plus one pixel of background on every side
  // (the erfc edge is flat to 0.1% at 3 sigma).
  double margin_blur_widths = 3.0;
  int max_iterations = 20;       // Levenberg-Marquardt iterations per fit (converges in ~5-10)
  // Acceptance test, all against the image noise sigma_n (estimated from the image: robust
  // Immerkaer 1996 estimate over the MF ROI, or noise_sigma_grey when > 0).
  double noise_sigma_grey = 0.0;
  // |disk - background| >= this many sigma_n: a 5 px hole at 6 sigma_n still has a centre
  // standard deviation ~0.1 px (formula of the precision test below); weaker blobs are noise or
  // shading.
  double min_contrast_sigma = 6.0;
  // RMS of the fit residual <= this many sigma_n: a true disk leaves only noise (RMS ~ sigma_n,
  // +-0.06 sigma_n over ~150 pixels); a corner or an edge fitted by a disk leaves a structured
  // residual of several grey levels (door corners: >= 2.3 sigma_n).
  double max_residual_sigma = 1.4;
  // Standard deviation of the fitted centre (Gauss-Newton covariance sigma_n^2 (J^T J)^-1) at most
  // this: the set-up MF must beat the cornerSubPix it replaces (~0.1-0.2 px on the door).
  double max_centre_std_px = 0.15;
};

enum class HoleCentreStatus {
  Refined,       // the disk centre replaced the MF
  Disabled,      // options.enabled is false
  OutsideImage,  // the patch does not fit in the image (or no CV_8UC1 image, no finite start)
  NoFit,         // the fit did not converge, or its disk left the window / the radius bounds
  LowContrast,   // the disk's contrast is below min_contrast_sigma
  Residual,      // the patch is not a disk (residual test)
  Imprecise,     // the centre's standard deviation exceeds max_centre_std_px
};

const char* holeCentreStatusName(HoleCentreStatus s);

struct HoleCentreResult {
  Vec2 centre;                    // refined centre, or the start point when not Refined
  HoleCentreStatus status = HoleCentreStatus::Disabled;
  double radius_px = 0.0;         // of the fitted disk (also when rejected, if a fit ran)
  double contrast_grey = 0.0;     // disk minus background (negative: a dark hole)
  double residual_sigma = 0.0;    // residual RMS / sigma_n
  double centre_std_px = 0.0;     // larger of the two axes' standard deviations
};


// `grey` CV_8UC1; `start` the approximate MF (image pixels); the disk's centre must lie within
// `window_half_px` of `start` per axis (the MF's window of 4.2.1); `noise_sigma` as estimated.
HoleCentreResult refineHoleCentre(const cv::Mat& grey, const Vec2& start, double window_half_px,
                                  double noise_sigma, const HoleCentreOptions& options);

}  // namespace pm
