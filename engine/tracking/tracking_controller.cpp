#include "engine/tracking/tracking_controller.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "engine/geometry/rigid_motion.h"
#include "engine/tracking/arrival_velocity.h"
#include "engine/tracking/coarse_supervisor.h"
#include "engine/tracking/motion_estimator.h"
#include "engine/tracking/reference_registration.h"
#include "engine/tracking/start_model_fusion.h"
#include "engine/tracking/stereo_measurement.h"

namespace pm {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string sizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

// The frame LK sees (TrackingLkOptions::normalize_window_px): locally gain/offset-normalized.
cv::Mat lkImage(const cv::Mat& grey, const TrackingLkOptions& o) {
  if (o.normalize_window_px <= 1) return grey;
  cv::Mat f, mean, sq, var;
  grey.convertTo(f, CV_32F);
  const cv::Size w(o.normalize_window_px, o.normalize_window_px);
  cv::boxFilter(f, mean, CV_32F, w, cv::Point(-1, -1), true, cv::BORDER_REPLICATE);
  cv::boxFilter(f.mul(f), sq, CV_32F, w, cv::Point(-1, -1), true, cv::BORDER_REPLICATE);
  var = sq - mean.mul(mean);
  cv::Mat sd;
  cv::sqrt(cv::max(var, o.normalize_floor_grey * o.normalize_floor_grey), sd);
  cv::Mat out;
  cv::Mat z = (f - mean) / sd;
  z.convertTo(out, CV_8U, o.normalize_scale, 128.0);
  return out;
}

}  // namespace

int TrackedFrame::lostCount() const {
  int lost = 0;
  for (size_t i = 0; i < mf_left.size(); ++i)
    if (!mf_left[i].allFinite() || i >= mf_right.size() || !mf_right[i].allFinite()) ++lost;
  return lost;
}

