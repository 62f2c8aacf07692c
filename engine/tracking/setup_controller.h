#pragma once
// Panel-type set-up (thesis 4.2.1, 4.2.3, 4.2.4, 5.4.3.1): from the initialization and
// background frame pairs and the engineer's approximate clicks on CamL, produce the
// InitializationData: refined CamL MFs, CamR correspondences (LK, coarse gate, replenishment,
// Shi-Tomasi refinement), Sampson-corrected, triangulated, with signature patches and buffers.

#include <string>
#include <vector>

#include "engine/core/expected.h"
#include "engine/geometry/stereo_rig.h"
#include "engine/tracking/events.h"
#include "engine/tracking/setup_quality.h"
#include "engine/tracking/initialization_data.h"
#include "engine/tracking/setup_options.h"

namespace pm {

struct SetupInput {
  std::string panel_type;
  cv::Mat init_left, init_right;              // grey (or BGR, converted)
  cv::Mat background_left, background_right;
  std::vector<Vec2> clicks;                   // approximate MFs on init_left, image pixels
};

struct SetupReport {
  InitializationData data;
  std::vector<SupervisionEvent> events;       // rejected LK matches, replenished MFs, ...
  std::vector<bool> refined_left, refined_right;  // a Shi-Tomasi corner was found in the window
  double max_epipolar_before_px = 0.0;        // max epipolar distance before Sampson (ideal px)
  SetupQuality quality;                       // measured noise, weakly determined MFs (setup_quality.h)
};

// Errors name the input: empty clicks, a click outside the image, frames of different sizes or
// not matching the rig, ...
Expected<SetupReport> runSetup(const SetupInput& input, const StereoRig& rig,
                               const SetupOptions& options = {});

}  // namespace pm
