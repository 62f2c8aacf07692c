#include "engine/dataset/dataset.h"

#include <cstdio>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/dataset/json_io.h"
#include "engine/geometry/rig_file.h"

namespace pm {
namespace {

namespace fs = std::filesystem;
using namespace dataset_json;

Expected<cv::Mat> loadGrey(const std::string& path, int width, int height) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return makeError(path + ": missing");
  cv::Mat img = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (img.empty()) return makeError(path + ": not a readable image (corrupt or truncated PNG?)");
  if (img.depth() != CV_8U)
    return makeError(path + ": expected 8-bit pixels, got " + std::to_string(8 * img.elemSize1()) + "-bit");
  if (img.channels() == 3) cv::cvtColor(img, img, cv::COLOR_BGR2GRAY);
  else if (img.channels() == 4) cv::cvtColor(img, img, cv::COLOR_BGRA2GRAY);
  else if (img.channels() != 1)
    return makeError(path + ": expected a grey image, got " + std::to_string(img.channels()) + " channels");
  if (width > 0 && (img.cols != width || img.rows != height))
    return makeError(path + ": image is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                     ", the calibration says " + std::to_string(width) + "x" + std::to_string(height));
  return img;
}

template <class T>
Expected<T> field(const json& j, const char* key, const std::string& file) {
  if (!j.contains(key)) return makeError(file + ": missing \"" + key + "\"");
  try {
    return j[key].get<T>();
  } catch (const std::exception&) {
    return makeError(file + ": \"" + key + "\" has the wrong type");
  }
}

Expected<Clicks> readClicks(const std::string& path) {
  auto j = readJson(path, "panelmark-clicks");
  if (!j) return j.error();
  Clicks c;
  auto image = field<std::string>(*j, "image", path);
  if (!image) return image.error();
  c.image = *image;
  if (!j->contains("clicks")) return makeError(path + ": missing \"clicks\"");
  auto pts = pixelsFromJson((*j)["clicks"], path + ": clicks");
  if (!pts) return pts.error();
  c.points = *pts;
  return c;
}

Expected<std::vector<Defect>> readDefects(const std::string& path) {
  auto j = readJson(path, "panelmark-defects");
  if (!j) return j.error();
  if (!j->contains("defects") || !(*j)["defects"].is_array())
    return makeError(path + ": missing array \"defects\"");
  std::vector<Defect> out;
  for (size_t i = 0; i < (*j)["defects"].size(); ++i) {
    const auto& d = (*j)["defects"][i];
    const std::string where = path + ": defects[" + std::to_string(i) + "]";
    if (!d.is_object() || !d.contains("id") || !d["id"].is_number_integer() || !d.contains("points"))
      return makeError(where + ": expected {\"id\": N, \"points\": [...]}");
    auto pts = pointsFromJson(d["points"], where + ".points");
    if (!pts) return pts.error();
    out.push_back({d["id"].get<int>(), *pts});
  }
  return out;
}

Expected<StationInfo> readStation(const std::string& path) {
  auto j = readJson(path, "panelmark-dataset");
  if (!j) return j.error();
  StationInfo s;
  try {
    s.scenario = j->value("scenario", "");
    s.seed = j->value("seed", 0u);
    s.created_by = j->value("created_by", "");
    s.arrival_camera = j->value("arrival_camera", "left");
    s.init_count = j->value("init_count", 1);
    s.background_count = j->value("background_count", 1);
    if (j->contains("parameters") && (*j)["parameters"].is_object())
      for (const auto& [k, v] : (*j)["parameters"].items())
        s.parameters[k] = v.is_string() ? v.get<std::string>() : v.dump();
  } catch (const std::exception& e) {
    return makeError(path + ": " + e.what());
  }
  auto pt = field<std::string>(*j, "panel_type", path);
  if (!pt) return pt.error();
  s.panel_type = *pt;
  auto mf = field<int>(*j, "mf_count", path);
  if (!mf) return mf.error();
  s.mf_count = *mf;
  auto fps = field<double>(*j, "fps", path);
  if (!fps) return fps.error();
  s.fps = *fps;
  auto fc = field<int>(*j, "frame_count", path);
  if (!fc) return fc.error();
  s.frame_count = *fc;
  auto w = field<int>(*j, "image_width", path);
  if (!w) return w.error();
  auto h = field<int>(*j, "image_height", path);
  if (!h) return h.error();
  s.image_width = *w;
  s.image_height = *h;
  if (s.mf_count < 0 || s.frame_count < 0 || s.fps <= 0)
    return makeError(path + ": mf_count, frame_count must be >= 0 and fps > 0");
  return s;
}

Expected<std::vector<FrameEntry>> readFrames(const std::string& path) {
  auto j = readJson(path, "panelmark-frames");
  if (!j) return j.error();
  if (!j->contains("frames") || !(*j)["frames"].is_array())
    return makeError(path + ": missing array \"frames\"");
  std::vector<FrameEntry> out;
  for (size_t i = 0; i < (*j)["frames"].size(); ++i) {
    const auto& f = (*j)["frames"][i];
    const std::string where = path + ": frames[" + std::to_string(i) + "]";
    try {
      FrameEntry e;
      e.index = f.at("index").get<int>();
      e.t = f.at("t").get<double>();
      e.capture = f.value("capture", static_cast<long>(e.index));
      e.left = f.at("left").get<std::string>();
      e.right = f.at("right").get<std::string>();
      if (e.index != static_cast<int>(i))
        return makeError(where + ": index " + std::to_string(e.index) + " out of sequence");
      if (!out.empty() && !(e.t > out.back().t))
        return makeError(where + ": timestamp " + std::to_string(e.t) + " is not after the previous one");
      out.push_back(e);
    } catch (const std::exception&) {
      return makeError(where + ": expected {\"index\", \"t\", \"left\", \"right\"}");
    }
  }
  return out;
}

}  // namespace

std::string frameFileName(int index, View view) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06d_%c.png", index, view == View::Left ? 'L' : 'R');
  return buf;
}

