#pragma once
// The two LEDs of a calibration wand in one image (thesis 3.4): bright blobs on a dark scene,
// located with intensity-weighted (sub-pixel) centroids. The LEDs differ in size (an installer's
// wand carries a large and a small LED), which labels them in every view: blob 0 = large LED.

#include <string>

#include <opencv2/core.hpp>

#include "engine/core/expected.h"
#include "engine/geometry/types.h"

namespace pm::calib {

struct WandDetectionOptions {
  double threshold = 128;     // grey level separating the LEDs from the scene (8-bit)
  int min_area_px = 3;        // smaller bright spots are noise
  int max_area_px = 4000;     // larger ones are reflections or lamps, not an LED
};

struct WandBlobs {
  Vec2 large = Vec2::Zero();  // centroid of the larger LED, distorted pixels
  Vec2 small = Vec2::Zero();
  double large_area_px = 0, small_area_px = 0;
};

// Exactly two blobs must be found; one (an LED hidden) or more than two are errors naming
// `source` and the count, so that the caller can skip and report the frame.
Expected<WandBlobs> detectWandBlobs(const cv::Mat& grey, const std::string& source,
                                    const WandDetectionOptions& options = {});

}  // namespace pm::calib
