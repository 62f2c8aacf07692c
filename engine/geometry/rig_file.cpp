#include "engine/geometry/rig_file.h"

#include <cmath>
#include <filesystem>

#include <opencv2/core.hpp>

namespace pm {
namespace {

// A small reader that remembers which file it reads, so every error names file and key.
class RigReader {
 public:
  explicit RigReader(std::string path) : path_(std::move(path)) {}

  Error missing(const std::string& key) const {
    return makeError("calibration file '" + path_ + "': missing key '" + key + "'");
  }
  Error bad(const std::string& key, const std::string& why) const {
    return makeError("calibration file '" + path_ + "': key '" + key + "' " + why);
  }

  Expected<double> number(const cv::FileNode& parent, const std::string& prefix,
                          const std::string& key) const {
    const cv::FileNode n = parent[key];
    if (n.empty() || n.isNone()) return missing(prefix + key);
    if (!n.isReal() && !n.isInt()) return bad(prefix + key, "is not a number");
    return static_cast<double>(n);
  }

  Expected<cv::Mat> matrix(const cv::FileNode& parent, const std::string& prefix,
                           const std::string& key, int rows, int cols) const {
    const cv::FileNode n = parent[key];
    if (n.empty() || n.isNone()) return missing(prefix + key);
    cv::Mat m;
    try {
      n >> m;
    } catch (const cv::Exception&) {
      return bad(prefix + key, "is not an OpenCV matrix");
    }
    if (m.rows != rows || m.cols != cols)
      return bad(prefix + key, "must be " + std::to_string(rows) + "x" + std::to_string(cols) +
                                   ", found " + std::to_string(m.rows) + "x" +
                                   std::to_string(m.cols));
    m.convertTo(m, CV_64F);
    return m;
  }

  Expected<PinholeCamera> camera(const cv::FileNode& root, const std::string& key) const {
    const cv::FileNode n = root[key];
    if (n.empty() || !n.isMap()) return missing(key);
    const std::string p = key + ".";
    PinholeCamera cam;
    auto w = number(n, p, "image_width");
    if (!w) return w.error();
    auto h = number(n, p, "image_height");
    if (!h) return h.error();
    cam.width = static_cast<int>(*w);
    cam.height = static_cast<int>(*h);
    auto K = matrix(n, p, "K", 3, 3);
    if (!K) return K.error();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) cam.K(r, c) = K->at<double>(r, c);
    const cv::FileNode d = n["distortion"];
    if (d.empty() || d.isNone()) return missing(p + "distortion");
    if (!d.isSeq()) return bad(p + "distortion", "must be a sequence of numbers");
    for (const auto& v : d) {
      if (!v.isReal() && !v.isInt()) return bad(p + "distortion", "must be a sequence of numbers");
      cam.distortion.push_back(static_cast<double>(v));
    }
    const size_t nd = cam.distortion.size();
    if (nd != 0 && nd != 4 && nd != 5 && nd != 8)
      return bad(p + "distortion", "must have 0, 4, 5 or 8 coefficients, found " +
                                       std::to_string(nd));
    return cam;
  }

 private:
  std::string path_;
};

void writeCamera(cv::FileStorage& fs, const char* key, const PinholeCamera& cam) {
  fs << key << "{";
  fs << "image_width" << cam.width << "image_height" << cam.height;
  cv::Mat K(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) K.at<double>(r, c) = cam.K(r, c);
  fs << "K" << K;
  fs << "distortion" << "[:";
  for (double v : cam.distortion) fs << v;
  fs << "]";
  fs << "}";
}

}  // namespace

