#include "engine/calib/intrinsics_file.h"

#include <cmath>
#include <filesystem>

#include <opencv2/core.hpp>

#include "engine/calib/opencv_conversions.h"

namespace pm::calib {

Status writeCameraFile(const PinholeCamera& c, const std::string& name, const std::string& path) {
  const std::string tmp = path + ".tmp.yml";  // FileStorage picks the format from the extension
  try {
    cv::FileStorage fs(tmp, cv::FileStorage::WRITE);
    if (!fs.isOpened()) return makeError(path + ": cannot write the camera file");
    fs << "format" << kCameraFormat << "format_version" << 1 << "name" << name;
    fs << "image_width" << c.width << "image_height" << c.height;
    fs << "K" << cameraMatrix(c);
    fs << "distortion" << "[";
    for (double d : c.distortion) fs << d;
    fs << "]";
    fs.release();
  } catch (const cv::Exception& e) {
    return makeError(path + ": cannot write the camera file: " + e.what());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return makeError(path + ": cannot write the camera file: " + ec.message());
  return Status::success();
}

Expected<PinholeCamera> readCameraFile(const std::string& path) {
  if (!std::filesystem::exists(path)) return makeError("camera file '" + path + "': no such file");
  try {
    cv::FileStorage fs(path, cv::FileStorage::READ);
    if (!fs.isOpened()) return makeError("camera file '" + path + "': cannot open");
    if (std::string(fs["format"]) != kCameraFormat)
      return makeError("camera file '" + path + "': format is not '" + kCameraFormat + "'");
    PinholeCamera c;
    c.width = int(fs["image_width"]);
    c.height = int(fs["image_height"]);
    cv::Mat K;
    fs["K"] >> K;
    if (K.rows != 3 || K.cols != 3) return makeError("camera file '" + path + "': key 'K' must be 3x3");
    c.K = toMat3(K);
    for (const auto& n : fs["distortion"]) c.distortion.push_back(double(n));
    if (c.width <= 0 || c.height <= 0) return makeError("camera file '" + path + "': bad image size");
    if (!(c.K(0, 0) > 0) || !(c.K(1, 1) > 0) || !c.K.allFinite())
      return makeError("camera file '" + path + "': focal lengths must be positive");
    const size_t n = c.distortion.size();
    if (n != 0 && n != 4 && n != 5 && n != 8)
      return makeError("camera file '" + path + "': distortion must have 0, 4, 5 or 8 numbers");
    return c;
  } catch (const cv::Exception& e) {
    return makeError("camera file '" + path + "': " + e.what());
  }
}

}  // namespace pm::calib
