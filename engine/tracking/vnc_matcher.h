#pragma once
// Variance-normalized correlation (VNC) with block-truncation masks, thesis 5.4.2.2 (Fig. 5.9),
// the last resort of fine supervision: the MF's window in the reference ("GT") frame is searched
// for in the current frame at the 7x7 candidate positions around the drifted MF.
//
// Block truncation (Darrell): in an 11x11 window, pixels above the window's mean are 0, the
// others 1. The score is the zero-mean, variance-normalized correlation of the grey windows
// (1 = identical up to gain and offset); the Hamming distance of the masks is reported with it.

#include <opencv2/core.hpp>

#include "engine/geometry/types.h"
#include "engine/tracking/tracking_options.h"

namespace pm {

struct VncMatch {
  bool found = false;        // best score > options.min_score
  double score = -1.0;       // best VNC score over the candidates
  Vec2 position = Vec2::Zero();  // best candidate (sub-pixel by a parabola through the scores)
  int hamming_before = 0;    // mask distance at the drifted position
  int hamming_after = 0;     // mask distance at the best candidate
};

// Block-truncation mask of the `window` x `window` window centred on `centre` (CV_8U 0/1).
cv::Mat blockTruncationMask(const cv::Mat& grey, const Vec2& centre, int window);

// Grey frames CV_8UC1. `reference_mf` is the MF in `reference`, `drifted_mf` its current estimate.
VncMatch matchVnc(const cv::Mat& reference, const Vec2& reference_mf, const cv::Mat& current,
                  const Vec2& drifted_mf, const VncOptions& options);

}  // namespace pm