Status validateRig(const StereoRig& rig, const std::string& source) {
  auto fail = [&](const std::string& why) { return makeError(source + ": " + why); };
  for (const auto* cam : {&rig.left, &rig.right}) {
    const char* which = cam == &rig.left ? "left" : "right";
    if (cam->width <= 0 || cam->height <= 0)
      return fail(std::string(which) + " image size must be positive");
    if (!cam->K.allFinite() || !(cam->K(0, 0) > 0) || !(cam->K(1, 1) > 0))
      return fail(std::string(which) + " focal lengths must be positive");
    if (cam->K(0, 2) < 0 || cam->K(0, 2) > cam->width || cam->K(1, 2) < 0 ||
        cam->K(1, 2) > cam->height)
      return fail(std::string(which) + " principal point lies outside the image");
    for (double d : cam->distortion)
      if (!std::isfinite(d)) return fail(std::string(which) + " distortion is not finite");
  }
  const Mat3& R = rig.right_to_left.R;
  if (!R.allFinite() || (R * R.transpose() - Mat3::Identity()).norm() > 1e-6 ||
      R.determinant() < 0)
    return fail("R_LR is not a rotation matrix");
  if (!rig.right_to_left.t.allFinite() || !(rig.baseline() > 1e-6))
    return fail("t_LR must be a finite, non-zero baseline");
  return {};
}

Expected<StereoRig> readRigFile(const std::string& path) {
  if (!std::filesystem::exists(path))
    return makeError("calibration file '" + path + "': no such file");
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML))
      return makeError("calibration file '" + path + "': cannot be opened as YAML");
  } catch (const cv::Exception& e) {
    return makeError("calibration file '" + path + "': not a valid OpenCV YAML file (" +
                     e.msg + ")");
  }
  const RigReader rd(path);
  const cv::FileNode root = fs.root();
  const cv::FileNode format = root["format"];
  if (format.empty() || format.isNone()) return rd.missing("format");
  if (!format.isString() || static_cast<std::string>(format) != kRigFormat)
    return rd.bad("format", std::string("must be '") + kRigFormat + "'");
  auto version = rd.number(root, "", "format_version");
  if (!version) return version.error();
  if (static_cast<int>(*version) != kRigFormatVersion)
    return rd.bad("format_version", "is " + std::to_string(static_cast<int>(*version)) +
                                        ", this build reads version " +
                                        std::to_string(kRigFormatVersion));
  StereoRig rig;
  if (const cv::FileNode n = root["name"]; n.isString()) rig.name = static_cast<std::string>(n);
  auto left = rd.camera(root, "left");
  if (!left) return left.error();
  auto right = rd.camera(root, "right");
  if (!right) return right.error();
  rig.left = std::move(*left);
  rig.right = std::move(*right);
  auto R = rd.matrix(root, "", "R_LR", 3, 3);
  if (!R) return R.error();
  auto t = rd.matrix(root, "", "t_LR", 3, 1);
  if (!t) return t.error();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) rig.right_to_left.R(r, c) = R->at<double>(r, c);
    rig.right_to_left.t(r) = t->at<double>(r, 0);
  }
  if (auto s = validateRig(rig, "calibration file '" + path + "'"); !s) return s.error();
  return rig;
}

Status writeRigFile(const StereoRig& rig, const std::string& path) {
  if (auto s = validateRig(rig, "rig '" + rig.name + "'"); !s) return s;
  // Write next to the target and rename, so a crash never leaves half a calibration file.
  const std::string tmp = path + ".tmp";
  try {
    cv::FileStorage fs(tmp, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) return makeError("calibration file '" + path + "': cannot be written");
    fs << "format" << kRigFormat << "format_version" << kRigFormatVersion;
    fs << "name" << rig.name;
    writeCamera(fs, "left", rig.left);
    writeCamera(fs, "right", rig.right);
    cv::Mat R(3, 3, CV_64F), t(3, 1, CV_64F);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) R.at<double>(r, c) = rig.right_to_left.R(r, c);
      t.at<double>(r, 0) = rig.right_to_left.t(r);
    }
    fs << "R_LR" << R << "t_LR" << t;
    fs.release();
  } catch (const cv::Exception& e) {
    return makeError("calibration file '" + path + "': cannot be written (" + e.msg + ")");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return makeError("calibration file '" + path + "': cannot be written (" + ec.message() + ")");
  return {};
}

}  // namespace pm
