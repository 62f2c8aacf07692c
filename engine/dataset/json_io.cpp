#include "engine/dataset/json_io.h"

#include <cmath>
#include <filesystem>
#include <fstream>

namespace pm::dataset_json {

Expected<json> readJson(const std::string& path, const std::string& expected_format) {
  std::ifstream in(path);
  if (!in) return makeError(path + ": missing or unreadable");
  json j;
  try {
    j = json::parse(in);
  } catch (const std::exception& e) {
    return makeError(path + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object()) return makeError(path + ": expected a JSON object");
  if (!expected_format.empty()) {
    if (!j.contains("format") || !j["format"].is_string() || j["format"] != expected_format)
      return makeError(path + ": \"format\" must be \"" + expected_format + "\"");
    if (!j.contains("format_version") || !j["format_version"].is_number_integer())
      return makeError(path + ": missing integer \"format_version\"");
    if (j["format_version"].get<int>() > 1)
      return makeError(path + ": format_version " + std::to_string(j["format_version"].get<int>()) +
                       " is newer than this program understands (1)");
  }
  return j;
}

Status writeJson(const json& j, const std::string& path) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) return makeError(path + ": cannot be written");
    out << j.dump(1) << "\n";
    out.flush();
    if (!out) return makeError(path + ": write failed (disk full?)");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return makeError(path + ": " + ec.message());
  return {};
}

json poseToJson(const RigidTransform& p) {
  json R = json::array(), T = json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R.push_back(p.R(r, c));
  for (int i = 0; i < 3; ++i) T.push_back(p.t(i));
  return {{"R", R}, {"T", T}};
}

json pointsToJson(const Points3& p) {
  json a = json::array();
  for (int i = 0; i < p.cols(); ++i) a.push_back({p(0, i), p(1, i), p(2, i)});
  return a;
}

json pixelsToJson(const std::vector<Vec2>& p) {
  json a = json::array();
  for (const auto& x : p) a.push_back({x.x(), x.y()});
  return a;
}

namespace {

Expected<std::vector<double>> numbers(const json& j, size_t n, const std::string& where) {
  if (!j.is_array() || j.size() != n)
    return makeError(where + ": expected an array of " + std::to_string(n) + " numbers");
  std::vector<double> v;
  for (const auto& x : j) {
    if (!x.is_number()) return makeError(where + ": expected numbers");
    v.push_back(x.get<double>());
    if (!std::isfinite(v.back())) return makeError(where + ": non-finite number");
  }
  return v;
}

}  // namespace

Expected<RigidTransform> poseFromJson(const json& j, const std::string& where) {
  if (!j.is_object() || !j.contains("R") || !j.contains("T"))
    return makeError(where + ": expected a pose {\"R\": [9 numbers], \"T\": [3 numbers]}");
  auto R = numbers(j["R"], 9, where + ".R");
  if (!R) return R.error();
  auto T = numbers(j["T"], 3, where + ".T");
  if (!T) return T.error();
  RigidTransform p;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) p.R(r, c) = (*R)[r * 3 + c];
  p.t = Vec3((*T)[0], (*T)[1], (*T)[2]);
  if ((p.R.transpose() * p.R - Mat3::Identity()).norm() > 1e-6 || p.R.determinant() < 0)
    return makeError(where + ".R: not a rotation matrix");
  return p;
}

Expected<Points3> pointsFromJson(const json& j, const std::string& where) {
  if (!j.is_array()) return makeError(where + ": expected an array of [X, Y, Z]");
  Points3 p(3, static_cast<Eigen::Index>(j.size()));
  for (size_t i = 0; i < j.size(); ++i) {
    auto v = numbers(j[i], 3, where + "[" + std::to_string(i) + "]");
    if (!v) return v.error();
    p.col(static_cast<Eigen::Index>(i)) = Vec3((*v)[0], (*v)[1], (*v)[2]);
  }
  return p;
}

Expected<std::vector<Vec2>> pixelsFromJson(const json& j, const std::string& where) {
  if (!j.is_array()) return makeError(where + ": expected an array of [x, y]");
  std::vector<Vec2> p;
  for (size_t i = 0; i < j.size(); ++i) {
    auto v = numbers(j[i], 2, where + "[" + std::to_string(i) + "]");
    if (!v) return v.error();
    p.emplace_back((*v)[0], (*v)[1]);
  }
  return p;
}

}  // namespace pm::dataset_json
