#pragma once
// Drift correction against the reference appearance (our addition to thesis 5.4.2.2; Matthews,
// Ishikawa and Baker 2004, "The template update problem"). Frame-to-frame LK tracks the image
// content under the previous estimate, so an offset the estimate picked up once (a pose the few
// MFs left visible by an occluder did not pin down, a hidden MF the model placed off) is carried
// along for ever: nothing ties the MF back to its reference appearance. Here each MF's window in
// the reference frame (the set-up's init frame when fine.setup_reference) is registered into the
// current frame, starting from the supervised LK result: Gauss-Newton on shift + gain + offset,
// the reference window warped by the linear part of the affine that maps the reference MF pattern
// to the previous frame's (the panel's scale and shear at its current pose). The registration
// replaces the LK position only when it converges near the start and the windows correlate like
// the same surface (an occluder across the window does not).

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "engine/geometry/types.h"
#include "engine/tracking/tracking_options.h"

namespace pm {

struct ReferenceMatch {
  bool accepted = false;        // converged, zncc >= min_zncc, shift <= max_shift_px
  Vec2 position = Vec2::Zero(); // registered position (image pixels)
  double zncc = -1.0;           // of the warped reference window and the current one (noise-corrected)
  double shift_px = 0.0;        // |position - start|
};

// Least-squares affine from `from` to `to` (finite pairs only); returns its linear part, or the
// identity with fewer than 3 pairs or a singular pattern.
Eigen::Matrix2d patternAffine(const std::vector<Vec2>& from, const std::vector<Vec2>& to);

// Steady-state Kalman gain of a random walk of `step_sigma` per frame observed with `match_sigma`:
// P = (q + sqrt(q^2 + 4 q r)) / 2 (the prior variance after the step), K = P / (P + r). 1 when
// match_sigma is 0 (trust the match), 0 when step_sigma is 0.
double referenceFusionGain(double step_sigma, double match_sigma);

// One MF: `reference` / `current` grey CV_8UC1; `reference_mf` in the reference frame, `start`
// in the current frame; `A` maps reference offsets to current offsets around the MF.
// `excess_noise_variance` (grey^2, NoiseScaling in noise_scaled_options.h): the image noise beyond
// the one min_zncc was set at, in both images; the ZNCC is that of the windows with it removed
// (its share after the bilinear sampling), so heavy sensor noise does not refuse a true match.
ReferenceMatch registerToReference(const cv::Mat& reference, const Vec2& reference_mf, const cv::Mat& current,
                                   const Vec2& start, const Eigen::Matrix2d& A,
                                   const ReferenceRegistrationOptions& options, double excess_noise_variance = 0.0);

}  // namespace pm
