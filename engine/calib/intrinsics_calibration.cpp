#include "engine/calib/intrinsics_calibration.h"

#include <cmath>

#include <opencv2/calib3d.hpp>

#include "engine/calib/opencv_conversions.h"

namespace pm::calib {

double viewRms(const PinholeCamera& camera, const RigidTransform& pose,
               const std::vector<cv::Point3f>& model, const std::vector<cv::Point2f>& corners) {
  double sum = 0.0;
  for (size_t i = 0; i < model.size(); ++i) {
    const Vec3 X = pose.apply(Vec3(model[i].x, model[i].y, model[i].z));
    const Vec2 d = camera.project(X) - Vec2(corners[i].x, corners[i].y);
    sum += d.squaredNorm();
  }
  return model.empty() ? 0.0 : std::sqrt(sum / double(model.size()));
}

namespace {

int flagsFor(const IntrinsicsOptions& o) {
  int f = 0;
  if (o.model == DistortionModel::Rational) f |= cv::CALIB_RATIONAL_MODEL;
  return f;
}

struct Solved {
  PinholeCamera camera;
  double rms = 0;
  std::vector<RigidTransform> poses;
};

Solved solve(const std::vector<const BoardDetection*>& views, const BoardSpec& board,
             const IntrinsicsOptions& o) {
  const auto model = boardModelPoints(board);
  std::vector<std::vector<cv::Point3f>> obj(views.size(), model);
  std::vector<std::vector<cv::Point2f>> img;
  for (const auto* v : views) img.push_back(v->corners);
  cv::Mat K, dist;
  std::vector<cv::Mat> rvecs, tvecs;
  Solved s;
  s.rms = cv::calibrateCamera(obj, img, views.front()->image_size, K, dist, rvecs, tvecs,
                              flagsFor(o),
                              cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                               o.max_iterations, o.epsilon));
  s.camera = toCamera(K, dist, views.front()->image_size);
  for (size_t i = 0; i < rvecs.size(); ++i) s.poses.push_back(fromRodrigues(rvecs[i], tvecs[i]));
  return s;
}

}  // namespace

Expected<IntrinsicsResult> calibrateIntrinsics(const std::vector<BoardDetection>& views,
                                               const BoardSpec& board,
                                               const IntrinsicsOptions& o) {
  if (int(views.size()) < o.min_views)
    return makeError("too few checkerboard views: " + std::to_string(views.size()) +
                     " usable, at least " + std::to_string(o.min_views) + " needed");
  for (const auto& v : views) {
    if (v.image_size != views.front().image_size)
      return makeError(v.source + ": image size " + std::to_string(v.image_size.width) + "x" +
                       std::to_string(v.image_size.height) + " differs from " +
                       views.front().source + "'s");
    if (int(v.corners.size()) != board.cornerCount())
      return makeError(v.source + ": " + std::to_string(v.corners.size()) + " corners, expected " +
                       std::to_string(board.cornerCount()));
  }
  std::vector<const BoardDetection*> used;
  for (const auto& v : views) used.push_back(&v);
  Solved s = solve(used, board, o);
  const auto model = boardModelPoints(board);

  IntrinsicsResult r;
  std::vector<double> rms;
  for (size_t i = 0; i < used.size(); ++i)
    rms.push_back(viewRms(s.camera, s.poses[i], model, used[i]->corners));
  std::vector<std::string> reasons;
  const auto out = outlierViews(rms, o.rejection, &reasons);
  std::vector<char> rejected(views.size(), 0);
  if (!out.empty()) {
    if (int(views.size() - out.size()) < o.min_views)
      return makeError("too few checkerboard views after rejecting " + std::to_string(out.size()) +
                       " outlier views: at least " + std::to_string(o.min_views) + " needed");
    for (size_t k = 0; k < out.size(); ++k) {
      rejected[size_t(out[k])] = 1;
      r.rejected.push_back({views[size_t(out[k])].source, reasons[k]});
    }
    used.clear();
    for (size_t i = 0; i < views.size(); ++i)
      if (!rejected[i]) used.push_back(&views[i]);
    s = solve(used, board, o);
  }
  r.camera = s.camera;
  r.rms_px = s.rms;
  r.views_used = int(used.size());
  r.board_poses = s.poses;
  std::vector<std::vector<cv::Point2f>> corner_sets;
  size_t k = 0;
  for (size_t i = 0; i < views.size(); ++i) {
    ViewResidual vr{views[i].source, 0.0, !rejected[i]};
    if (vr.used) {
      vr.rms_px = viewRms(s.camera, s.poses[k++], model, views[i].corners);
      corner_sets.push_back(views[i].corners);
    } else {
      // Residual of the rejected view under the final intrinsics, for the report.
      cv::Mat rvec, tvec;
      cv::solvePnP(model, views[i].corners, cameraMatrix(s.camera), distortionVector(s.camera),
                   rvec, tvec);
      vr.rms_px = viewRms(s.camera, fromRodrigues(rvec, tvec), model, views[i].corners);
    }
    r.views.push_back(vr);
  }
  r.coverage = imageCoverage(corner_sets, views.front().image_size);
  return r;
}

}  // namespace pm::calib
