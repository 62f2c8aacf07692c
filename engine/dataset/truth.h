#pragma once
// Reading the ground truth of a simulated dataset (DS/truth/, docs/dataset.md). Only
// evaluation and tests read this; the estimator never does.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/core/expected.h"
#include "engine/geometry/types.h"
#include "engine/tracking/initialization_data.h"  // pm::View

namespace pm {

// The panel at one pose: MFs in image pixels of both views (distorted, as in the PNGs) and 3D.
struct TruthPose {
  RigidTransform panel_pose;            // panel model frame -> CamR (SLS: -> SLS left camera)
  std::vector<Vec2> mf_left, mf_right;  // = project(mf_3d) through calib/, click order
  Points3 mf_3d;                        // CamR (SLS: SLS left camera), metres
};

struct TruthFrame {
  int index = 0;                        // same index as frames/frames.json
  double t = 0.0;
  TruthPose pose;                       // what the images of this frame show
  std::vector<bool> visible_left, visible_right;  // per MF, agrees with truth/masks
  RigidTransform motion;                // previous frame -> this frame (CamR); frame 0: identity
  RigidTransform from_init;             // init pose -> this frame (CamR): the re-initialization answer
  std::vector<Points3> defects_3d;      // per defect, points in CamR
  bool repeated = false;                // the camera delivered its predecessor's pixels again
  double conveyor_s = 0.0;              // conveyor travel, metres (0 .. 0.54)
};

struct Truth {
  std::string dir;
  std::vector<TruthFrame> frames;
  TruthPose init;                       // truth/init.json: the initialization pose
  double init_t = 0.0;                  // time at which the conveyor passes the init position
  TruthPose sls;                        // truth/sls.json: panel -> SLS left camera
  RigidTransform robot_base_to_camR;    // truth/transforms.json
  RigidTransform sls_left_to_camR;      // SLS-left coordinates -> CamR at the init pose
  Points3 mf_model;                     // MFs in the panel model frame
  std::vector<Points3> defects_model;   // defect points in the panel model frame

  // truth/masks/NNNNNN_{L,R}.png: 255 where an occluder is the nearest surface at the pixel
  // centre, 0 elsewhere.
  Expected<cv::Mat> loadMask(int index, View view) const;
};

Expected<Truth> openTruth(const std::string& dir);

}  // namespace pm
