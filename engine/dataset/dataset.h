#pragma once
// Reading a dataset folder (docs/dataset.md): what a station recorded. The estimator, the
// calibration and the GUI read datasets only through this header; a real station's recorder
// writes the same layout, so nothing here knows whether the data was simulated.
// Ground truth lives in truth.h and is never needed by the estimator.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/core/expected.h"
#include "engine/geometry/stereo_rig.h"
#include "engine/geometry/types.h"
#include "engine/tracking/initialization_data.h"  // pm::View

namespace pm {

inline constexpr int kDatasetFormatVersion = 1;

// station.json
struct StationInfo {
  std::string scenario;         // simulator scenario name, or a free label for a real recording
  unsigned seed = 0;
  std::string created_by;
  std::string panel_type;       // "door", "fender", ...
  int mf_count = 0;
  double fps = 0.0;
  int frame_count = 0;          // entries in frames/frames.json
  int init_count = 1;           // init/NNNNNN_{L,R}.png pairs
  int background_count = 1;     // background/NNNNNN_{L,R}.png pairs
  int image_width = 0, image_height = 0;
  std::string arrival_camera;   // "left": the panel enters CamL's view first
  std::map<std::string, std::string> parameters;  // every simulator key with its value
};

// One entry of frames/frames.json. `index` is the position in the list (0..n-1, no gaps);
// `capture` counts camera triggers, so a dropped frame shows as a gap in `capture` and `t`.
struct FrameEntry {
  int index = 0;
  long capture = 0;
  double t = 0.0;               // capture time, seconds
  std::string left, right;      // file names inside frames/
};

// mf_clicks.json: approximate MF clicks (image pixels) on one image; click order = MF order.
struct Clicks {
  std::string image;            // file name the clicks were made on, e.g. "000000_L.png"
  std::vector<Vec2> points;
};

// sls/defects.json: one defect = the 3D points the upstream detector reported for it.
struct Defect {
  int id = 0;
  Points3 points;               // metres, in `frame` (docs/dataset.md: "sls_left")
};

struct Dataset {
  std::string dir;
  StationInfo station;
  StereoRig sspme;              // calib/sspme.yml (CamR is the world frame)
  StereoRig sls;                // calib/sls.yml
  std::optional<RigidTransform> robot_base_to_camR;  // calib/robot.json, if present
  std::vector<FrameEntry> frames;
  Clicks init_clicks;           // init/mf_clicks.json
  Clicks sls_clicks;            // sls/mf_clicks.json
  std::vector<Defect> sls_defects;  // sls/defects.json (SLS left-camera frame)

  int frameCount() const { return static_cast<int>(frames.size()); }
  // Grey 8-bit images (CV_8UC1) of the size given by the rig. Errors name the file and say
  // whether it is missing, not a readable image, not 8-bit, or of the wrong size.
  Expected<cv::Mat> loadFrame(int index, View view) const;       // frames/
  Expected<cv::Mat> loadInitFrame(int index, View view) const;   // init/
  Expected<cv::Mat> loadBackground(int index, View view) const;  // background/
  Expected<cv::Mat> loadSlsFrame(View view) const;               // sls/000000_{L,R}.png
};

// Reads station.json, calib/, frames/frames.json, the clicks and the defects, and checks
// that they agree (clicks count = mf_count, frame list size = frame_count, image size = rig).
// Images are loaded lazily by the load* calls.
Expected<Dataset> openDataset(const std::string& dir);

// "NNNNNN_L.png" / "NNNNNN_R.png"
std::string frameFileName(int index, View view);

}  // namespace pm
