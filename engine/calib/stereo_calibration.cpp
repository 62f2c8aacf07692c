#include "engine/calib/stereo_calibration.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "engine/calib/opencv_conversions.h"
#include "engine/calib/sample_epipolar_error.h"

namespace pm::calib {
namespace {

std::string pairName(const BoardDetection& l, const BoardDetection& r) {
  return l.source + " + " + r.source;
}

struct Joint {
  StereoRig rig;
  double rms = 0.0;
  std::vector<double> rms_left, rms_right;  // per pair
};

Joint joint(const std::vector<const BoardDetection*>& L, const std::vector<const BoardDetection*>& R,
            const BoardSpec& board, const PinholeCamera& camL, const PinholeCamera& camR,
            const StereoCalibrationOptions& o) {
  const auto model = boardModelPoints(board);
  std::vector<std::vector<cv::Point3f>> obj(L.size(), model);
  std::vector<std::vector<cv::Point2f>> pl, pr;
  for (size_t i = 0; i < L.size(); ++i) {
    pl.push_back(L[i]->corners);
    pr.push_back(R[i]->corners);
  }
  cv::Mat K1 = cameraMatrix(camR), D1 = distortionVector(camR);
  cv::Mat K2 = cameraMatrix(camL), D2 = distortionVector(camL);
  int flags = o.refine_intrinsics ? cv::CALIB_USE_INTRINSIC_GUESS : cv::CALIB_FIX_INTRINSIC;
  if (o.intrinsics.model == DistortionModel::Rational) flags |= cv::CALIB_RATIONAL_MODEL;
  cv::Mat Rm, T, E, F, perView;
  Joint j;
  j.rms = cv::stereoCalibrate(obj, pr, pl, K1, D1, K2, D2, R.front()->image_size, Rm, T, E, F,
                              perView, flags,
                              cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                               o.max_iterations, o.epsilon));
  j.rig.name = "sspme";
  j.rig.right = toCamera(K1, D1, R.front()->image_size);
  j.rig.left = toCamera(K2, D2, L.front()->image_size);
  j.rig.right_to_left = {toMat3(Rm), toVec3(T)};
  for (int i = 0; i < perView.rows; ++i) {
    j.rms_right.push_back(perView.at<double>(i, 0));
    j.rms_left.push_back(perView.at<double>(i, 1));
  }
  return j;
}

double rmsOf(const std::vector<double>& per_view) {
  double s = 0.0;
  for (double v : per_view) s += v * v;  // equal corner counts: the mean of squares is exact
  return per_view.empty() ? 0.0 : std::sqrt(s / double(per_view.size()));
}

}  // namespace