Expected<cv::Mat> TrackingController::checkFrame(const cv::Mat& image, const PinholeCamera& cam,
                                                 const char* which) const {
  if (image.empty()) return makeError(std::string("tracking: the ") + which + " frame is empty");
  if (image.cols != cam.width || image.rows != cam.height)
    return makeError(std::string("tracking: the ") + which + " frame is " +
                     sizeText(image.cols, image.rows) + ", the calibration expects " +
                     sizeText(cam.width, cam.height));
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    return makeError(std::string("tracking: the ") + which + " frame is not 8-bit grey or colour");
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

Expected<TrackingController> TrackingController::create(const StereoRig& rig,
                                                        const TrackingStart& start,
                                                        const TrackingOptions& options) {
  TrackingController c;
  c.rig_ = rig;
  c.F_ = rig.fundamental();
  c.options_ = options;
  const size_t n = start.mf_left.size();
  if (n < 3) return makeError("tracking: " + std::to_string(n) + " MFs, at least 3 are needed");
  if (start.mf_right.size() != n)
    return makeError("tracking: " + std::to_string(n) + " MFs in CamL but " +
                     std::to_string(start.mf_right.size()) + " in CamR");
  auto left = c.checkFrame(start.left, rig.left, "left start");
  if (!left) return left.error();
  auto right = c.checkFrame(start.right, rig.right, "right start");
  if (!right) return right.error();
  if (options.supervision && options.noise.measure) {
    // ImageNoiseOptions: the thresholds the sensor noise sets, at this sensor's noise.
    const double sl = mfRegionNoiseSigma(*left, start.mf_left, options.noise.roi_margin_px);
    const double sr = mfRegionNoiseSigma(*right, start.mf_right, options.noise.roi_margin_px);
    c.noise_ = noiseScaling(std::sqrt(0.5 * (sl * sl + sr * sr)), options);
    c.options_ = scaleTrackingOptionsToNoise(options, c.noise_);
    char detail[200];
    std::snprintf(detail, sizeof detail,
                  "%.2f grey (CamL %.2f, CamR %.2f) against the %.2f the thresholds assume: %s", c.noise_.measured_sigma_grey,
                  sl, sr, c.noise_.assumed_sigma_grey,
                  c.noise_.ratio > 1.0 ? "reference ZNCC noise-corrected, drift gate and image sigma scaled" : "unchanged");
    c.last_.events.push_back({"image_noise", View::Left, -1, detail});
  }

  const int sampson = c.options_.supervision ? c.options_.sampson_iterations : 0;
  StereoMeasurement m = measureStereo(rig, c.F_, start.mf_left, start.mf_right, sampson,
                                      c.options_.triangulation);
  if (m.failed > 0)
    return makeError("tracking: " + std::to_string(m.failed) +
                     " start MFs cannot be triangulated (missing, or behind the cameras)");
  const bool setup_model = c.options_.supervision && c.options_.fine.setup_reference &&
                           size_t(start.setup_cloud.cols()) == n && start.setup_mf_left.size() == n &&
                           start.setup_mf_right.size() == n && !start.setup_left.empty() &&
                           !start.setup_right.empty();
  Expected<FineReference> ref = makeError("no reference");
  if (setup_model) {
    auto sl = c.checkFrame(start.setup_left, rig.left, "left set-up");
    if (!sl) return sl.error();
    auto sr = c.checkFrame(start.setup_right, rig.right, "right set-up");
    if (!sr) return sr.error();
    ref = makeFineReference(start.setup_cloud, *sl, *sr, start.setup_mf_left, start.setup_mf_right);
  } else {
    ref = makeFineReference(m.mf_3d, *left, *right, m.mf_left, m.mf_right);
  }
  if (!ref) return makeError("tracking start: " + ref.message());
  c.reference_ = std::move(*ref);
  MfSet set;
  set.mf_left = m.mf_left;
  set.mf_right = m.mf_right;
  set.mf_3d = m.mf_3d;
  if (setup_model) {
    // The re-initialized MFs are checked against the set-up's model like any tracked frame.
    set.measured_left.assign(n, true);
    set.measured_right.assign(n, true);
    for (size_t i = 0; i < n; ++i) {
      if (start.predicted_left.size() == n && start.predicted_left[i]) set.measured_left[i] = false;
      if (start.predicted_right.size() == n && start.predicted_right[i]) set.measured_right[i] = false;
    }
    const TopologyBuffers tl = buildTopologyBuffers(m.mf_left), tr = buildTopologyBuffers(m.mf_right);
    const MfSet measured_set = set;
    std::vector<bool> measured_both(n);  // the fusion takes MFs measured in both views only
    for (size_t i = 0; i < n; ++i) measured_both[i] = set.measured_left[i] && set.measured_right[i];
    std::vector<SupervisionEvent> events;
    FineOutcome fine = superviseFine(rig, c.F_, c.reference_, tl, tr, *left, *right, c.options_, set, events);
    // FineSupervisionOptions::start_fusion (start_model_fusion.h): on a turned arrival the
    // set-up cloud's depth errors are lateral errors in the start frame; its verified MFs are
    // fused into the model and the start frame is supervised again against it. The pose and the
    // fused points are refined in turn (each fusion from the set-up cloud, with the latest pose).
    const FineSupervisionOptions& fo = c.options_.fine;
    const StereoPointNoise setup_noise{fo.start_fusion_setup_view_sigma_px, fo.start_fusion_setup_disparity_sigma_px};
    const StereoPointNoise start_noise{fo.start_fusion_start_view_sigma_px, fo.start_fusion_start_disparity_sigma_px};
    std::optional<StartModelFusion> fusion;
    for (int pass = 0; fo.start_fusion && pass < fo.start_fusion_passes && fine.reference_to_current; ++pass) {
      StartModelFusion f = fuseStartIntoModel(rig, start.setup_cloud, measured_set.mf_3d, measured_both,
                                              *fine.reference_to_current, setup_noise, start_noise, fo.start_fusion_chi2);
      if (f.fusedCount() == 0) break;
      auto fused_ref = makeFineReference(f.model, c.reference_.image_left, c.reference_.image_right,
                                         start.setup_mf_left, start.setup_mf_right);
      if (!fused_ref) break;
      c.reference_ = std::move(*fused_ref);
      fusion = std::move(f);
      set = measured_set;
      events.clear();
      fine = superviseFine(rig, c.F_, c.reference_, tl, tr, *left, *right, c.options_, set, events);
    }
    if (fusion)
      for (size_t i = 0; i < n; ++i)
        if (fusion->fused[i]) {
          char detail[112];
          std::snprintf(detail, sizeof detail, "set-up point predicted %.2f px off here, chi2 %.2f with the start frame's",
                        fusion->setup_image_sigma_px[i], fusion->chi2[i]);
          events.push_back({"fine_model_fused", View::Left, int(i), detail});
          events.push_back({"fine_model_fused", View::Right, int(i), detail});
        }
    c.last_.events.insert(c.last_.events.end(), events.begin(), events.end());
    c.last_.fine_path = fine.path;
    c.motion_prior_ = MotionPrior(c.reference_.cloud.rowwise().mean(), c.options_.motion_prior);
    if (fine.reference_to_current) {
      c.motion_prior_.record(kNaN, *fine.reference_to_current, fine.information, nullptr);
      // MotionPriorOptions::seed_from_arrival: the velocity object detection measured.
      const ArrivalVelocity v = arrivalVelocity(rig, set.mf_3d, start.arrival);
      if (v.valid && c.motion_prior_.seedVelocity(v.velocity, v.covariance, v.span_s)) {
        char detail[160];
        std::snprintf(detail, sizeof detail,
                      "seeded from the arrival over %.1f s: velocity %.2f %.2f %.2f mm/s, sigma %.2f %.2f %.2f mm/s",
                      v.span_s, v.velocity.x() * 1e3, v.velocity.y() * 1e3, v.velocity.z() * 1e3,
                      std::sqrt(v.covariance(0, 0)) * 1e3, std::sqrt(v.covariance(1, 1)) * 1e3,
                      std::sqrt(v.covariance(2, 2)) * 1e3);
        c.last_.events.push_back({"motion_prior_seeded", View::Right, -1, detail});
      }
    }
    // A fused MF's set-up window was seen from that other viewpoint too (bevel faces foreshortened
    // and lit differently): its reference window is the start frame's, at the supervised start
    // position (ReferenceRegistrationOptions::start_appearance).
    if (c.options_.reference.start_appearance && fusion) {
      c.start_image_[0] = *left;
      c.start_image_[1] = *right;
      c.start_mf_[0] = set.mf_left;
      c.start_mf_[1] = set.mf_right;
      c.start_appearance_ = fusion->fused;
    }
  }
  c.last_.mf_left = set.mf_left;
  c.last_.mf_right = set.mf_right;
  c.last_.mf_3d = set.mf_3d;
  c.start_cloud_ = set.mf_3d;
  c.topology_[0] = buildTopologyBuffers(set.mf_left);
  c.topology_[1] = buildTopologyBuffers(set.mf_right);
  const TrackingLkOptions& lk = options.lk;
  c.pyramid_[0] = buildFramePyramid(options.supervision ? lkImage(*left, lk) : *left, lk);
  c.pyramid_[1] = buildFramePyramid(options.supervision ? lkImage(*right, lk) : *right, lk);
  return c;
}

std::array<std::vector<bool>, 2> TrackingController::correctAgainstReference(const cv::Mat& left, const cv::Mat& right,
                                                                             CoarseOutcome& coarse,
                                                                             std::vector<SupervisionEvent>& events) const {
  const ReferenceRegistrationOptions& o = options_.reference;
  const double gain = referenceFusionGain(o.lk_step_sigma_px, o.match_sigma_px);
  // Both views or neither: triangulated with the other view's extrapolation, a one-view
  // correction moves the disparity (1 px is ~19 mm of depth at 3.1 m); an MF re-emerging in one
  // view only snapped alone (door-all 10 fps s1, frame 234: 2.7 px). The exception
  // (ReferenceRegistrationOptions::one_view_matches) is an MF LK measured in one view only, when
  // the fine fit takes it as a one-view observation and re-projects its other view.
  const FineSupervisionOptions& fo = options_.fine;
  const bool one_view = o.one_view_matches && fo.fit_one_view_mfs && fo.fit_measured_only && fo.image_space_fit;
  std::vector<ReferenceMatch> match[2];
  for (int v = 0; v < 2; ++v) {
    const std::vector<Vec2>& ref_mf = v == 0 ? reference_.mf_left : reference_.mf_right;
    const cv::Mat& ref_img = v == 0 ? reference_.image_left : reference_.image_right;
    const std::vector<Vec2>& previous = v == 0 ? last_.mf_left : last_.mf_right;
    const Eigen::Matrix2d A = patternAffine(ref_mf, previous);
    const Eigen::Matrix2d A_start = start_appearance_.empty() ? A : patternAffine(start_mf_[v], previous);
    const CoarseViewOutcome& view = coarse.view[v];
    for (size_t i = 0; i < view.positions.size() && i < ref_mf.size(); ++i) {
      const bool from_start = i < start_appearance_.size() && start_appearance_[i];
      match[v].push_back(registerToReference(from_start ? start_image_[v] : ref_img, from_start ? start_mf_[v][i] : ref_mf[i],
                                             v == 0 ? left : right, view.positions[i], from_start ? A_start : A, o,
                                             noise_.excess_variance_grey2));
    }
  }
  const std::vector<bool> lk_measured[2] = {coarse.view[0].measured, coarse.view[1].measured};
  std::array<std::vector<bool>, 2> registered;
  for (int v = 0; v < 2; ++v) {
    CoarseViewOutcome& view = coarse.view[v];
    registered[v].assign(view.positions.size(), false);
    for (size_t i = 0; i < match[v].size(); ++i) {
      const ReferenceMatch& m = match[v][i];
      // One view alone only for an MF LK measured in this view and not in the other: the match
      // confirms that measurement (see track()). An MF LK measured in both views is moved in both
      // or neither (a one-view shift of it is a disparity change); one LK lost in this view has
      // re-emerged, and its first match can be biased by the occluder's edge beside its window
      // (test_tracking_controller, OneViewMfsUnderAnOccluderDoNotDegradeTheMotion: ~1 px).
      const bool other = i < match[1 - v].size() && match[1 - v][i].accepted;
      if (!m.accepted || (!other && !(one_view && lk_measured[v][i] && !lk_measured[1 - v][i]))) continue;
      // A measured MF moves by the fusion gain toward its reference match; an MF LK did not
      // measure has nothing better than it.
      const double k = view.measured[i] ? gain : 1.0;
      if (k * m.shift_px >= o.event_min_shift_px) {
        char detail[112];
        std::snprintf(detail, sizeof detail, "moved %.2f px toward its match %.2f px away, zncc %.3f%s",
                      k * m.shift_px, m.shift_px, m.zncc, view.measured[i] ? "" : " (LK had not measured it)");
        events.push_back({"reference_corrected", View(v), int(i), detail});
      }
      view.positions[i] += k * (m.position - view.positions[i]);
      view.measured[i] = true;
      registered[v][i] = true;
    }
  }
  return registered;
}

namespace {

// The last motion scaled to `steps` intervals (rigid_motion.h scaledMotion); one interval, or an
// unusable count, is the motion itself.
RigidTransform stepMotion(const RigidTransform& m, double steps) {
  if (steps == 1.0 || !std::isfinite(steps) || steps < 0.0) return m;
  return scaledMotion(m, steps);
}

}  // namespace

Expected<TrackedFrame> TrackingController::track(const cv::Mat& left_in, const cv::Mat& right_in,
                                                 double motion_steps, double elapsed_s) {
  auto left = checkFrame(left_in, rig_.left, "left");
  if (!left) return left.error();
  auto right = checkFrame(right_in, rig_.right, "right");
  if (!right) return right.error();
  const size_t n = last_.mf_left.size();
  const TrackingLkOptions& lko = options_.lk;
  FramePyramid cur[2] = {buildFramePyramid(options_.supervision ? lkImage(*left, lko) : *left, lko),
                         buildFramePyramid(options_.supervision ? lkImage(*right, lko) : *right, lko)};
  const std::vector<Vec2>* prev[2] = {&last_.mf_left, &last_.mf_right};

  // Where the previous inter-frame motion puts the MFs now (LK start and coarse fallback).
  std::vector<Vec2> predicted[2];
  const RigidTransform step = stepMotion(last_.motion, motion_steps);
  if (options_.supervision && last_.motion_valid) {
    for (auto& p : predicted) p.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const Vec3 X = step.apply(last_.mf_3d.col(long(i)));
      predicted[0][i] = projectLeft(rig_, X);
      predicted[1][i] = projectRight(rig_, X);
    }
  }
  const bool use_guess = options_.supervision && options_.lk.predict_from_previous_motion;
  TrackingLkOptions lk_options = options_.lk;
  lk_options.brightness_change = options_.supervision && options_.lk.brightness_change;  // plain LK: the thesis'
  LkTrack lk[2];
  for (int v = 0; v < 2; ++v)
    lk[v] = trackLk(pyramid_[v], cur[v], *prev[v], use_guess ? predicted[v] : std::vector<Vec2>{},
                    lk_options);
  const std::vector<size_t> relit = applyBrightnessChanges(lk[0], lk[1], lk_options);

  TrackedFrame out;
  for (int v = 0; v < 2; ++v) {
    int lost = 0;
    for (size_t i = 0; i < n; ++i)
      if (!lk[v].ok[i] && (*prev[v])[i].allFinite()) {
        ++lost;
        out.events.push_back({"lk_rejected", View(v), int(i),
                              "residual " + std::to_string(int(lk[v].residual[i]))});
      }
    (v == 0 ? out.lk_lost_left : out.lk_lost_right) = lost;
  }
  for (const size_t i : relit)
    for (int v = 0; v < 2; ++v) {
      const BrightnessChange& b = lk[v].brightness[i];
      char detail[96];
      std::snprintf(detail, sizeof detail, "brightness %+.1f grey (gain %.3f), residual %d", b.change_grey,
                    b.gain, int(b.residual));
      out.events.push_back({"lk_brightness_change", View(v), int(i), detail});
    }

  MfSet set;
  if (!options_.supervision) {
    // Plain LK: a rejected MF is lost.
    for (int v = 0; v < 2; ++v) {
      std::vector<Vec2>& dst = v == 0 ? set.mf_left : set.mf_right;
      dst = lk[v].position;
      for (size_t i = 0; i < n; ++i)
        if (!lk[v].ok[i]) dst[i] = Vec2(kNaN, kNaN);
    }
    StereoMeasurement m = measureStereo(rig_, F_, set.mf_left, set.mf_right, 0, options_.triangulation);
    set.mf_3d = m.mf_3d;
  } else {
    CoarseViewInput in[2];
    for (int v = 0; v < 2; ++v) {
      in[v].previous = *prev[v];
      in[v].tracked = lk[v].position;
      in[v].ok = lk[v].ok;
      in[v].topology = &topology_[v];
      in[v].predicted = predicted[v];
    }
    CoarseOutcome coarse = superviseCoarse(in[0], in[1], options_.coarse);
    out.events.insert(out.events.end(), coarse.events.begin(), coarse.events.end());
    std::array<std::vector<bool>, 2> registered;
    if (options_.reference.enabled) registered = correctAgainstReference(*left, *right, coarse, out.events);
    StereoMeasurement m = measureStereo(rig_, F_, coarse.view[0].positions, coarse.view[1].positions,
                                        options_.sampson_iterations, options_.triangulation);
    set.mf_left = m.mf_left;
    set.mf_right = m.mf_right;
    set.mf_3d = m.mf_3d;
    // An MF that cannot be triangulated keeps the place the previous motion gives it.
    for (size_t i = 0; i < n; ++i) {
      if (set.mf_3d.col(long(i)).allFinite()) continue;
      const Vec3 X = step.apply(last_.mf_3d.col(long(i)));
      set.mf_3d.col(long(i)) = X;
      set.mf_left[i] = projectLeft(rig_, X);
      set.mf_right[i] = projectRight(rig_, X);
      out.events.push_back({"triangulation_failed", View::Right, int(i), "kept the predicted point"});
    }
    // A position measured in one view only carries no stereo check: it counts as a measurement
    // (FineSupervisionOptions::fit_one_view_mfs) only when it also matched the reference
    // appearance. LK alone follows an occluder's edge as readily as the MF (door-all 10 fps seed
    // 2, frame 205: three MFs hidden in CamR, LK-tracked 2-5 px off onto the person).
    for (std::vector<bool>* m : {&set.measured_left, &set.measured_right}) m->assign(n, false);
    for (size_t i = 0; i < n; ++i)
      for (int v = 0; v < 2; ++v)
        (v == 0 ? set.measured_left : set.measured_right)[i] =
            coarse.view[v].measured[i] &&
            (coarse.view[1 - v].measured[i] || (registered[v].size() == n && registered[v][i]));
    const std::optional<PosePrior> prior = motion_prior_.predict(elapsed_s);
    FineOutcome fine = superviseFine(rig_, F_, reference_, topology_[0], topology_[1], *left,
                                     *right, options_, set, out.events, prior ? &*prior : nullptr);
    out.fine_path = fine.path;
    if (fine.reference_to_current && !fine.information.isZero(0.0)) {
      // Where the prior outweighs the MFs (share > 0.5: a pose direction the measurements hardly
      // fix), the decision is shown: its share there and how far the pose sits from the prediction.
      const std::optional<MotionPrior::Share> sh =
          prior ? std::optional(MotionPrior::share(*prior, *fine.reference_to_current, fine.information)) : std::nullopt;
      if (sh && sh->max > 0.5) {
        const Eigen::Matrix<double, 6, 1> e = priorError(*fine.reference_to_current, *prior);
        char detail[160];
        std::snprintf(detail, sizeof detail,
                      "prior share %.2f (min %.3f), direction rot %.2f %.2f %.2f pos %.2f %.2f %.2f; "
                      "pose - prediction %.2f mm %.3f deg",
                      sh->max, sh->min, sh->direction_of_max[0], sh->direction_of_max[1], sh->direction_of_max[2],
                      sh->direction_of_max[3], sh->direction_of_max[4], sh->direction_of_max[5],
                      e.tail<3>().norm() * 1e3, e.head<3>().norm() * 180.0 / 3.14159265358979323846);
        out.events.push_back({"motion_prior", View::Right, -1, detail});
      }
      motion_prior_.record(elapsed_s, *fine.reference_to_current, fine.information, prior ? &*prior : nullptr);
    } else {
      motion_prior_.reset();
    }
    topology_[0] = buildTopologyBuffers(set.mf_left);
    topology_[1] = buildTopologyBuffers(set.mf_right);
  }

  out.mf_left = std::move(set.mf_left);
  out.mf_right = std::move(set.mf_right);
  out.mf_3d = std::move(set.mf_3d);
  if (auto motion = estimateMotion(last_.mf_3d, out.mf_3d, options_.motion)) {
    out.motion = *motion;
    out.motion_valid = true;
  } else {
    out.events.push_back({"motion_unavailable", View::Right, -1, motion.message()});
  }
  if (auto pose = estimateMotion(start_cloud_, out.mf_3d, options_.motion)) out.pose = *pose;

  pyramid_[0] = std::move(cur[0]);
  pyramid_[1] = std::move(cur[1]);
  last_ = out;
  return out;
}

}  // namespace pm
