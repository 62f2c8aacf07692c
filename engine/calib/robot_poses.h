#pragma once
// The robot pose file: the TCP pose reported by the controller for every calibration image
// pair (forward kinematics, thesis 6.2.1). JSON:
//   { "format": "panelmark-robot-poses", "format_version": 1,
//     "poses": [ { "index": 0, "R": [9 numbers, row-major], "T": [x, y, z] }, ... ] }
// Each pose maps tool coordinates into the robot base: X_base = R * X_tool + T (metres).
// `index` is the image pair's index (NNNNNN in NNNNNN_L.png).

#include <map>
#include <string>

#include "engine/core/expected.h"
#include "engine/geometry/types.h"

namespace pm::calib {

inline constexpr const char* kRobotPosesFormat = "panelmark-robot-poses";

using RobotPoses = std::map<int, RigidTransform>;  // index -> tool_to_base

Expected<RobotPoses> readRobotPoses(const std::string& path);
Status writeRobotPoses(const RobotPoses& poses, const std::string& path);

}  // namespace pm::calib
