#include "engine/tracking/reinitialization_controller.h"

#include <algorithm>
#include <functional>
#include <optional>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "engine/tracking/coarse_gate.h"
#include "engine/tracking/lk_registration.h"
#include "engine/tracking/mf_kind_refinement.h"
#include "engine/tracking/mf_local_search.h"
#include "engine/tracking/mf_refinement.h"
#include "engine/tracking/setup_depth_fusion.h"
#include "engine/tracking/stereo_corner_model_pairing.h"
#include "engine/tracking/stereo_corner_noise.h"
#include "engine/tracking/stereo_corner_refinement.h"
#include "engine/tracking/mf_vote_search.h"
#include "engine/tracking/noise_estimate.h"
#include "engine/tracking/rigid_consensus.h"
#include "engine/tracking/stereo_initialization.h"
#include "engine/tracking/topology_buffers.h"

namespace pm {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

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
  for (const Mat3& A : centroidAffinityGrid(c, o.search_scale_min, o.search_scale_max, o.search_scale_steps,
                                            o.search_foreshortening_min, o.search_foreshortening_steps)) {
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
  std::vector<Vec2> local_points;  // the per-MF local search's matches, before any gate
  std::vector<bool> local_valid;
  std::vector<double> local_score;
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
    Mat3 H = Mat3::Identity();
    if (o.coarse_search && o.vote_search) {
      const VoteSearchResult v = voteAlignment(init, cur, init_mfs,
                                               {.resolution = o.search_resolution,
                                                .radius_px = o.search_radius_px,
                                                .scale_min = o.search_scale_min,
                                                .scale_max = o.search_scale_max,
                                                .scale_steps = o.search_scale_steps,
                                                .foreshortening_min = o.search_foreshortening_min,
                                                .foreshortening_steps = o.search_foreshortening_steps,
                                                .patch_px = o.vote_patch_px,
                                                .min_contrast = o.local_min_contrast_grey,
                                                .coarse_stride = o.vote_coarse_stride,
                                                .fine_candidates = o.vote_fine_candidates});
      if (v.found) H = v.H;
    } else if (o.coarse_search) {
      H = searchAlignment(init, cur, init_mfs, o);
    }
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
    out.local_points = lm.points;
    out.local_valid = lm.valid;
    out.local_score = lm.score;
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

// Rigid consensus of both views' local matches (ReinitializationOptions::rigid_consensus), then
// a second, narrow local search of every MF around the motion's prediction with the motion's
// plane-induced warp. Fills the positions (match, or the motion's projection when no match
// agrees) and returns false when no motion has enough support.
struct ConsensusPositions {
  std::vector<Vec2> left, right;
  std::vector<bool> matched_left, matched_right;
  RigidTransform motion;
};

bool consensusRegistration(const InitializationData& init, const StereoRig& rig, const cv::Mat& gl,
                           const cv::Mat& gr, const ViewRegistration& rl, const ViewRegistration& rr,
                           const ReinitializationOptions& o, ConsensusPositions& out,
                           std::vector<SupervisionEvent>& events) {
  const int n = init.mfCount();
  if (static_cast<int>(rl.local_points.size()) != n || static_cast<int>(rr.local_points.size()) != n) return false;
  const RigidConsensusParams cp{.inlier_px = o.consensus_inlier_px, .min_inliers = o.consensus_min_inliers};
  StereoMfMatches m{rl.local_points, rr.local_points, rl.local_valid, rr.local_valid};
  RigidConsensus rc = fitRigidConsensus(rig, init.mf_3d, m, cp);
  if (!rc.found) return false;
  const LocalSearchParams lp{.patch_px = o.local_patch_px, .radius_px = o.consensus_search_radius_px,
                             .min_score = o.local_min_zncc, .ambiguity = o.local_ambiguity_zncc,
                             .min_contrast = o.local_min_contrast_grey};
  // The first motion comes from matches of the coarse alignment and may be a few degrees off:
  // search again around its predictions, re-fit, and repeat (the predictions converge).
  for (int round = 0; round < std::max(1, o.consensus_search_rounds); ++round) {
    StereoMfMatches m2 = m;
    for (int v = 0; v < 2; ++v) {
      const bool lv = v == 0;
      const cv::Mat& init_img = lv ? init.init_left : init.init_right;
      const cv::Mat& cur = lv ? gl : gr;
      const std::vector<Vec2>& init_px = lv ? init.mf_left : init.mf_right;
      for (int i = 0; i < n; ++i) {
        const Mat3 Hi = localMotionHomography(rig, lv, init.mf_3d, rc.motion, i, init_px[i]);
        const LocalMatches lm = localSearch(init_img, cur, {init_px[i]}, Hi, lp);
        if (lv) { m2.left[i] = lm.points[0]; m2.valid_left[i] = lm.valid[0]; }
        else { m2.right[i] = lm.points[0]; m2.valid_right[i] = lm.valid[0]; }
      }
    }
    // The motion the search was centred on is one of the hypotheses: with a few MFs hidden in
    // each view the new matches may hold no stereo triple and too few for a well-posed PnP in
    // either view, and a worse motion from those must not replace one they agree with.
    RigidConsensus rc2 = fitRigidConsensus(rig, init.mf_3d, m2, cp, {rc.motion});
    if (!rc2.found) break;
    rc = rc2;
    m = m2;
  }
  {
    std::ostringstream s;
    s << rc.inliers << " of " << 2 * n << " matches agree with one rigid motion, "
      << rc.rms_px << " px RMS; rotation " << rotationAngle(rc.motion.R) * 180.0 / 3.14159265358979 << " deg";
    events.push_back({"rigid_consensus", View::Left, -1, s.str()});
  }
  out.motion = rc.motion;
  out.left = rc.predicted_left;
  out.right = rc.predicted_right;
  out.matched_left = rc.inlier_left;
  out.matched_right = rc.inlier_right;
  for (int v = 0; v < 2; ++v) {
    const View view = v == 0 ? View::Left : View::Right;
    for (int i = 0; i < n; ++i) {
      const bool valid = v == 0 ? m.valid_left[i] : m.valid_right[i];
      const bool in = v == 0 ? rc.inlier_left[i] : rc.inlier_right[i];
      const Vec2& p = v == 0 ? m.left[i] : m.right[i];
      const Vec2& q = v == 0 ? rc.predicted_left[i] : rc.predicted_right[i];
      if (in) {
        (v == 0 ? out.left : out.right)[i] = p;
        continue;
      }
      std::ostringstream s;
      if (valid) s << "match " << (p - q).norm() << " px from the rigid motion's projection; ";
      s << "position from the rigid motion";
      events.push_back({valid ? "consensus_rejected" : "predicted", view, i, s.str()});
    }
  }
  return true;
}

// The MFs matched in both views: their triangulation fused with the set-up's 3D MF moved by the
// re-initialization's motion (setup_depth_fusion.h), both views placed at the fused point's projection.
void fuseWithSetupMfs(const StereoRig& rig, const InitializationData& init, const RigidTransform& M,
                      const StereoMfMatches& fm, const ReinitializationOptions& o, std::vector<Vec2>& pl,
                      std::vector<Vec2>& pr, std::vector<SupervisionEvent>& events) {
  auto c = correctAndTriangulate(rig, pl, pr, o.sampson_iterations);
  if (!c) return;
  for (size_t i = 0; i < pl.size(); ++i) {
    if (!fm.valid_left[i] || !fm.valid_right[i]) continue;
    const Eigen::Index k = static_cast<Eigen::Index>(i);
    const Vec3 X = fuseWithSetupPoint(rig, c->xyz.col(k), o.fusion_reinit_sigma_px, init.mf_3d.col(k),
                                      o.fusion_setup_sigma_px, M);
    const Vec2 ql = rig.left.project(rig.right_to_left.apply(X)), qr = rig.right.project(X);
    if (!ql.allFinite() || !qr.allFinite()) continue;
    std::ostringstream s;
    s << "fused with the set-up's 3D MF: moved " << (ql - pl[i]).norm() << " px (CamL), " << (qr - pr[i]).norm()
      << " px (CamR)";
    events.push_back({"setup_depth_fused", View::Left, static_cast<int>(i), s.str()});
    pl[i] = ql;
    pr[i] = qr;
  }
}

// The corner model's corners paired across the views as at set-up (setup_controller.cpp;
// ReinitializationOptions::corner_model_when_blurred): the MFs matched in both views and refined as
// corners only; an MF the other view's model corner was registered into counts as refined there.
void pairModelCorners(const cv::Mat& gl, const cv::Mat& gr, const InitializationData& init,
                      const ConsensusPositions& cp, const ReinitializationOptions& o,
                      const CornerModelOptions& model, RefinedMfs& fl, RefinedMfs& fr,
                      std::vector<SupervisionEvent>& events) {
  std::vector<CornerModelStatus> ls = fl.model_status, rs = fr.model_status;
  for (size_t i = 0; i < ls.size() && i < rs.size(); ++i)
    if (!cp.matched_left[i] || !cp.matched_right[i] || (o.refine_by_setup_kind && init.kind(int(i)) != MfKind::Corner))
      ls[i] = rs[i] = CornerModelStatus::Disabled;
  const std::vector<Vec2> before_l = fl.points, before_r = fr.points;
  const std::vector<CornerModelStatus> ls_before = ls;
  const CornerModelPairing pairing =
      pairCornerModels(gl, fl.points, ls, cp.left, gr, fr.points, rs, cp.right, model, o.stereo_corner.lk_window_px);
  for (size_t i = 0; i < ls.size(); ++i) {
    if (!pairing.registered[i] && !pairing.transferred[i]) continue;
    std::ostringstream s;
    const double ml = (fl.points[i] - before_l[i]).norm(), mr = (fr.points[i] - before_r[i]).norm();
    if (pairing.registered[i]) {
      s << "model corners in both views: registered disparity (CamL moved " << ml << " px, CamR " << mr << " px)";
      events.push_back({"corner_model_registered", View::Right, int(i), s.str()});
      continue;
    }
    const bool l = ls_before[i] == CornerModelStatus::Refined;
    (l ? fr.refined : fl.refined)[i] = true;
    s << (l ? "CamL" : "CamR") << "'s model corner registered into " << (l ? "CamR" : "CamL") << ": moved "
      << (l ? mr : ml) << " px";
    events.push_back({"corner_model_transferred", l ? View::Right : View::Left, int(i), s.str()});
  }
  keepCornerModelInBothViews(fl.points, ls, fl.corner_points, fl.refined, fr.points, rs, fr.corner_points, fr.refined,
                             model.unpaired_max_shift_px);
  for (size_t i = 0; i < ls.size(); ++i)
    if (ls[i] != CornerModelStatus::Disabled) { fl.model_status[i] = ls[i]; fr.model_status[i] = rs[i]; }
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
  res.predicted_left.assign(n, false);
  res.predicted_right.assign(n, false);
  // Under blurred optics the set-up's corner model refines here too (corner_model_when_blurred).
  std::optional<MfRefinementOptions> blurred;
  if (o.corner_model_when_blurred && !o.refinement.corner_model.enabled && init.setup_blur_sigma_px &&
      *init.setup_blur_sigma_px >= o.corner_model_min_setup_blur_px) {
    blurred = o.refinement;
    blurred->corner_model.enabled = true;
    std::ostringstream s;
    s << "set-up blur " << *init.setup_blur_sigma_px << " px (at least " << o.corner_model_min_setup_blur_px
      << "): the corner model refines the MFs";
    res.events.push_back({"corner_model_on", View::Left, -1, s.str()});
  }
  const MfRefinementOptions& refinement = blurred ? *blurred : o.refinement;
  // The corner model only on the MFs refined as corners (refine_by_setup_kind: a hole or
  // silhouette MF has its own model, seeded by its Shi-Tomasi corner as without blur).
  std::vector<bool> model_mfs(size_t(n), true);
  if (o.refine_by_setup_kind)
    for (int i = 0; i < n; ++i) model_mfs[size_t(i)] = init.kind(i) == MfKind::Corner;
  std::vector<Vec2> pl, pr;  // positions handed to Sampson and triangulation
  // CamL first (5.4.3.2).
  std::vector<SupervisionEvent> reg_events;
  auto rl = registerView(init.init_left, *gl, init.mf_left, o, View::Left, &reg_events);
  if (!rl) return rl.error();
  res.homography_left = rl->H;
  res.registered_left = rl->points;
  const bool consensus = o.coarse_alignment && o.local_search && o.rigid_consensus &&
                         static_cast<int>(init.mf_3d.cols()) == n;
  bool consensus_done = false;
  if (consensus) {
    // Both views registered on their own, then one rigid motion must explain both (this is how
    // CamL's result guides CamR here: through the shared motion, see rigid_consensus.h).
    std::vector<SupervisionEvent> reg_r;
    auto rr = registerView(init.init_right, *gr, init.mf_right, o, View::Right, &reg_r);
    if (!rr) return rr.error();
    ConsensusPositions cp;
    if (consensusRegistration(init, rig, *gl, *gr, *rl, *rr, o, cp, res.events)) {
      consensus_done = true;
      res.homography_right = rr->H;
      res.registered_left = cp.left;
      res.registered_right = cp.right;
      // Shi-Tomasi (4.2.2) on the matched MFs only, and only to a corner near the registered
      // position; an MF placed by the motion keeps its projection (nothing of it was seen).
      RefinedMfs fl = refineMfs(*gl, cp.left, refinement, &model_mfs);
      RefinedMfs fr = refineMfs(*gr, cp.right, refinement, &model_mfs);
      if (refinement.corner_model.enabled)
        pairModelCorners(*gl, *gr, init, cp, o, refinement.corner_model, fl, fr, res.events);
      pl = cp.left;
      pr = cp.right;
      std::vector<bool> both(static_cast<size_t>(n), true);  // refined in both views
      struct Unrefined { int view, mf; std::string detail; };
      std::vector<Unrefined> unrefined_silhouettes;  // see unrefined_silhouette_from_motion
      std::vector<SilhouetteCornerResult> fitted_left(static_cast<size_t>(n));  // CamL's fits seed CamR's
      double model_noise[2] = {-1.0, -1.0};  // per view, estimated for the first model fit
      std::vector<Vec2> fit_start[2] = {std::vector<Vec2>(size_t(n), Vec2(kNaN, kNaN)),
                                        std::vector<Vec2>(size_t(n), Vec2(kNaN, kNaN))};  // of each MF's last fit
      // The fitted point may move at most refinement_max_shift_px (tested by the callers), and the
      // MF window of 4.2.1 at most: the fits' search spans the smaller.
      const double model_half = std::min(o.refinement.window_px / 2.0, o.refinement_max_shift_px);
      // A silhouette fit is seeded by CamL's fit of the MF (CamR), else by the set-up's edges moved
      // by `motion` (InitializationData::silhouette_edges_*), else it searches the edges itself.
      auto fitKind = [&](int v, int i, MfKind kind, const Vec2& start, const Vec2* corner, const RigidTransform& motion) {
        const cv::Mat& grey = v == 0 ? *gl : *gr;
        if (model_noise[v] < 0.0)
          model_noise[v] = estimateNoiseSigma(grey(mfRoi(v == 0 ? pl : pr, o.refinement.roi_reserve_px, grey.size())));
        fit_start[v][size_t(i)] = corner ? *corner : start;
        SilhouetteCornerResult seed;
        if (v == 1 && fitted_left[size_t(i)].status == SilhouetteCornerStatus::Refined) {
          seed = fitted_left[size_t(i)];
        } else if (kind == MfKind::Silhouette) {
          const std::vector<SilhouetteEdges>& edges = v == 0 ? init.silhouette_edges_left : init.silhouette_edges_right;
          const Vec2& init_px = (v == 0 ? init.mf_left : init.mf_right)[size_t(i)];
          if (size_t(i) < edges.size())
            seed = movedSetupEdges(edges[size_t(i)], localMotionHomography(rig, v == 0, init.mf_3d, motion, i, init_px), init_px);
        }
        const KindRefinement k = refineByKind(kind, grey, v == 0 ? init.background_left : init.background_right, start,
                                              corner, model_half, model_noise[v], o.hole_centre, o.silhouette, &seed);
        if (v == 0 && k.silhouette.status == SilhouetteCornerStatus::Refined) fitted_left[size_t(i)] = k.silhouette;
        return k;
      };
      for (int v = 0; v < 2; ++v) {
        const View view = v == 0 ? View::Left : View::Right;
        const RefinedMfs& f = v == 0 ? fl : fr;
        std::vector<Vec2>& p = v == 0 ? pl : pr;
        for (int i = 0; i < n; ++i) {
          std::vector<bool>::reference matched = v == 0 ? cp.matched_left[i] : cp.matched_right[i];
          const MfKind kind = o.refine_by_setup_kind ? init.kind(i) : MfKind::Corner;
          if (kind != MfKind::Corner) {
            // As at set-up (refine_by_setup_kind): the kind's model, never a Shi-Tomasi corner.
            both[static_cast<size_t>(i)] = false;
            const bool corner_near = matched && f.refined[i] && (f.points[i] - p[i]).norm() <= o.refinement_max_shift_px;
            const KindRefinement k = fitKind(v, i, kind, p[i], corner_near ? &f.points[i] : nullptr, cp.motion);
            const double shift = (k.point - p[i]).norm();
            if (k.refined && shift <= o.refinement_max_shift_px) {
              if (!matched) res.events.push_back({"model_matched", view, i, k.detail + " (from the rigid motion's projection)"});
              p[i] = k.point;
              matched = true;
            } else if (!matched) {
              (v == 0 ? res.predicted_left : res.predicted_right)[i] = true;
            } else if (kind == MfKind::Silhouette && o.unrefined_silhouette_from_motion) {
              unrefined_silhouettes.push_back({v, i, k.detail});
            } else {
              std::ostringstream d;
              d << k.detail;
              if (k.refined) d << ", " << shift << " px away";
              d << ": registered position kept";
              res.events.push_back({"not_refined", view, i, d.str()});
            }
            continue;
          }
          if (!matched) {
            (v == 0 ? res.predicted_left : res.predicted_right)[i] = true;
            both[static_cast<size_t>(i)] = false;
            continue;
          }
          const double shift = (f.points[i] - p[i]).norm();
          if (f.refined[i] && shift <= o.refinement_max_shift_px) {
            p[i] = f.points[i];
          } else {
            both[static_cast<size_t>(i)] = false;
            std::ostringstream s;
            if (f.refined[i]) s << "nearest Shi-Tomasi corner " << shift << " px away: registered position kept";
            else s << "no Shi-Tomasi corner in the 9x9 window";
            res.events.push_back({"not_refined", view, i, s.str()});
          }
        }
      }
      {
        // A silhouette MF its model did not refine: its registration is no measurement of the
        // vertex (unrefined_silhouette_from_motion), unless the refined motion needs it.
        long matches = std::count(cp.matched_left.begin(), cp.matched_left.end(), true) +
                       std::count(cp.matched_right.begin(), cp.matched_right.end(), true);
        const bool enough = matches - long(unrefined_silhouettes.size()) >= o.consensus_min_inliers;
        for (const Unrefined& u : unrefined_silhouettes) {
          const View view = u.view == 0 ? View::Left : View::Right;
          if (enough) {
            (u.view == 0 ? cp.matched_left : cp.matched_right)[u.mf] = false;
            (u.view == 0 ? res.predicted_left : res.predicted_right)[u.mf] = true;
            res.events.push_back({"not_refined", view, u.mf, u.detail + ": position from the rigid motion"});
          } else {
            res.events.push_back({"not_refined", view, u.mf, u.detail + ": registered position kept (too few other matches)"});
          }
        }
      }
      // StereoCornerOptions::noise_reference_sigma_grey: weighted for this frame's noise.
      const StereoCornerNoise corner_noise = stereoCornerOptionsAtNoise(o.stereo_corner, *gl, *gr, pl, pr);
      if (corner_noise.ratio > 1.0) res.events.push_back({"stereo_corner_noise", View::Right, -1, corner_noise.describe()});
      refineStereoCorners(*gl, *gr, pl, pr, both, corner_noise.options, &res.events);
      // The motion again, from the refined positions (robust weights), and with a tighter check:
      // a match the refined motion does not reproduce is an occluder-biased one.
      StereoMfMatches fm{pl, pr, cp.matched_left, cp.matched_right};
      RigidTransform M = cp.motion;
      size_t motion_event = res.events.size();
      for (int pass = 0; pass < 2; ++pass) {
      if (pass == 1) {
        // A hole or silhouette MF still unmatched is fitted again from the refined motion's
        // projection (the consensus motion it was first fitted from can be a few degrees off:
        // seed 13 of the turned fender, 23.0 deg where the refined motion has 24.9); an accepted
        // fit is a measurement and the motion is refined once more with it.
        int added = 0;
        for (int v = 0; v < 2 && o.refine_by_setup_kind; ++v)
          for (int i = 0; i < n; ++i) {
            std::vector<bool>::reference valid = v == 0 ? fm.valid_left[i] : fm.valid_right[i];
            const MfKind kind = init.kind(i);
            if (valid || kind == MfKind::Corner) continue;
            std::vector<Vec2>& p = v == 0 ? pl : pr;
            // A start within one seed-grid step of the last fit's would repeat that fit.
            if ((p[i] - fit_start[v][size_t(i)]).norm() < o.silhouette.seed_step_px) continue;
            const KindRefinement k = fitKind(v, i, kind, p[i], nullptr, M);
            if (!k.refined || (k.point - p[i]).norm() > o.refinement_max_shift_px) continue;
            res.events.push_back({"model_matched", v == 0 ? View::Left : View::Right, i,
                                  k.detail + " (from the refined motion's projection)"});
            p[i] = k.point;
            (v == 0 ? fm.left : fm.right)[i] = k.point;
            valid = true;
            (v == 0 ? res.predicted_left : res.predicted_right)[i] = false;
            ++added;
          }
        if (added == 0) break;
        res.events.erase(res.events.begin() + long(motion_event));  // the first pass's rigid_motion event
      }
      for (int round = 0; round < 4; ++round) {
        M = refineRigidMotion(rig, init.mf_3d, fm, M, 10, o.consensus_robust_px);
        std::vector<Vec2> ql, qr;
        projectMotion(rig, init.mf_3d, M, ql, qr);
        double worst = 0.0;
        bool rejected = false;
        for (int v = 0; v < 2; ++v)
          for (int i = 0; i < n; ++i) {
            const bool used = v == 0 ? fm.valid_left[i] : fm.valid_right[i];
            const Vec2& q = v == 0 ? ql[i] : qr[i];
            Vec2& p = v == 0 ? pl[i] : pr[i];
            if (!used) { p = q; continue; }
            const double e = (p - q).norm();
            worst = std::max(worst, e);
            if (e > o.consensus_final_inlier_px) {
              rejected = true;
              std::ostringstream s;
              s << "refined match " << e << " px from the refined motion's projection; position from the motion";
              res.events.push_back({"consensus_rejected", v == 0 ? View::Left : View::Right, i, s.str()});
              (v == 0 ? fm.valid_left : fm.valid_right)[i] = false;
              (v == 0 ? res.predicted_left : res.predicted_right)[i] = true;
              p = q;
            }
          }
        if (!rejected || round == 3) {
          std::ostringstream s;
          s << "refined motion: largest matched-MF residual " << worst << " px; rotation "
            << rotationAngle(M.R) * 180.0 / 3.14159265358979 << " deg";
          // The pose's determination by the MFs matched in both views (see the option).
          StereoMfMatches both = fm;
          int stereo = 0;
          for (int i = 0; i < n; ++i) {
            const bool b = fm.valid_left[i] && fm.valid_right[i];
            both.valid_left[i] = both.valid_right[i] = b;
            stereo += b;
          }
          if (stereo >= 3) res.stereo_pose_sigma_px = maxProjectionSigma(rig, init.mf_3d, both, M, o.match_sigma_px);
          s << "; " << stereo << " MFs matched in both views fix every MF's projection to "
            << res.stereo_pose_sigma_px << " px (1 sigma)";
          motion_event = res.events.size();
          res.events.push_back({"rigid_motion", View::Left, -1, s.str()});
          break;
        }
      }
      }
      if (o.setup_depth_fusion) fuseWithSetupMfs(rig, init, M, fm, o, pl, pr, res.events);
    } else {
      res.events.push_back({"no_rigid_consensus", View::Left, -1, "per-view coarse gate instead"});
    }
  }
  if (!consensus_done) {
  res.events.insert(res.events.end(), reg_events.begin(), reg_events.end());
  const RefinedMfs fl = refineMfs(*gl, rl->points, refinement, &model_mfs);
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
  const RefinedMfs fr = refineMfs(*gr, rr->points, refinement, &model_mfs);
  for (int i = 0; i < n; ++i) {
    if (!fl.refined[i]) res.events.push_back({"not_refined", View::Left, i, "no Shi-Tomasi corner in the 9x9 window"});
    if (!fr.refined[i]) res.events.push_back({"not_refined", View::Right, i, "no Shi-Tomasi corner in the 9x9 window"});
  }
  res.registered_right = rr->points;
  res.homography_right = rr->H;
  pl = fl.points;
  pr = fr.points;
  }
  // Fine level (5.4.3.2): Sampson, triangulation, buffers re-populated with the corrected MFs.
  auto c = correctAndTriangulate(rig, pl, pr, o.sampson_iterations);
  if (!c) return makeError("re-initialization: " + c.message());
  res.mf_left = c->left;
  res.mf_right = c->right;
  res.mf_3d = c->xyz;
  res.topology_left = makeTopologyBuffers(res.mf_left);
  res.topology_right = makeTopologyBuffers(res.mf_right);
  return res;
}

}  // namespace pm
