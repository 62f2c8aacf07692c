#include "engine/tracking/reinitialization_controller.h"

#include <algorithm>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/tracking/coarse_gate.h"
#include "engine/tracking/lk_registration.h"
#include "engine/tracking/mf_refinement.h"
#include "engine/tracking/stereo_initialization.h"
#include "engine/tracking/topology_buffers.h"

namespace pm {
namespace {

Expected<cv::Mat> greyOf(const cv::Mat& m, const cv::Mat& like, const char* name) {
  if (m.empty()) return makeError(std::string("re-initialization: the ") + name + " frame is empty");
  if (m.size() != like.size()) {
    std::ostringstream s;
    s << "re-initialization: the " << name << " frame is " << m.cols << "x" << m.rows
      << " but the panel type's initialization frame is " << like.cols << "x" << like.rows;
    return makeError(s.str());
  }
  if (m.type() == CV_8UC1) return m;
  if (m.type() == CV_8UC3) {
    cv::Mat g;
    cv::cvtColor(m, g, cv::COLOR_BGR2GRAY);
    return g;
  }
  return makeError(std::string("re-initialization: the ") + name + " frame is not 8-bit grey or BGR");
}

Vec2 applyH(const Mat3& H, const Vec2& p) { return (H * p.homogeneous()).hnormalized(); }

// Robust init -> current mapping from the valid matches: homography (RANSAC), else affine
// (RANSAC), else the median translation. Returns false when nothing can be fitted.
bool fitAlignment(const std::vector<Vec2>& from, const std::vector<Vec2>& to,
                  const std::vector<bool>& valid, const ReinitializationOptions& o, Mat3& H) {
  std::vector<cv::Point2f> a, b;
  for (size_t i = 0; i < from.size(); ++i)
    if (valid[i]) {
      a.emplace_back(static_cast<float>(from[i].x()), static_cast<float>(from[i].y()));
      b.emplace_back(static_cast<float>(to[i].x()), static_cast<float>(to[i].y()));
    }
  auto inliers = [](const cv::Mat& mask) { return mask.empty() ? 0 : cv::countNonZero(mask); };
  if (static_cast<int>(a.size()) >= std::max(4, o.alignment_min_inliers)) {
    cv::Mat mask;
    cv::Mat h = cv::findHomography(a, b, cv::RANSAC, o.alignment_inlier_px, mask, 2000, 0.999);
    if (!h.empty() && inliers(mask) >= o.alignment_min_inliers) {
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) H(r, c) = h.at<double>(r, c);
      if (std::abs(H(2, 2)) > 1e-12) { H /= H(2, 2); return true; }
    }
  }
  if (a.size() >= 3) {
    cv::Mat mask;
    cv::Mat m = cv::estimateAffine2D(a, b, mask, cv::RANSAC, o.alignment_inlier_px);
    if (!m.empty() && inliers(mask) >= 3) {
      H.setIdentity();
      for (int r = 0; r < 2; ++r)
        for (int c = 0; c < 3; ++c) H(r, c) = m.at<double>(r, c);
      return true;
    }
  }
  if (a.empty()) return false;
  std::vector<float> dx, dy;
  for (size_t i = 0; i < a.size(); ++i) { dx.push_back(b[i].x - a[i].x); dy.push_back(b[i].y - a[i].y); }
  std::nth_element(dx.begin(), dx.begin() + dx.size() / 2, dx.end());
  std::nth_element(dy.begin(), dy.begin() + dy.size() / 2, dy.end());
  H.setIdentity();
  H(0, 2) = dx[dx.size() / 2];
  H(1, 2) = dy[dy.size() / 2];
  return true;
}

struct ViewRegistration {
  std::vector<Vec2> points;     // gated, before Shi-Tomasi
  std::vector<Vec2> reference;  // topology the gate checked against
  std::vector<bool> accepted;   // the registration match was kept by the gate
  Mat3 H = Mat3::Identity();
  bool winner = false;
};

// Registration of one view's init frame to its current frame (4.2.2) with the coarse alignment
// and the coarse gate (5.4.3.2).
Expected<ViewRegistration> registerView(const cv::Mat& init, const cv::Mat& cur,
                                        const std::vector<Vec2>& init_mfs,
                                        const ReinitializationOptions& o, View view,
                                        std::vector<SupervisionEvent>* events) {
  const size_t n = init_mfs.size();
  const char* name = viewName(view);
  LkMatches m = trackLk(init, cur, init_mfs, o.registration_lk);
  const auto count = [](const std::vector<bool>& v) { return std::count(v.begin(), v.end(), true); };
  ViewRegistration out;
  std::vector<Vec2> from = init_mfs;      // where the matches start, in the frame they are from
  std::vector<Vec2> reference = init_mfs;
  if (o.coarse_alignment) {
    for (int it = 0; it < o.alignment_iterations; ++it) {
      // The fit uses matches in current-frame pixels against init-frame MFs.
      Mat3 H;
      if (!fitAlignment(init_mfs, m.points, m.valid, o, H)) {
        return makeError(std::string("re-initialization: no MF of the ") + name +
                         " view could be registered to the current frame (" +
                         std::to_string(count(m.valid)) + " of " + std::to_string(n) + " matched)");
      }
      out.H = H;
      std::vector<Vec2> pred(n);
      for (size_t i = 0; i < n; ++i) pred[i] = applyH(H, init_mfs[i]);
      const cv::Rect roi = mfRoi(pred, o.alignment_margin_px, cur.size());
      if (roi.area() == 0)
        return makeError(std::string("re-initialization: the ") + name +
                         " alignment moves every MF out of the image");
      Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
      T(0, 2) = -roi.x;
      T(1, 2) = -roi.y;
      cv::Mat Hcv(3, 3, CV_64F);
      const Mat3 TH = T * H;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) Hcv.at<double>(r, c) = TH(r, c);
      cv::Mat warped;
      cv::warpPerspective(init, warped, Hcv, roi.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
      const Vec2 off(roi.x, roi.y);
      std::vector<Vec2> local(n);
      for (size_t i = 0; i < n; ++i) local[i] = pred[i] - off;
      LkMatches m2 = trackLk(warped, cur(roi), local, o.refine_lk, local);
      for (size_t i = 0; i < n; ++i) m2.points[i] += off;
      m = std::move(m2);
      from = pred;
      reference = pred;
    }
  }
  for (size_t i = 0; i < n; ++i)
    if (!m.valid[i] && events) {
      std::ostringstream s;
      s << "registration LK residual " << m.residual[i];
      events->push_back({"lk_rejected", view, static_cast<int>(i), s.str()});
    }
  const GateResult g = coarseGate(reference, from, m.points, m.valid, o.gate, view, events);
  if (!g.winner_found && count(m.valid) < static_cast<long>(n))
    return makeError(std::string("re-initialization: no winning MF pair in the ") + name +
                     " view and " + std::to_string(n - count(m.valid)) + " MF(s) unregistered");
  out.points = g.points;
  out.reference = reference;
  out.accepted = g.accepted;
  out.winner = g.winner_found;
  return out;
}

}  // namespace

