#pragma once
// Reading a recorded calibration session folder (`panelmark sim --scenario calib-*` writes
// them; a station's recorder can write the same): session.json lists the image pairs and the
// session's parameters (docs/calibration.md). Paths are resolved against the folder.

#include <string>
#include <vector>

#include "engine/calib/checkerboard.h"
#include "engine/core/expected.h"

namespace pm::calib {

struct CalibrationSession {
  std::string dir;
  std::string name;                         // calib-stereo, calib-wand, calib-robot
  std::vector<int> indices;                 // pair index (robot: the TCP pose index)
  std::vector<std::string> left, right;     // absolute image paths, by pair
  bool has_board = false;
  BoardSpec board;
  double board_offset_m = 0.0;              // robot sessions
  double led_distance_m = 0.0;              // wand sessions
  std::string left_intrinsics, right_intrinsics;  // wand sessions
  std::string rig_file, robot_poses_file;   // robot sessions
};

Expected<CalibrationSession> readCalibrationSession(const std::string& dir);

}  // namespace pm::calib
