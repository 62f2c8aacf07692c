#include "engine/tracking/reinitialization_controller.h"

#include <algorithm>
#include <functional>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "engine/tracking/coarse_gate.h"
#include "engine/tracking/lk_registration.h"
#include "engine/tracking/mf_local_search.h"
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

// Coarse multi-scale search (ReinitializationOptions::coarse_search): the init frame's MF region,
// scaled by s and foreshortened in x by c about the MFs' centroid, is located in the current
// frame by normalized cross-correlation at reduced resolution. Returns init -> current as H.
Mat3 searchAlignment(const cv::Mat& init, const cv::Mat& cur, const std::vector<Vec2>& mfs,
                     const ReinitializationOptions& o) {
  const double f = o.search_resolution;
  cv::Mat si, sc;
  cv::resize(init, si, cv::Size(), f, f, cv::INTER_AREA);
  cv::resize(cur, sc, cv::Size(), f, f, cv::INTER_AREA);
  Vec2 c = Vec2::Zero();
  for (const auto& m : mfs) c += m;
  c /= static_cast<double>(mfs.size());
  const cv::Rect roi = mfRoi(mfs, o.search_margin_px, init.size());
  double best = -2.0;
  Mat3 best_h = Mat3::Identity();
  const int ns = std::max(1, o.search_scale_steps), nc = std::max(1, o.search_foreshortening_steps);
  for (int is = 0; is < ns; ++is) {
    const double s = ns == 1 ? 1.0 : o.search_scale_min + (o.search_scale_max - o.search_scale_min) * is / (ns - 1);
    for (int ic = 0; ic < nc; ++ic) {
      const double k = nc == 1 ? 1.0 : o.search_foreshortening_min + (1.0 - o.search_foreshortening_min) * ic / (nc - 1);
      // Full-res affine about the centroid: x' = diag(s k, s) (x - c) + c.
      Mat3 A = Mat3::Identity();
      A(0, 0) = s * k; A(1, 1) = s;
      A(0, 2) = c.x() - s * k * c.x(); A(1, 2) = c.y() - s * c.y();
      // The transformed ROI box in the small image is the template.
      const Vec2 p0 = (A * Vec2(roi.x, roi.y).homogeneous()).hnormalized() * f;
      const Vec2 p1 = (A * Vec2(roi.x + roi.width, roi.y + roi.height).homogeneous()).hnormalized() * f;
      const cv::Rect box(cv::Point(static_cast<int>(std::floor(p0.x())), static_cast<int>(std::floor(p0.y()))),
                         cv::Point(static_cast<int>(std::ceil(p1.x())), static_cast<int>(std::ceil(p1.y()))));
      cv::Mat M = (cv::Mat_<double>(2, 3) << A(0, 0), 0, A(0, 2) * f, 0, A(1, 1), A(1, 2) * f);
      cv::Mat warped;
      cv::warpAffine(si, warped, M, si.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
      const cv::Rect tb = box & cv::Rect(0, 0, warped.cols, warped.rows);
      if (tb.width < 8 || tb.height < 8) continue;
      const int r = static_cast<int>(std::ceil(o.search_radius_px * f));
      const cv::Rect area = cv::Rect(tb.x - r, tb.y - r, tb.width + 2 * r, tb.height + 2 * r) &
                            cv::Rect(0, 0, sc.cols, sc.rows);
      if (area.width < tb.width || area.height < tb.height) continue;
      cv::Mat score;
      cv::matchTemplate(sc(area), warped(tb), score, cv::TM_CCOEFF_NORMED);
      double mx;
      cv::Point loc;
      cv::minMaxLoc(score, nullptr, &mx, nullptr, &loc);
      if (mx > best) {
        best = mx;
        Mat3 T = Mat3::Identity();
        T(0, 2) = (area.x + loc.x - tb.x) / f;
        T(1, 2) = (area.y + loc.y - tb.y) / f;
        best_h = T * A;
      }
    }
  }
  return best_h;
}

// ECC refinement of an init -> current homography over the MFs' region (see options).
Mat3 eccRefine(const cv::Mat& init, const cv::Mat& cur, const std::vector<Vec2>& mfs, const Mat3& H,
               const ReinitializationOptions& o, double f) {
  // Only the MFs' region matters: crop the init frame around it and the current frame around
  // its predicted image, so that the cost does not grow with the frame.
  const cv::Rect roi = mfRoi(mfs, o.search_margin_px, init.size());
  std::vector<Vec2> pred;
  for (const auto& m : mfs) pred.push_back(applyH(H, m));
  const int pad = 8 + o.search_margin_px;
  const cv::Rect ci = mfRoi(mfs, pad, init.size()), cc = mfRoi(pred, pad, cur.size());
  if (ci.width < 16 || ci.height < 16 || cc.width < 16 || cc.height < 16) return H;
  cv::Mat si = init(ci), sc = cur(cc);
  if (f != 1.0) {
    cv::resize(si, si, cv::Size(), f, f, cv::INTER_AREA);
    cv::resize(sc, sc, cv::Size(), f, f, cv::INTER_AREA);
  }
  cv::Mat mask = cv::Mat::zeros(si.size(), CV_8U);
  const cv::Rect sroi(static_cast<int>((roi.x - ci.x) * f), static_cast<int>((roi.y - ci.y) * f),
                      static_cast<int>(roi.width * f), static_cast<int>(roi.height * f));
  mask(sroi & cv::Rect(0, 0, si.cols, si.rows)).setTo(255);
  // H' = S Tc H Ti^-1 S^-1 maps template (cropped, scaled init) to input (cropped, scaled cur).
  Mat3 S = Mat3::Identity(), Ti = Mat3::Identity(), Tc = Mat3::Identity();
  S(0, 0) = S(1, 1) = f;
  Ti(0, 2) = -ci.x; Ti(1, 2) = -ci.y;
  Tc(0, 2) = -cc.x; Tc(1, 2) = -cc.y;
  const Mat3 Hs = S * Tc * H * Ti.inverse() * S.inverse();
  cv::Mat w(3, 3, CV_32F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) w.at<float>(r, c) = static_cast<float>(Hs(r, c) / Hs(2, 2));
  try {
    cv::findTransformECC(si, sc, w, cv::MOTION_HOMOGRAPHY,
                         cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, o.ecc_iterations, o.ecc_epsilon),
                         mask, 3);
  } catch (const cv::Exception&) {
    return H;  // did not converge: keep the search's estimate
  }
  Mat3 R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = w.at<float>(r, c);
  R = (S * Tc).inverse() * R * (S * Ti);
  // A converged ECC must stay near the search's answer (the search radius bounds the motion).
  for (const auto& m : mfs)
    if ((applyH(R, m) - applyH(H, m)).norm() > o.search_radius_px) return H;
  return R / R(2, 2);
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
// `allowed` (may be empty) restricts the per-MF local search (CamR: the epipolar band).
Expected<ViewRegistration> registerView(const cv::Mat& init, const cv::Mat& cur,
                                        const std::vector<Vec2>& init_mfs,
                                        const ReinitializationOptions& o, View view,
                                        std::vector<SupervisionEvent>* events,
                                        const std::function<bool(int, const Vec2&)>& allowed = {}) {
  const size_t n = init_mfs.size();
  const char* name = viewName(view);
  const auto count = [](const std::vector<bool>& v) { return std::count(v.begin(), v.end(), true); };
  ViewRegistration out;
  LkMatches m;
  std::vector<Vec2> from = init_mfs;      // where the matches start, in the frame they are from
  std::vector<Vec2> reference = init_mfs;
  if (!o.coarse_alignment) {
    m = trackLk(init, cur, init_mfs, o.registration_lk);  // the thesis' plain registration
  } else {
    Mat3 H = o.coarse_search ? searchAlignment(init, cur, init_mfs, o) : Mat3::Identity();
    if (o.ecc_refinement) {
      // Coarse to fine: at the reduced resolution, then at full resolution.
      H = eccRefine(init, cur, init_mfs, H, o, o.ecc_resolution);
      if (o.ecc_full_resolution) H = eccRefine(init, cur, init_mfs, H, o, 1.0);
    }
    for (int it = 0; it <= o.alignment_iterations; ++it) {
      if (it > 0) {
        // Re-fit the init -> current mapping to the matches of the previous pass.
        Mat3 Hn;
        bool ok = fitAlignment(init_mfs, m.points, m.valid, o, Hn);
        // A re-fit from few or bad matches can be wild: it may only refine the alignment.
        for (size_t i = 0; ok && i < n; ++i)
          ok = (applyH(Hn, init_mfs[i]) - applyH(H, init_mfs[i])).norm() <= o.alignment_max_update_px;
        if (ok) H = Hn;
        else if (count(m.valid) == 0 && !o.coarse_search)
          return makeError(std::string("re-initialization: no MF of the ") + name +
                           " view could be registered to the current frame");
      }
      std::vector<Vec2> pred(n);
      for (size_t i = 0; i < n; ++i) pred[i] = applyH(H, init_mfs[i]);
      const cv::Rect roi = mfRoi(pred, o.alignment_margin_px, cur.size());
      if (roi.area() == 0)
        return makeError(std::string("re-initialization: the ") + name +
                         " alignment moves every MF out of the image");
      Mat3 T = Mat3::Identity();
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
      // After the search the residual motion is small; without it the first pass is the
      // registration LK (thesis parameters).
      m = trackLk(warped, cur(roi), local, it == 0 && !o.coarse_search ? o.registration_lk : o.refine_lk, local);
      for (size_t i = 0; i < n; ++i) m.points[i] += off;
      from = pred;
      reference = pred;
      out.H = H;
    }
  }
  for (size_t i = 0; i < n; ++i)
    if (!m.valid[i] && events) {
      std::ostringstream s;
      s << "registration LK residual " << m.residual[i];
      events->push_back({"lk_rejected", view, static_cast<int>(i), s.str()});
    }
  const bool local = o.coarse_alignment && o.local_search;
  if (local) {
    // The alignment's LK matches only refined H; each MF is now found on its own around H's
    // prediction (see ReinitializationOptions::local_search).
    const LocalMatches lm = localSearch(init, cur, init_mfs, out.H,
                                        {.patch_px = o.local_patch_px, .radius_px = o.local_radius_px,
                                         .min_score = o.local_min_zncc,
                                         .ambiguity = o.local_ambiguity_zncc,
                                         .min_contrast = o.local_min_contrast_grey},
                                        allowed);
    for (size_t i = 0; i < n; ++i) {
      m.points[i] = lm.points[i];
      m.valid[i] = lm.valid[i];
      if (!lm.valid[i] && events) {
        std::ostringstream s;
        s << "local ZNCC peak " << lm.score[i];
        events->push_back({"local_search_rejected", view, static_cast<int>(i), s.str()});
      }
    }
  }
  const CoarseGateOptions& gate = local ? o.local_gate : o.gate;
  GateResult g = coarseGate(reference, from, m.points, m.valid, gate, view, events);
  if (!g.winner_found && count(m.valid) < static_cast<long>(n)) {
    if (!o.coarse_alignment)
      return makeError(std::string("re-initialization: no winning MF pair in the ") + name +
                       " view and " + std::to_string(n - count(m.valid)) + " MF(s) unregistered");
    // No winning pair: the alignment's own prediction is a consistent topology; keep the LK
    // matches that agree with it and take the prediction for the others (Shi-Tomasi follows).
    for (size_t i = 0; i < n; ++i) {
      const bool keep = m.valid[i] && (m.points[i] - reference[i]).cwiseAbs().maxCoeff() <= gate.accept_radius_px;
      g.points[i] = keep ? m.points[i] : reference[i];
      g.accepted[i] = keep;
      if (!keep && events) events->push_back({"alignment_only", view, static_cast<int>(i), "position from the coarse alignment"});
    }
  }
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
  // CamR's local search stays in a band around the epipolar line of each refined CamL MF.
  std::function<bool(int, const Vec2&)> band;
  std::vector<Eigen::Vector3d> lines;
  if (o.local_epipolar_band) {
    const Mat3 F = rig.fundamental();  // x_L^T F x_R = 0, ideal pixels
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3d l = F.transpose() * rig.left.undistort(fl.points[i]).homogeneous();
      const double s = l.head<2>().norm();
      lines.push_back(s > 0 ? Eigen::Vector3d(l / s) : Eigen::Vector3d::Zero());
    }
    band = [&](int i, const Vec2& p) {
      if (lines[i].head<2>().isZero()) return true;
      return std::abs(lines[i].dot(rig.right.undistort(p).homogeneous())) <= o.local_epipolar_band_px;
    };
  }
  auto rr = registerView(init.init_right, *gr, init.mf_right, o, View::Right, &res.events, band);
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