Expected<ReinitializationResult> reinitialize(const InitializationData& init, const StereoRig& rig,
                                              const cv::Mat& left, const cv::Mat& right,
                                              const ReinitializationOptions& o) {
  const int n = init.mfCount();
  if (n < 3) return makeError("re-initialization: the initialization data has fewer than 3 MFs");
  if (init.init_left.empty() || init.init_right.empty())
    return makeError("re-initialization: the initialization frames are missing");
  auto gl = greyOf(left, init.init_left, "left");
  if (!gl) return gl.error();
  auto gr = greyOf(right, init.init_right, "right");
  if (!gr) return gr.error();

  ReinitializationResult res;
  // CamL first (5.4.3.2).
  auto rl = registerView(init.init_left, *gl, init.mf_left, o, View::Left, &res.events);
  if (!rl) return rl.error();
  const RefinedMfs fl = refineMfs(*gl, rl->points, o.refinement);
  // CamR: registered to its own init frame; the coarse alignment predicts CamR's topology. The
  // refined CamL result then guides every CamR MF the gate did not keep: stereo LK from the
  // current CamL MF (the set-up's 7-level, 7x7 matching), started at the gate's estimate.
  auto rr = registerView(init.init_right, *gr, init.mf_right, o, View::Right, &res.events);
  if (!rr) return rr.error();
  {
    std::vector<int> redo;
    std::vector<Vec2> from, guess;
    for (int i = 0; i < n; ++i)
      if (!rr->accepted[i]) { redo.push_back(i); from.push_back(fl.points[i]); guess.push_back(rr->points[i]); }
    if (!redo.empty()) {
      const LkMatches s = trackLk(*gl, *gr, from, o.stereo_lk, guess);
      for (size_t k = 0; k < redo.size(); ++k)
        if (s.valid[k] && (s.points[k] - guess[k]).cwiseAbs().maxCoeff() <= o.refinement.window_px) {
          rr->points[redo[k]] = s.points[k];
          res.events.push_back({"stereo_guided", View::Right, redo[k], "matched from the CamL re-init MF"});
        }
    }
  }
  const RefinedMfs fr = refineMfs(*gr, rr->points, o.refinement);
  for (int i = 0; i < n; ++i) {
    if (!fl.refined[i]) res.events.push_back({"not_refined", View::Left, i, "no Shi-Tomasi corner in the 9x9 window"});
    if (!fr.refined[i]) res.events.push_back({"not_refined", View::Right, i, "no Shi-Tomasi corner in the 9x9 window"});
  }
  res.homography_left = rl->H;
  res.homography_right = rr->H;
  // Fine level (5.4.3.2): Sampson, triangulation, buffers re-populated with the corrected MFs.
  auto c = correctAndTriangulate(rig, fl.points, fr.points, o.sampson_iterations);
  if (!c) return makeError("re-initialization: " + c.message());
  res.mf_left = c->left;
  res.mf_right = c->right;
  res.mf_3d = c->xyz;
  res.topology_left = makeTopologyBuffers(res.mf_left);
  res.topology_right = makeTopologyBuffers(res.mf_right);
  return res;
}

}  // namespace pm
