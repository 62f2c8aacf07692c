#pragma once
// One camera's intrinsics as an OpenCV FileStorage YAML file (docs/calibration.md):
//   format: panelmark-camera, format_version: 1, name, image_width, image_height,
//   K (3x3 opencv-matrix), distortion (list, OpenCV order).
// Written by `panelmark calibrate intrinsics`, read by the wand calibration.

#include <string>

#include "engine/core/expected.h"
#include "engine/geometry/camera.h"

namespace pm::calib {

inline constexpr const char* kCameraFormat = "panelmark-camera";

Status writeCameraFile(const PinholeCamera& camera, const std::string& name, const std::string& path);
Expected<PinholeCamera> readCameraFile(const std::string& path);

}  // namespace pm::calib
