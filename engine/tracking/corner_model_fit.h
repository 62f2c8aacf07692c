#pragma once
// Parametric corner-model fit (our addition beyond thesis 4.2.1, after Rohr 1992; why and every
// parameter: CornerModelOptions in setup_options.h). The model is an ideal wedge - corner c, edge
// directions a1 < a2 (opening a2 - a1 < 180 deg), grey g_in inside, g_out outside - convolved
// with a Gaussian of standard deviation sigma. The blurred wedge is the intersection of two
// blurred half-planes, so its value at x is a bivariate normal probability:
//   W(x) = Phi2(d1 / sigma, d2 / sigma; rho = -cos(a2 - a1)),   d_i = signed distance to edge i,
//   I(x) = g_out + (g_in - g_out) W(x).
// A corner whose bright (or dark) region is wider than 180 deg is the same model with the grey
// levels swapped. The 7 parameters are fitted by Levenberg-Marquardt with analytic derivatives.
// A converged wedge is then extended (options.junction, options.bevel) to the bevelled corner of
// a stamped recess: the region inside the corner split by a mitre into two facets of their own
// grey (a three-sector junction, 9 parameters), the facets ending at inner edges parallel to the
// outer ones that meet on the mitre, beyond them the inner floor (11 parameters). Every region is
// a sum of blurred wedges, e.g. facet = W(c; a1, am) - W(c'; a1, am) with c' the inner corner.
// Each extension is kept only when it lowers the cost by junction_min_cost_drop noise variances.

#include <opencv2/core.hpp>

#include "engine/geometry/types.h"
#include "engine/tracking/noise_estimate.h"
#include "engine/tracking/setup_options.h"

namespace pm {

enum class CornerModelStatus {
  Refined,       // the model's corner replaced the start point
  Disabled,      // options.enabled is false
  OutsideImage,  // the fitted disk does not fit in the image (or no CV_8UC1 image, no finite start)
  NoWedge,       // the ring profile is not one wedge (two grey runs, one under 180 deg)
  NotConverged,  // Levenberg-Marquardt stopped without converging, or left the parameter range
  Sharp,         // fitted sigma below min_sigma_px: cornerSubPix is kept (see the options)
  BadResidual,   // residual RMS above max_residual_ratio x noise: the image is not a wedge
  LowContrast,   // |g_in - g_out| below min_contrast_ratio x noise
  TooFar,        // the corner left max_shift_px or the MF's window
  Unpaired,      // accepted in this view only: stereo set-up kept cornerSubPix (mf_refinement.h)
  Transferred,   // not accepted here: the other view's model corner registered into this view
                 // (pairCornerModels, stereo_corner_model_pairing.h)
};

const char* cornerModelStatusName(CornerModelStatus s);

struct CornerModelFit {
  Vec2 point;                       // the model's corner when Refined, else the start point
  CornerModelStatus status = CornerModelStatus::Disabled;
  Vec2 corner = Vec2::Zero();       // the fitted corner (whatever the status, once fitted)
  double edge_angle_rad[2] = {0, 0};  // a1, a2: directions of the two edges from the corner
  double grey_inside = 0, grey_outside = 0;
  double sigma_px = 0;
  double residual_rms = 0;          // grey levels
  // The three-sector junction replaced the wedge (CornerModelOptions::junction): edge_angle_rad
  // are then the union's outer edges, grey_inside the first sector's grey, and
  // junction_angle_rad / junction_grey the edge between the sectors and the second sector's grey.
  bool junction = false;
  double junction_angle_rad = 0, junction_grey = 0;
  double inner_corner_px = 0;  // the bevel's inner corner along the mitre (0: none fitted)
  int iterations = 0;
};

// `grey` is CV_8UC1, `start` the cornerSubPix point, `window_center` +- `window_half` per axis the
// MF's refinement window (the model's corner must stay inside), `noise_sigma` the image noise in
// grey levels (estimateNoiseSigma).
CornerModelFit fitCornerModel(const cv::Mat& grey, const Vec2& start, const Vec2& window_center,
                              double window_half, double noise_sigma, const CornerModelOptions& options);


// P(X <= h, Y <= k) of a standard bivariate normal with correlation rho (Genz 2004, after
// Drezner & Wesolowsky 1990; absolute error ~1e-15).
double bivariateNormalCdf(double h, double k, double rho);

// The model's grey level at `x` (exposed for tests).
double wedgeModelValue(const Vec2& x, const Vec2& corner, double a1, double a2, double grey_inside,
                       double grey_outside, double sigma);

}  // namespace pm
