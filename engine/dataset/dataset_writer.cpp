#include "engine/dataset/dataset_writer.h"

#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "engine/dataset/json_io.h"

namespace pm {
namespace {

using namespace dataset_json;

json header(const char* format) { return {{"format", format}, {"format_version", kDatasetFormatVersion}}; }

json poseBlock(const TruthPose& p) {
  return {{"panel_pose", poseToJson(p.panel_pose)},
          {"mf_left", pixelsToJson(p.mf_left)},
          {"mf_right", pixelsToJson(p.mf_right)},
          {"mf_3d", pointsToJson(p.mf_3d)}};
}

void merge(json& into, const json& from) {
  for (const auto& [k, v] : from.items()) into[k] = v;
}

}  // namespace

Status createDatasetFolders(const std::string& dir) {
  std::error_code ec;
  for (const char* sub : {"calib", "background", "init", "frames", "sls", "truth/masks"}) {
    std::filesystem::create_directories(dir + "/" + sub, ec);
    if (ec) return makeError(dir + "/" + sub + ": cannot create (" + ec.message() + ")");
  }
  return {};
}

Status writeStationInfo(const std::string& dir, const StationInfo& s) {
  json j = header("panelmark-dataset");
  j["scenario"] = s.scenario;
  j["seed"] = s.seed;
  j["created_by"] = s.created_by;
  j["panel_type"] = s.panel_type;
  j["mf_count"] = s.mf_count;
  j["fps"] = s.fps;
  j["frame_count"] = s.frame_count;
  j["init_count"] = s.init_count;
  j["background_count"] = s.background_count;
  j["image_width"] = s.image_width;
  j["image_height"] = s.image_height;
  j["arrival_camera"] = s.arrival_camera;
  json p = json::object();
  for (const auto& [k, v] : s.parameters) p[k] = v;
  j["parameters"] = p;
  return writeJson(j, dir + "/station.json");
}

Status writeFrameList(const std::string& dir, const std::vector<FrameEntry>& frames) {
  json j = header("panelmark-frames");
  json a = json::array();
  for (const auto& f : frames)
    a.push_back({{"index", f.index}, {"capture", f.capture}, {"t", f.t}, {"left", f.left}, {"right", f.right}});
  j["frames"] = a;
  return writeJson(j, dir + "/frames/frames.json");
}

Status writeClicks(const std::string& path, const Clicks& c) {
  json j = header("panelmark-clicks");
  j["image"] = c.image;
  j["clicks"] = pixelsToJson(c.points);
  return writeJson(j, path);
}

Status writeDefects(const std::string& path, const std::vector<Defect>& defects) {
  json j = header("panelmark-defects");
  j["frame"] = "sls_left";
  json a = json::array();
  for (const auto& d : defects) a.push_back({{"id", d.id}, {"points", pointsToJson(d.points)}});
  j["defects"] = a;
  return writeJson(j, path);
}

Status writeRobotCalibration(const std::string& path, const RigidTransform& robot_base_to_camR) {
  json j = header("panelmark-robot-calibration");
  j["robot_base_to_camR"] = poseToJson(robot_base_to_camR);
  return writeJson(j, path);
}

Status writeImage(const std::string& path, const cv::Mat& grey) {
  if (grey.empty() || grey.type() != CV_8UC1) return makeError(path + ": expected a grey 8-bit image to write");
  const std::string tmp = path + ".tmp.png";
  try {
    if (!cv::imwrite(tmp, grey, {cv::IMWRITE_PNG_COMPRESSION, 3}))
      return makeError(path + ": cannot be written");
  } catch (const cv::Exception& e) {
    return makeError(path + ": " + e.what());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return makeError(path + ": " + ec.message());
  return {};
}

Status writeTruth(const std::string& dir, const Truth& t) {
  const std::string base = dir + "/truth/";
  json init = header("panelmark-truth-init");
  merge(init, poseBlock(t.init));
  init["t"] = t.init_t;
  if (auto s = writeJson(init, base + "init.json"); !s) return s;

  json sls = header("panelmark-truth-sls");
  merge(sls, poseBlock(t.sls));
  if (auto s = writeJson(sls, base + "sls.json"); !s) return s;

  json tr = header("panelmark-truth-transforms");
  tr["robot_base_to_camR"] = poseToJson(t.robot_base_to_camR);
  tr["sls_left_to_camR"] = poseToJson(t.sls_left_to_camR);
  if (auto s = writeJson(tr, base + "transforms.json"); !s) return s;

  json model = header("panelmark-truth-model");
  model["mf"] = pointsToJson(t.mf_model);
  json defects = json::array();
  for (const auto& d : t.defects_model) defects.push_back(pointsToJson(d));
  model["defects"] = defects;
  if (auto s = writeJson(model, base + "model.json"); !s) return s;

  json fr = header("panelmark-truth-frames");
  json a = json::array();
  for (const auto& f : t.frames) {
    json e = {{"index", f.index}, {"t", f.t}, {"conveyor_s", f.conveyor_s}, {"repeated", f.repeated}};
    merge(e, poseBlock(f.pose));
    e["visible_left"] = f.visible_left;
    e["visible_right"] = f.visible_right;
    e["motion"] = poseToJson(f.motion);
    e["from_init"] = poseToJson(f.from_init);
    json d = json::array();
    for (const auto& p : f.defects_3d) d.push_back(pointsToJson(p));
    e["defects_3d"] = d;
    a.push_back(e);
  }
  fr["frames"] = a;
  return writeJson(fr, base + "frames.json");
}

}  // namespace pm
