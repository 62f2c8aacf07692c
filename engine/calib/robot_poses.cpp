#include "engine/calib/robot_poses.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

namespace pm::calib {

Expected<RobotPoses> readRobotPoses(const std::string& path) {
  std::ifstream in(path);
  if (!in) return makeError("robot pose file '" + path + "': cannot open");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    return makeError("robot pose file '" + path + "': not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object() || j.value("format", "") != kRobotPosesFormat)
    return makeError("robot pose file '" + path + "': \"format\" must be \"" + kRobotPosesFormat + "\"");
  if (!j.contains("poses") || !j["poses"].is_array())
    return makeError("robot pose file '" + path + "': missing array \"poses\"");
  RobotPoses poses;
  for (size_t k = 0; k < j["poses"].size(); ++k) {
    const auto& p = j["poses"][k];
    const std::string where = "robot pose file '" + path + "': poses[" + std::to_string(k) + "]";
    if (!p.is_object() || !p.contains("index") || !p["index"].is_number_integer())
      return makeError(where + ": missing integer \"index\"");
    if (!p.contains("R") || !p["R"].is_array() || p["R"].size() != 9 || !p.contains("T") ||
        !p["T"].is_array() || p["T"].size() != 3)
      return makeError(where + ": needs \"R\" (9 numbers) and \"T\" (3 numbers)");
    RigidTransform T;
    try {
      for (int i = 0; i < 9; ++i) T.R(i / 3, i % 3) = p["R"][size_t(i)].get<double>();
      for (int i = 0; i < 3; ++i) T.t(i) = p["T"][size_t(i)].get<double>();
    } catch (const std::exception&) {
      return makeError(where + ": R and T must be numbers");
    }
    if (!T.R.allFinite() || !T.t.allFinite()) return makeError(where + ": non-finite numbers");
    if ((T.R * T.R.transpose() - Mat3::Identity()).norm() > 1e-6 || T.R.determinant() < 0)
      return makeError(where + ": R is not a rotation matrix");
    const int index = p["index"].get<int>();
    if (poses.count(index)) return makeError(where + ": index " + std::to_string(index) + " given twice");
    poses[index] = T;
  }
  return poses;
}

Status writeRobotPoses(const RobotPoses& poses, const std::string& path) {
  nlohmann::json j;
  j["format"] = kRobotPosesFormat;
  j["format_version"] = 1;
  j["poses"] = nlohmann::json::array();
  for (const auto& [index, T] : poses) {
    nlohmann::json p;
    p["index"] = index;
    p["R"] = nlohmann::json::array();
    for (int i = 0; i < 9; ++i) p["R"].push_back(T.R(i / 3, i % 3));
    p["T"] = {T.t.x(), T.t.y(), T.t.z()};
    j["poses"].push_back(p);
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) return makeError(path + ": cannot write the robot pose file");
    out << j.dump(2) << "\n";
    if (!out) return makeError(path + ": cannot write the robot pose file");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return makeError(path + ": " + ec.message());
  return Status::success();
}

}  // namespace pm::calib
