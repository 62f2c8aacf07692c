#include "engine/calib/calibration_session.h"

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

namespace pm::calib {

Expected<CalibrationSession> readCalibrationSession(const std::string& dir) {
  namespace fs = std::filesystem;
  const fs::path file = fs::path(dir) / "session.json";
  const std::string where = "calibration session '" + file.string() + "'";
  std::ifstream in(file);
  if (!in) return makeError(where + ": cannot open (not a calibration session folder?)");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    return makeError(where + ": not valid JSON (" + e.what() + ")");
  }
  if (j.value("format", "") != "panelmark-calibration-session")
    return makeError(where + ": \"format\" must be \"panelmark-calibration-session\"");
  CalibrationSession s;
  s.dir = dir;
  try {
    s.name = j.at("session").get<std::string>();
    auto abs = [&](const std::string& rel) { return (fs::path(dir) / rel).string(); };
    for (const auto& p : j.at("pairs")) {
      s.indices.push_back(p.at("index").get<int>());
      s.left.push_back(abs(p.at("left").get<std::string>()));
      s.right.push_back(abs(p.at("right").get<std::string>()));
    }
    if (j.contains("board")) {
      const auto& b = j["board"];
      s.has_board = true;
      s.board = {b.at("cols").get<int>(), b.at("rows").get<int>(), b.at("square_m").get<double>()};
      s.board_offset_m = b.value("offset_m", 0.0);
    }
    if (j.contains("wand")) s.led_distance_m = j["wand"].at("led_distance_m").get<double>();
    if (j.contains("intrinsics")) {
      s.left_intrinsics = abs(j["intrinsics"].at("left").get<std::string>());
      s.right_intrinsics = abs(j["intrinsics"].at("right").get<std::string>());
    }
    if (j.contains("rig")) s.rig_file = abs(j["rig"].get<std::string>());
    if (j.contains("robot_poses")) s.robot_poses_file = abs(j["robot_poses"].get<std::string>());
  } catch (const std::exception& e) {
    return makeError(where + ": " + e.what());
  }
  return s;
}

}  // namespace pm::calib
