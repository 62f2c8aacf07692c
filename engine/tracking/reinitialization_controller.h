#pragma once
// Re-initialization of the MF set when a new part is detected (thesis 4.2.2, 5.4.3.2):
// register the stored init frames to the current ones (pyramidal LK; coarse alignment by a
// homography fitted to the MF topology, see ReinitializationOptions), coarse gate with CamL's
// buffers, Shi-Tomasi refinement, CamR gated by CamL's re-initialization buffers, Sampson
// correction (twice), triangulation, topology buffers re-populated.

#include <limits>
#include <vector>

#include "engine/core/expected.h"
#include "engine/geometry/stereo_rig.h"
#include "engine/tracking/events.h"
#include "engine/tracking/initialization_data.h"
#include "engine/tracking/setup_options.h"

namespace pm {

struct ReinitializationResult {
  std::vector<Vec2> mf_left, mf_right;  // image pixels, click order, same count as the init
  Points3 mf_3d;                        // CamR, metres (linear triangulation of ideal pixels)
  TopologyBuffers topology_left, topology_right;  // of the corrected MFs (5.4.3.2)
  Mat3 homography_left = Mat3::Identity();   // coarse alignment init -> current, per view
  Mat3 homography_right = Mat3::Identity();
  // Diagnostics: the registration's positions before the Shi-Tomasi refinement (image pixels).
  std::vector<Vec2> registered_left, registered_right;
  // MFs no match was accepted for, placed by the rigid consensus's motion (hidden, e.g.).
  std::vector<bool> predicted_left, predicted_right;
  // How well the MFs matched in both views determine the pose: the largest 1-sigma uncertainty
  // (px) of any MF's projection (ReinitializationOptions::max_stereo_pose_sigma_px). Infinite
  // when fewer than 3 MFs were matched in both views or no rigid motion was fitted (the per-view
  // gate path).
  double stereo_pose_sigma_px = std::numeric_limits<double>::infinity();
  std::vector<SupervisionEvent> events;
};

// Frames: CV_8UC1 (or CV_8UC3, converted), of the init frames' size. Fails with a message naming
// the problem (frame size, too few MFs found to align, ...); never returns fewer MFs than the init.
Expected<ReinitializationResult> reinitialize(const InitializationData& init, const StereoRig& rig,
                                              const cv::Mat& left, const cv::Mat& right,
                                              const ReinitializationOptions& options = {});

}  // namespace pm
