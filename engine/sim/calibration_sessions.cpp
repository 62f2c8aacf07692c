// Interim: the calibration work replaces this file with the real session renderers.
#include "engine/sim/calibration_sessions.h"

namespace pm::sim {

std::vector<std::string> calibrationSessionNames() { return {}; }

Status renderCalibrationSession(const CalibrationSessionRequest& request) {
  return makeError("calibration session '" + request.name + "' is not available in this build");
}

}  // namespace pm::sim
