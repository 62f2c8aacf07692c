#pragma once
// Writing the parts of a dataset folder (docs/dataset.md). The simulator uses it; a real
// station's recorder would too. Every call writes one file and reports the path on failure.
// Callers that need an all-or-nothing dataset write into a temporary folder and rename it.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/dataset/dataset.h"
#include "engine/dataset/truth.h"

namespace pm {

// Creates DIR/calib, background, init, frames, sls, truth/masks.
Status createDatasetFolders(const std::string& dir);

Status writeStationInfo(const std::string& dir, const StationInfo& info);
Status writeFrameList(const std::string& dir, const std::vector<FrameEntry>& frames);
Status writeClicks(const std::string& path, const Clicks& clicks);
Status writeDefects(const std::string& path, const std::vector<Defect>& defects);
Status writeRobotCalibration(const std::string& path, const RigidTransform& robot_base_to_camR);
// Grey 8-bit PNG; deterministic bytes for identical pixels.
Status writeImage(const std::string& path, const cv::Mat& grey);

// truth/frames.json, truth/init.json, truth/sls.json, truth/transforms.json, truth/model.json
// (masks are images: writeImage(dir + "/truth/masks/" + frameFileName(i, v), mask)).
Status writeTruth(const std::string& dir, const Truth& truth);

}  // namespace pm
