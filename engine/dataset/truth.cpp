#include "engine/dataset/truth.h"

#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "engine/dataset/dataset.h"
#include "engine/dataset/json_io.h"

namespace pm {
namespace {

using namespace dataset_json;

Expected<TruthPose> poseBlock(const json& j, const std::string& where) {
  TruthPose p;
  for (const char* key : {"panel_pose", "mf_left", "mf_right", "mf_3d"})
    if (!j.contains(key)) return makeError(where + ": missing \"" + key + "\"");
  auto pose = poseFromJson(j["panel_pose"], where + ".panel_pose");
  if (!pose) return pose.error();
  p.panel_pose = *pose;
  auto l = pixelsFromJson(j["mf_left"], where + ".mf_left");
  if (!l) return l.error();
  auto r = pixelsFromJson(j["mf_right"], where + ".mf_right");
  if (!r) return r.error();
  auto x = pointsFromJson(j["mf_3d"], where + ".mf_3d");
  if (!x) return x.error();
  p.mf_left = *l;
  p.mf_right = *r;
  p.mf_3d = *x;
  if (p.mf_left.size() != p.mf_right.size() || static_cast<Eigen::Index>(p.mf_left.size()) != p.mf_3d.cols())
    return makeError(where + ": mf_left, mf_right and mf_3d have different lengths");
  return p;
}

Expected<std::vector<bool>> bools(const json& j, size_t n, const std::string& where) {
  if (!j.is_array() || j.size() != n)
    return makeError(where + ": expected " + std::to_string(n) + " booleans");
  std::vector<bool> v;
  for (const auto& b : j) {
    if (!b.is_boolean()) return makeError(where + ": expected booleans");
    v.push_back(b.get<bool>());
  }
  return v;
}

}  // namespace

Expected<cv::Mat> Truth::loadMask(int index, View view) const {
  const std::string path = dir + "/truth/masks/" + frameFileName(index, view);
  if (!std::filesystem::exists(path)) return makeError(path + ": missing");
  cv::Mat m = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (m.empty()) return makeError(path + ": not a readable image");
  return m;
}

Expected<Truth> openTruth(const std::string& dir) {
  Truth t;
  t.dir = dir;
  const std::string base = dir + "/truth/";
  auto init = readJson(base + "init.json", "panelmark-truth-init");
  if (!init) return init.error();
  auto ip = poseBlock(*init, base + "init.json");
  if (!ip) return ip.error();
  t.init = *ip;
  t.init_t = init->value("t", 0.0);

  auto sls = readJson(base + "sls.json", "panelmark-truth-sls");
  if (!sls) return sls.error();
  auto sp = poseBlock(*sls, base + "sls.json");
  if (!sp) return sp.error();
  t.sls = *sp;

  auto tr = readJson(base + "transforms.json", "panelmark-truth-transforms");
  if (!tr) return tr.error();
  for (const char* key : {"robot_base_to_camR", "sls_left_to_camR"})
    if (!tr->contains(key)) return makeError(base + "transforms.json: missing \"" + std::string(key) + "\"");
  auto rb = poseFromJson((*tr)["robot_base_to_camR"], base + "transforms.json: robot_base_to_camR");
  if (!rb) return rb.error();
  auto sl = poseFromJson((*tr)["sls_left_to_camR"], base + "transforms.json: sls_left_to_camR");
  if (!sl) return sl.error();
  t.robot_base_to_camR = *rb;
  t.sls_left_to_camR = *sl;

  auto model = readJson(base + "model.json", "panelmark-truth-model");
  if (!model) return model.error();
  if (!model->contains("mf") || !model->contains("defects"))
    return makeError(base + "model.json: missing \"mf\" or \"defects\"");
  auto mf = pointsFromJson((*model)["mf"], base + "model.json: mf");
  if (!mf) return mf.error();
  t.mf_model = *mf;
  for (size_t i = 0; i < (*model)["defects"].size(); ++i) {
    auto d = pointsFromJson((*model)["defects"][i], base + "model.json: defects[" + std::to_string(i) + "]");
    if (!d) return d.error();
    t.defects_model.push_back(*d);
  }
  const size_t n = static_cast<size_t>(t.mf_model.cols());

  auto fr = readJson(base + "frames.json", "panelmark-truth-frames");
  if (!fr) return fr.error();
  if (!fr->contains("frames") || !(*fr)["frames"].is_array())
    return makeError(base + "frames.json: missing array \"frames\"");
  for (size_t i = 0; i < (*fr)["frames"].size(); ++i) {
    const auto& f = (*fr)["frames"][i];
    const std::string where = base + "frames.json: frames[" + std::to_string(i) + "]";
    TruthFrame tf;
    auto pose = poseBlock(f, where);
    if (!pose) return pose.error();
    tf.pose = *pose;
    if (tf.pose.mf_left.size() != n) return makeError(where + ": MF count differs from model.json");
    for (const char* key : {"index", "t", "visible_left", "visible_right", "motion", "from_init", "defects_3d"})
      if (!f.contains(key)) return makeError(where + ": missing \"" + std::string(key) + "\"");
    tf.index = f["index"].get<int>();
    tf.t = f["t"].get<double>();
    tf.repeated = f.value("repeated", false);
    tf.conveyor_s = f.value("conveyor_s", 0.0);
    auto vl = bools(f["visible_left"], n, where + ".visible_left");
    if (!vl) return vl.error();
    auto vr = bools(f["visible_right"], n, where + ".visible_right");
    if (!vr) return vr.error();
    tf.visible_left = *vl;
    tf.visible_right = *vr;
    auto m = poseFromJson(f["motion"], where + ".motion");
    if (!m) return m.error();
    tf.motion = *m;
    auto fi = poseFromJson(f["from_init"], where + ".from_init");
    if (!fi) return fi.error();
    tf.from_init = *fi;
    for (size_t k = 0; k < f["defects_3d"].size(); ++k) {
      auto d = pointsFromJson(f["defects_3d"][k], where + ".defects_3d[" + std::to_string(k) + "]");
      if (!d) return d.error();
      tf.defects_3d.push_back(*d);
    }
    t.frames.push_back(std::move(tf));
  }
  return t;
}

}  // namespace pm
