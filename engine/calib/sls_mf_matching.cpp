#include "engine/calib/sls_mf_matching.h"

#include <cmath>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "engine/geometry/epipolar.h"
#include "engine/tracking/lk_registration.h"
#include "engine/tracking/mf_refinement.h"

namespace pm::calib {

int SlsMfMatches::matchedCount() const {
  int n = 0;
  for (bool m : matched) n += m ? 1 : 0;
  return n;
}

namespace {

Expected<cv::Mat> grey(const cv::Mat& img, const PinholeCamera& cam, const char* which) {
  if (img.empty()) return makeError(std::string("SLS ") + which + " image is empty");
  if (img.cols != cam.width || img.rows != cam.height)
    return makeError(std::string("SLS ") + which + " image is " + std::to_string(img.cols) + "x" +
                     std::to_string(img.rows) + " but the SLS rig's camera is " + std::to_string(cam.width) +
                     "x" + std::to_string(cam.height));
  if (img.channels() == 1 && img.depth() == CV_8U) return img;
  if (img.depth() != CV_8U) return makeError(std::string("SLS ") + which + " image is not 8-bit");
  cv::Mat g;
  cv::cvtColor(img, g, img.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return g;
}

std::string fmt(const char* what, double v) {
  std::ostringstream s;
  s.precision(3);
  s << what << " " << v << " px";
  return s.str();
}

}  // namespace

Expected<SlsMfMatches> matchSlsMfs(const cv::Mat& left_in, const cv::Mat& right_in,
                                   const std::vector<Vec2>& clicks, const StereoRig& sls,
                                   const SlsMatchingOptions& o) {
  auto left = grey(left_in, sls.left, "left");
  if (!left) return left.error();
  auto right = grey(right_in, sls.right, "right");
  if (!right) return right.error();
  if (clicks.empty()) return makeError("SLS MF clicks: none given");
  for (size_t i = 0; i < clicks.size(); ++i)
    if (!std::isfinite(clicks[i].x()) || !std::isfinite(clicks[i].y()) || !sls.left.contains(clicks[i]))
      return makeError("SLS MF click " + std::to_string(i) + " (" + std::to_string(clicks[i].x()) + ", " +
                       std::to_string(clicks[i].y()) + ") is outside the SLS left image");
  const size_t n = clicks.size();
  SlsMfMatches out;
  out.left = refineMfs(*left, clicks, o.refinement).points;
  const LkMatches fwd = trackLk(*left, *right, out.left, o.stereo_lk);
  std::vector<Vec2> guess(n);
  for (size_t i = 0; i < n; ++i) guess[i] = fwd.valid[i] ? fwd.points[i] : out.left[i];
  out.right = refineMfs(*right, guess, o.refinement).points;
  const LkMatches back = trackLk(*right, *left, out.right, o.stereo_lk, out.left);
  const Mat3 F = sls.fundamental();
  out.matched.assign(n, false);
  out.why_not.assign(n, "");
  out.epipolar_px.assign(n, std::nan(""));
  for (size_t i = 0; i < n; ++i) {
    if (!fwd.valid[i]) {
      out.why_not[i] = "no LK match in the SLS right image";
      continue;
    }
    const double e = epipolarDistances(F, sls.left.undistort(out.left[i]), sls.right.undistort(out.right[i])).right_px;
    out.epipolar_px[i] = e;
    if (!(e <= o.max_epipolar_px)) {
      out.why_not[i] = fmt("right corner off the epipolar line by", e);
      continue;
    }
    const double b = back.valid[i] ? (back.points[i] - out.left[i]).norm() : std::nan("");
    if (!(b <= o.max_backward_px)) {
      out.why_not[i] = back.valid[i] ? fmt("LK back to the left image misses the MF by", b)
                                     : std::string("no LK match back in the SLS left image");
      continue;
    }
    out.matched[i] = true;
  }
  return out;
}

}  // namespace pm::calib
