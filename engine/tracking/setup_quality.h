#pragma once
// The set-up's own quality under the sensor noise (our addition): the measured image noise of the
// init frames and, per MF, the depth error the noise alone predicts for its corner windows, so a
// set-up on noisy frames says so instead of storing a model that is silently several cm off
// (door-clean noise.sigma 8: set-up MFs 1-6.5 px off, Z errors up to 68 mm, no warning).
// A warning, not a failure: the installation engineer can still verify the MFs, and a model
// with weak MFs still tracks (the fine fit weights them by the image residuals).

#include <optional>
#include <vector>

#include "engine/geometry/stereo_rig.h"
#include "engine/tracking/events.h"
#include "engine/tracking/initialization_data.h"

namespace pm {

struct SetupQualityOptions {
  // The noise above which the set-up warns: the noise the estimator's thresholds hold for
  // (ImageNoiseOptions::thresholds_sigma_grey, tracking_options.h: the sigma-2 renders read
  // 1.96-2.19 on the panels).
  double noise_warning_sigma_grey = 2.5;
  int window_px = 9;  // the corner windows of the refinement (MfRefinementOptions: cornerSubPix 9x9, 4.2.1)
  // Weakly determined: the predicted depth standard deviation exceeds this. Issue 5's Z bar is
  // 6 mm RMS on a clean run (10 mm disturbed), and at sigma 2 the door's MFs are predicted at
  // ~1-2.5 mm and err 3.7 mm RMS (the localization's bias adds to the noise): 5 mm predicted is
  // where a model's depth alone eats the bar.
  double weak_depth_sigma_mm = 5.0;
};

struct SetupQuality {
  double noise_left_grey = 0.0, noise_right_grey = 0.0;  // estimateNoiseSigma around the MFs
  bool noise_warning = false;  // either above noise_warning_sigma_grey
  // Per MF: the noise's Cramer-Rao bound on the corner's position along x in each view,
  // sigma sqrt((G^-1)_xx) with G the structure tensor of its window (px), and the depth standard
  // deviation the two give through the triangulation (mm along CamR's optical axis).
  std::vector<double> view_sigma_left_px, view_sigma_right_px, depth_sigma_mm;
  std::vector<bool> weak;  // depth_sigma_mm > weak_depth_sigma_mm (or not computable)
  // The optics' blur the corner-model fits measured (InitializationData::setup_blur_sigma_px, px).
  std::optional<double> blur_sigma_px;
  int weakCount() const;
};

// `d`'s init frames (grey) and MFs; appends "setup_image_noise" (always; a warning above
// noise_warning_sigma_grey) and one "setup_mf_weak" event per weakly determined MF.
SetupQuality assessSetupQuality(const InitializationData& d, const StereoRig& rig, const SetupQualityOptions& o,
                                std::vector<SupervisionEvent>& events);

}  // namespace pm