Expected<StereoCalibrationResult> calibrateStereo(const std::vector<BoardDetection>& left,
                                                  const std::vector<BoardDetection>& right,
                                                  const BoardSpec& board,
                                                  const StereoCalibrationOptions& o) {
  if (left.size() != right.size())
    return makeError("stereo calibration: " + std::to_string(left.size()) + " left views but " +
                     std::to_string(right.size()) + " right views");
  StereoCalibrationResult r;
  r.pairs_given = int(left.size());
  if (int(left.size()) < o.min_pairs)
    return makeError("too few checkerboard pairs: " + std::to_string(left.size()) +
                     " usable, at least " + std::to_string(o.min_pairs) + " needed");
  auto monoL = calibrateIntrinsics(left, board, o.intrinsics);
  if (!monoL) return makeError("CamL intrinsics: " + monoL.message());
  auto monoR = calibrateIntrinsics(right, board, o.intrinsics);
  if (!monoR) return makeError("CamR intrinsics: " + monoR.message());
  r.left_mono = *monoL;
  r.right_mono = *monoR;

  std::vector<char> keep(left.size(), 1);
  for (size_t i = 0; i < left.size(); ++i) {
    const auto& vl = monoL->views[i];
    const auto& vr = monoR->views[i];
    if (!vl.used || !vr.used) {
      keep[i] = 0;
      std::string why;
      for (const auto& rej : monoL->rejected)
        if (rej.source == left[i].source) why += "CamL " + rej.reason;
      for (const auto& rej : monoR->rejected)
        if (rej.source == right[i].source) why += std::string(why.empty() ? "" : "; ") + "CamR " + rej.reason;
      r.rejected.push_back({pairName(left[i], right[i]), why});
    }
  }
  auto collect = [&](std::vector<const BoardDetection*>& L, std::vector<const BoardDetection*>& R,
                     std::vector<size_t>& idx) {
    L.clear(); R.clear(); idx.clear();
    for (size_t i = 0; i < left.size(); ++i)
      if (keep[i]) { L.push_back(&left[i]); R.push_back(&right[i]); idx.push_back(i); }
  };
  std::vector<const BoardDetection*> L, R;
  std::vector<size_t> idx;
  collect(L, R, idx);
  if (int(L.size()) < o.min_pairs)
    return makeError("too few checkerboard pairs after rejecting outlier views: " +
                     std::to_string(L.size()) + ", at least " + std::to_string(o.min_pairs) + " needed");
  Joint j = joint(L, R, board, monoL->camera, monoR->camera, o);

  std::vector<double> pair_rms;
  for (size_t i = 0; i < L.size(); ++i)
    pair_rms.push_back(std::sqrt(0.5 * (j.rms_left[i] * j.rms_left[i] + j.rms_right[i] * j.rms_right[i])));
  std::vector<std::string> reasons;
  const auto out = outlierViews(pair_rms, o.rejection, &reasons);
  if (!out.empty() && int(L.size() - out.size()) >= o.min_pairs) {
    for (size_t k = 0; k < out.size(); ++k) {
      const size_t i = idx[size_t(out[k])];
      keep[i] = 0;
      r.rejected.push_back({pairName(left[i], right[i]), "stereo " + reasons[k]});
    }
    collect(L, R, idx);
    j = joint(L, R, board, monoL->camera, monoR->camera, o);
  }

  r.rig = j.rig;
  r.pairs_used = int(L.size());
  r.rms_stereo_px = j.rms;
  r.rms_left_px = rmsOf(j.rms_left);
  r.rms_right_px = rmsOf(j.rms_right);
  std::vector<std::vector<cv::Point2f>> cl, cr;
  for (size_t i = 0; i < L.size(); ++i) {
    cl.push_back(L[i]->corners);
    cr.push_back(R[i]->corners);
  }
  const auto epi = sampleEpipolarError(r.rig, cl, cr);
  r.epipolar_mean_px = epi.mean_px;
  for (size_t i = 0; i < L.size(); ++i)
    r.views.push_back({L[i]->source, R[i]->source, j.rms_left[i], j.rms_right[i], epi.per_view_px[i]});
  return r;
}

Expected<DetectedPairs> detectPairs(const std::vector<std::string>& left_files,
                                    const std::vector<std::string>& right_files,
                                    const BoardSpec& board, const CornerDetectionOptions& o) {
  if (left_files.size() != right_files.size())
    return makeError("stereo image lists differ in length: " + std::to_string(left_files.size()) +
                     " left, " + std::to_string(right_files.size()) + " right");
  DetectedPairs d;
  for (size_t i = 0; i < left_files.size(); ++i) {
    const cv::Mat gl = cv::imread(left_files[i], cv::IMREAD_GRAYSCALE);
    if (gl.empty()) return makeError(left_files[i] + ": cannot read the image (missing or not an image)");
    const cv::Mat gr = cv::imread(right_files[i], cv::IMREAD_GRAYSCALE);
    if (gr.empty()) return makeError(right_files[i] + ": cannot read the image (missing or not an image)");
    auto l = detectCheckerboard(gl, board, left_files[i], o);
    auto r = detectCheckerboard(gr, board, right_files[i], o);
    if (l && r) {
      // The canonical order of each view can still disagree between two views of a rotated
      // board; the two cameras of a rig are similarly oriented, so the first-to-last corner
      // directions must agree.
      const cv::Point2f dl = l->corners.back() - l->corners.front();
      const cv::Point2f dr = r->corners.back() - r->corners.front();
      if (dl.dot(dr) < 0) std::reverse(r->corners.begin(), r->corners.end());
      d.left.push_back(std::move(*l));
      d.right.push_back(std::move(*r));
    } else {
      d.rejected.push_back({left_files[i] + " + " + right_files[i], !l ? l.message() : r.message()});
    }
  }
  return d;
}

}  // namespace pm::calib