Expected<cv::Mat> Dataset::loadFrame(int index, View view) const {
  if (index < 0 || index >= frameCount())
    return makeError(dir + "/frames: frame " + std::to_string(index) + " out of range (0.." +
                     std::to_string(frameCount() - 1) + ")");
  const auto& e = frames[static_cast<size_t>(index)];
  const PinholeCamera& cam = view == View::Left ? sspme.left : sspme.right;
  return loadGrey(dir + "/frames/" + (view == View::Left ? e.left : e.right), cam.width, cam.height);
}

Expected<cv::Mat> Dataset::loadInitFrame(int index, View view) const {
  if (index < 0 || index >= station.init_count)
    return makeError(dir + "/init: init frame " + std::to_string(index) + " out of range");
  const PinholeCamera& cam = view == View::Left ? sspme.left : sspme.right;
  return loadGrey(dir + "/init/" + frameFileName(index, view), cam.width, cam.height);
}

Expected<cv::Mat> Dataset::loadBackground(int index, View view) const {
  if (index < 0 || index >= station.background_count)
    return makeError(dir + "/background: background frame " + std::to_string(index) + " out of range");
  const PinholeCamera& cam = view == View::Left ? sspme.left : sspme.right;
  return loadGrey(dir + "/background/" + frameFileName(index, view), cam.width, cam.height);
}

Expected<cv::Mat> Dataset::loadSlsFrame(View view) const {
  const PinholeCamera& cam = view == View::Left ? sls.left : sls.right;
  return loadGrey(dir + "/sls/" + frameFileName(0, view), cam.width, cam.height);
}

Expected<Dataset> openDataset(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return makeError(dir + ": not a dataset folder (does not exist)");
  Dataset d;
  d.dir = dir;
  auto st = readStation(dir + "/station.json");
  if (!st) return st.error();
  d.station = *st;
  auto sspme = readRigFile(dir + "/calib/sspme.yml");
  if (!sspme) return sspme.error();
  d.sspme = *sspme;
  if (d.sspme.right.width != d.station.image_width || d.sspme.right.height != d.station.image_height)
    return makeError(dir + "/station.json: image size " + std::to_string(d.station.image_width) + "x" +
                     std::to_string(d.station.image_height) + " disagrees with calib/sspme.yml");
  if (fs::exists(dir + "/calib/sls.yml", ec)) {
    auto sls = readRigFile(dir + "/calib/sls.yml");
    if (!sls) return sls.error();
    d.sls = *sls;
  }
  if (fs::exists(dir + "/calib/robot.json", ec)) {
    auto j = readJson(dir + "/calib/robot.json", "panelmark-robot-calibration");
    if (!j) return j.error();
    if (!j->contains("robot_base_to_camR"))
      return makeError(dir + "/calib/robot.json: missing \"robot_base_to_camR\"");
    auto p = poseFromJson((*j)["robot_base_to_camR"], dir + "/calib/robot.json: robot_base_to_camR");
    if (!p) return p.error();
    d.robot_base_to_camR = *p;
  }
  auto frames = readFrames(dir + "/frames/frames.json");
  if (!frames) return frames.error();
  d.frames = *frames;
  if (d.frameCount() != d.station.frame_count)
    return makeError(dir + "/frames/frames.json: " + std::to_string(d.frameCount()) +
                     " frames, station.json says " + std::to_string(d.station.frame_count));
  auto check_clicks = [&](const std::string& path, Clicks& out) -> Status {
    auto c = readClicks(path);
    if (!c) return c.error();
    if (static_cast<int>(c->points.size()) != d.station.mf_count)
      return makeError(path + ": " + std::to_string(c->points.size()) + " clicks, station.json says " +
                       std::to_string(d.station.mf_count) + " MFs");
    out = *c;
    return {};
  };
  if (auto s = check_clicks(dir + "/init/mf_clicks.json", d.init_clicks); !s) return s.error();
  if (fs::exists(dir + "/sls", ec)) {
    if (auto s = check_clicks(dir + "/sls/mf_clicks.json", d.sls_clicks); !s) return s.error();
    auto defects = readDefects(dir + "/sls/defects.json");
    if (!defects) return defects.error();
    d.sls_defects = *defects;
  }
  return d;
}

}  // namespace pm
