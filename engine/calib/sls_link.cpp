#include "engine/calib/sls_link.h"

#include <chrono>
#include <cmath>

#include "engine/geometry/epipolar.h"
#include "engine/geometry/normalization.h"
#include "engine/geometry/rigid_motion.h"
#include "engine/geometry/triangulation.h"

namespace pm::calib {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

Status checkPair(const Points3& a, const Points3& b) {
  if (a.cols() != b.cols())
    return makeError("SLS link: " + std::to_string(a.cols()) + " SLS MFs but " +
                     std::to_string(b.cols()) + " CamR MFs");
  if (auto s = checkPointCloud(a, "SLS MF cloud"); !s) return s;
  return checkPointCloud(b, "CamR MF cloud");
}

}  // namespace

Expected<SlsLinkResult> estimateSlsLink(const Points3& sls, const Points3& camR) {
  const auto t0 = Clock::now();
  if (auto s = checkPair(sls, camR); !s) return s.error();
  auto T = estimateRigidArun(sls, camR);
  if (!T) return T.error();
  SlsLinkResult r;
  r.sls_left_to_camR = *T;
  r.transfer_errors = axisErrors<3>(T->applyAll(sls), camR);
  for (long i = 0; i < sls.cols(); ++i) r.points_used.push_back(int(i));
  r.elapsed_ms = msSince(t0);
  return r;
}

Expected<SlsLinkResult> estimateSlsLinkThreePoint(const Points3& sls, const Points3& camR,
                                                  const SlsLinkOptions& o) {
  const auto t0 = Clock::now();
  if (auto s = checkPair(sls, camR); !s) return s.error();
  auto ns = normalizeCloud(sls);
  auto nc = normalizeCloud(camR);
  if (!ns) return ns.error();
  if (!nc) return nc.error();
  // Rotation of the full set (in S_N the translation and scale are gone), then de-rotate the
  // CamR set onto the SLS one and take the displacement residuals of eq. (5.7).
  auto full = estimateRigidArun(ns->points, nc->points);
  if (!full) return full.error();
  const Points3 derotated = full->R.transpose() * nc->points;
  const long n = sls.cols();
  std::vector<double> residual(static_cast<size_t>(n));
  for (long i = 0; i < n; ++i) residual[size_t(i)] = (ns->points.col(i) - derotated.col(i)).cwiseAbs().sum();
  // The non-collinear triple with the smallest summed residual; collinearity judged in S_N by
  // the triangle area relative to the largest one of the set.
  auto area = [&](long a, long b, long c) {
    return 0.5 * (ns->points.col(b) - ns->points.col(a)).cross(ns->points.col(c) - ns->points.col(a)).norm();
  };
  double max_area = 0;
  for (long a = 0; a < n; ++a)
    for (long b = a + 1; b < n; ++b)
      for (long c = b + 1; c < n; ++c) max_area = std::max(max_area, area(a, b, c));
  double best = 1e300;
  long ba = -1, bb = -1, bc = -1;
  for (long a = 0; a < n; ++a)
    for (long b = a + 1; b < n; ++b)
      for (long c = b + 1; c < n; ++c) {
        if (area(a, b, c) < o.min_triangle_area_fraction * max_area) continue;
        const double s = residual[size_t(a)] + residual[size_t(b)] + residual[size_t(c)];
        if (s < best) { best = s; ba = a; bb = b; bc = c; }
      }
  if (ba < 0) return makeError("SLS link (three-point): every triple of MFs is nearly collinear");
  Points3 s3(3, 3), c3(3, 3);
  s3 << sls.col(ba), sls.col(bb), sls.col(bc);
  c3 << camR.col(ba), camR.col(bb), camR.col(bc);
  auto T = estimateRigidArun(s3, c3);
  if (!T) return T.error();
  SlsLinkResult r;
  r.sls_left_to_camR = *T;
  r.transfer_errors = axisErrors<3>(T->applyAll(sls), camR);
  r.points_used = {int(ba), int(bb), int(bc)};
  r.elapsed_ms = msSince(t0);
  return r;
}

Expected<Points3> triangulateSlsMfs(const StereoRig& sls, const Points2& left_px,
                                    const Points2& right_px, const SlsLinkOptions& o) {
  if (left_px.cols() != right_px.cols())
    return makeError("SLS MFs: " + std::to_string(left_px.cols()) + " left pixels but " +
                     std::to_string(right_px.cols()) + " right pixels");
  const Mat3 F = sls.fundamental();
  Points3 out(3, left_px.cols());
  for (long i = 0; i < left_px.cols(); ++i) {
    Vec2 xl = sls.left.undistort(Vec2(left_px.col(i)));
    Vec2 xr = sls.right.undistort(Vec2(right_px.col(i)));
    sampsonCorrect(F, xl, xr, o.sampson_iterations);
    auto X = triangulateLinear(sls, xl, xr);
    if (!X) return makeError("SLS MF " + std::to_string(i) + ": " + X.message());
    out.col(i) = sls.right_to_left.apply(*X);  // SLS rig frame (its CamR) -> SLS left camera
  }
  return out;
}

}  // namespace pm::calib
