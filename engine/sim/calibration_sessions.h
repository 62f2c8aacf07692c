#pragma once
// Simulated calibration sessions with known answers (issue "Station simulator"):
//   calib-stereo  checkerboard views seen by both SSPME cameras
//   calib-wand    two LEDs a known distance apart waved in front of the pair (thesis 3.4)
//   calib-robot   a checkerboard on the robot gripper at ~15 TCP poses (thesis 6.2.1)
// `panelmark sim --scenario calib-*` calls renderCalibrationSession.

#include <map>
#include <string>
#include <vector>

#include "engine/core/expected.h"

namespace pm::sim {

std::vector<std::string> calibrationSessionNames();

struct CalibrationSessionRequest {
  std::string name;      // one of calibrationSessionNames()
  std::string out_dir;
  unsigned seed = 1;
  int views = 0;         // 0 = the session's default
  std::map<std::string, std::string> settings;  // --set key=value, e.g. noise.sigma
};

Status renderCalibrationSession(const CalibrationSessionRequest& request);

}  // namespace pm::sim
