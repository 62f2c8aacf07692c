#include "engine/tracking/object_detector.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "engine/tracking/noise_estimate.h"
#include "engine/tracking/signature_patch.h"

namespace pm {

std::string describeDetection(const CameraDetection& c) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(2);
  s << "confidence " << c.confidence << "/" << c.ratios.size() << "; ratio/threshold";
  for (size_t i = 0; i < c.ratios.size(); ++i)
    s << " " << c.ratios[i] << "/" << (i < c.thresholds.size() ? c.thresholds[i] : 0.0);
  return s.str();
}

Expected<ObjectDetector> ObjectDetector::create(const InitializationData& init,
                                                const DetectionOptions& options) {
  const int n = init.mfCount();
  if (n == 0) return makeError("object detection: the initialization data has no MFs");
  ObjectDetector d;
  d.options_ = options;
  d.init_mfs_[0] = init.mf_left;
  d.init_mfs_[1] = init.mf_right;
  if (init.mf_3d.cols() == n) d.mf_3d_ = init.mf_3d;
  d.required_ = options.required_mfs < 0 ? n : std::min(options.required_mfs, n);
  const cv::Mat* bgs[2] = {&init.background_left, &init.background_right};
  const std::vector<cv::Mat>* patches[2] = {&init.patches_left, &init.patches_right};
  const std::vector<cv::Rect>* rects[2] = {&init.patch_rects_left, &init.patch_rects_right};
  for (int v = 0; v < 2; ++v) {
    const char* name = viewName(static_cast<View>(v));
    if (bgs[v]->empty() || bgs[v]->type() != CV_8UC1)
      return makeError(std::string("object detection: the ") + name + " background is missing or not grey");
    if (static_cast<int>(patches[v]->size()) != n || static_cast<int>(rects[v]->size()) != n)
      return makeError(std::string("object detection: the initialization data has ") +
                       std::to_string(patches[v]->size()) + " " + name + " patches for " +
                       std::to_string(n) + " MFs");
    CameraModel& c = d.cams_[v];
    c.background = *bgs[v];
    c.patches = *patches[v];
    c.patch_rects = *rects[v];
    c.init_frame = v == 0 ? init.init_left : init.init_right;
    if (!c.init_frame.empty()) cv::pyrDown(c.init_frame, c.init_half);
    if (!c.init_frame.empty() && (c.init_frame.size() != c.background.size() || c.init_frame.type() != CV_8UC1))
      return makeError(std::string("object detection: the ") + name + " init frame does not match the background");
    const bool arrival_templates = !c.init_frame.empty();
    for (int i = 0; i < n; ++i) {
      const cv::Rect& r = c.patch_rects[i];
      if (r.area() == 0 || (r & cv::Rect(0, 0, c.background.cols, c.background.rows)) != r ||
          c.patches[i].size() != r.size())
        return makeError("object detection: " + std::string(name) + " patch of MF " +
                         std::to_string(i) + " does not match its rectangle");
      c.mf_roi = i == 0 ? r : (c.mf_roi | r);
      if (arrival_templates) {
        // The arrival rule's templates: the MF's init rect at full and at half resolution.
        const cv::Rect rh = cv::Rect(r.x / 2, r.y / 2, std::max(1, r.width / 2), std::max(1, r.height / 2)) &
                            cv::Rect(0, 0, c.init_half.cols, c.init_half.rows);
        c.half_rects.push_back(rh);
        c.full_templates.emplace_back(c.init_frame(r));
        c.half_templates.emplace_back(rh.area() > 0 ? c.init_half(rh) : cv::Mat());
      }
    }
    if (arrival_templates) {
      // The arrival rule's per-MF ZNCC level at this sensor's noise (arrival_reference_noise_grey).
      const double noise = estimateNoiseSigma(c.init_frame(c.mf_roi));  // grey levels
      const double s2n = noise * noise, s2r = std::pow(options.arrival_reference_noise_grey, 2);
      for (int i = 0; i < n; ++i) {
        cv::Scalar mean, sd;
        cv::meanStdDev(c.init_frame(c.patch_rects[i]), mean, sd);
        const double signal = std::max(0.0, sd[0] * sd[0] - s2n);  // the template's noise removed
        double scale = 1.0;
        if (options.arrival_reference_noise_grey > 0 && signal > 0)
          scale = std::min(1.0, (signal / (signal + s2n)) / (signal / (signal + s2r)));
        c.arrival_min_zncc.push_back(options.arrival_min_zncc * scale);
      }
    }
    // Per-MF thresholds from the init frame's own mask displaced by the tolerance.
    const cv::Mat& init_frame = v == 0 ? init.init_left : init.init_right;
    c.thresholds.assign(n, options.similarity_min);
    if (options.localization_tolerance_px > 0 && init_frame.size() == c.background.size()) {
      cv::Mat diff;
      cv::absdiff(init_frame, c.background, diff);
      const double t = backgroundThreshold(diff, options.patch,
                                           options.patch.max_over_mf_roi ? c.mf_roi : cv::Rect());
      const int d = static_cast<int>(std::lround(options.localization_tolerance_px));
      const cv::Rect image(0, 0, diff.cols, diff.rows);
      for (int i = 0; i < n; ++i) {
        double s_min = 1.0;
        for (const cv::Point shift : {cv::Point(d, 0), cv::Point(-d, 0), cv::Point(0, d), cv::Point(0, -d)}) {
          const cv::Rect moved = c.patch_rects[i] + shift;
          if ((moved & image) != moved) continue;
          s_min = std::min(s_min, patchSimilarity(binaryPatch(diff, moved, t), c.patches[i]));
        }
        c.thresholds[i] = std::clamp(s_min, options.similarity_min,
                                     std::max(options.similarity_min, options.max_similarity_threshold));
      }
    }
  }
  return d;
}

CameraDetection ObjectDetector::processCamera(View view, const cv::Mat& grey) const {
  const CameraModel& c = cams_[static_cast<int>(view)];
  CameraDetection out;
  out.processed = true;
  // Guided: the absolute difference is needed only where the threshold's maximum is taken
  // (whole image, as in 4.2.4, or the MF ROI) and inside the patches.
  const cv::Rect region = options_.patch.max_over_mf_roi ? c.mf_roi : cv::Rect(0, 0, grey.cols, grey.rows);
  cv::Mat diff(grey.size(), CV_8U);
  cv::Mat d = diff(region);
  cv::absdiff(grey(region), c.background(region), d);
  const double t = backgroundThreshold(diff, options_.patch, region);
  out.ratios.resize(c.patches.size());
  out.thresholds = c.thresholds;
  for (size_t i = 0; i < c.patches.size(); ++i) {
    const cv::Mat p = binaryPatch(diff, c.patch_rects[i], t);
    out.ratios[i] = patchSimilarity(p, c.patches[i]);
    if (out.ratios[i] >= c.thresholds[i]) ++out.confidence;
  }
  return out;
}

Expected<cv::Mat> ObjectDetector::toGrey(View view, const cv::Mat& m) const {
  const cv::Mat& bg = cams_[static_cast<int>(view)].background;
  const char* name = viewName(view);
  if (m.empty()) return makeError(std::string("object detection: the ") + name + " frame is empty");
  if (m.size() != bg.size()) {
    std::ostringstream s;
    s << "object detection: the " << name << " frame is " << m.cols << "x" << m.rows
      << " but the panel type's background is " << bg.cols << "x" << bg.rows;
    return makeError(s.str());
  }
  if (m.type() == CV_8UC1) return m;
  if (m.type() != CV_8UC3)
    return makeError(std::string("object detection: the ") + name + " frame is not 8-bit grey or BGR");
  cv::Mat grey;
  cv::cvtColor(m, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

Expected<DetectionResult> ObjectDetector::process(const cv::Mat& left, const cv::Mat& right) const {
  cv::Mat grey[2];
  const cv::Mat* in[2] = {&left, &right};
  for (int v = 0; v < 2; ++v) {
    auto g = toGrey(static_cast<View>(v), *in[v]);
    if (!g) return g.error();
    grey[v] = *g;
  }
  DetectionResult r;
  const View first = options_.arrival_camera;
  const View second = first == View::Left ? View::Right : View::Left;
  CameraDetection& a = first == View::Left ? r.left : r.right;
  CameraDetection& b = first == View::Left ? r.right : r.left;
  a = processCamera(first, grey[static_cast<int>(first)]);
  if (a.confidence >= required_) {
    b = processCamera(second, grey[static_cast<int>(second)]);
    r.detected = b.confidence >= required_;
  }
  return r;
}

PanelOffset ObjectDetector::measureOffset(View view, const cv::Mat& grey) const {
  const CameraModel& c = cams_[static_cast<int>(view)];
  const int R = std::max(0, options_.arrival_search_px);
  PanelOffset out;
  if (c.init_frame.empty()) return out;
  // Each MF's 21x21 init neighbourhood is searched by ZNCC within +-R px. Grey levels, not the
  // binary signature: a turned panel's shading changes which pixels differ from the background
  // (door-rotated: the signature correlates <= 0.37 at its true place), while ZNCC absorbs the
  // shading's gain and offset and keeps the recess edges.
  // Coarse to fine, for speed: at half resolution (one pyrDown) over +-R, then at full
  // resolution over +-1 half-resolution pixel (+-2 px) around that peak; the score is the full-
  // resolution ZNCC.
  const int Rh = (R + 1) / 2, F = 2;
  // Only the MFs' region (even-aligned) is processed; copyMakeBorder of a ROI takes the real
  // neighbouring pixels where the image has them and replicates the border elsewhere.
  const int P = 2 * Rh + F;
  const cv::Rect image(0, 0, grey.cols, grey.rows);
  const int x0 = c.mf_roi.x & ~1, y0 = c.mf_roi.y & ~1;
  const cv::Rect region = cv::Rect(x0, y0, (c.mf_roi.br().x - x0 + 1) & ~1, (c.mf_roi.br().y - y0 + 1) & ~1) & image;
  cv::Mat half, padded;
  cv::copyMakeBorder(grey(region), padded, P, P, P, P, cv::BORDER_REPLICATE);
  cv::pyrDown(padded, half);
  // half(u, v) is the full-resolution pixel (region.x - P + 2u, region.y - P + 2v); P is even.
  std::vector<double> dx, dy, score;
  for (size_t i = 0; i < c.patch_rects.size(); ++i) {
    const cv::Rect& r = c.patch_rects[i];
    const cv::Rect& rh = c.half_rects[i];
    cv::Point coarse(0, 0);
    // The search window's top-left in `half`: the MF's half-resolution rect moved by -Rh.
    const int hx = rh.x - (region.x - P) / 2 - Rh, hy = rh.y - (region.y - P) / 2 - Rh;
    if (rh.area() > 0 && hx >= 0 && hy >= 0 && hx + rh.width + 2 * Rh <= half.cols &&
        hy + rh.height + 2 * Rh <= half.rows) {
      const ZnccPeak p = bestZncc(half(cv::Rect(hx, hy, rh.width + 2 * Rh, rh.height + 2 * Rh)), c.half_templates[i]);
      coarse = cv::Point(2 * (p.at.x - Rh), 2 * (p.at.y - Rh));
    }
    const ZnccPeak p = bestZncc(padded(cv::Rect(r.x - region.x + coarse.x - F + P, r.y - region.y + coarse.y - F + P,
                                                r.width + 2 * F, r.height + 2 * F)),
                                c.full_templates[i]);
    out.mf_offset.emplace_back(coarse.x + p.at.x - F, coarse.y + p.at.y - F);
    out.mf_matched.push_back(p.score >= c.arrival_min_zncc[i] && std::abs(out.mf_offset.back().x()) < R &&
                             std::abs(out.mf_offset.back().y()) < R);
    dx.push_back(coarse.x + p.at.x - F);
    dy.push_back(coarse.y + p.at.y - F);
    score.push_back(p.score);
  }
  // Only the MFs matched at the acceptance level count (an occluded MF finds nothing there); the
  // median of their displacements is robust to an MF matched to a look-alike corner.
  std::vector<double> mx, my, ms;
  for (size_t i = 0; i < score.size(); ++i)
    if (score[i] >= c.arrival_min_zncc[i]) {
      mx.push_back(dx[i]);
      my.push_back(dy[i]);
      ms.push_back(score[i]);
    }
  out.matched = int(ms.size());
  if (ms.empty()) return out;
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  out.offset = Vec2(median(mx), median(my));
  out.offset_px = out.offset.norm();
  out.similarity = median(ms);
  out.interior = std::abs(out.offset.x()) < R && std::abs(out.offset.y()) < R;
  return out;
}

namespace {
ArrivalTrajectory rigidTrajectory(const std::vector<Vec2>& init_left, const std::vector<Vec2>& init_right,
                                  const Points3& mf_3d, const StereoRig& rig, const ArrivalTrajectoryOptions& o) {
  if (mf_3d.cols() == 0 || mf_3d.cols() != long(init_left.size())) return ArrivalTrajectory(init_left, init_right, o);
  std::vector<Vec3> right, left;
  for (long i = 0; i < mf_3d.cols(); ++i) {
    right.push_back(mf_3d.col(i));
    left.push_back(rig.right_to_left.apply(mf_3d.col(i)));
  }
  return ArrivalTrajectory(init_left, init_right, o, makePatternView(rig.left, left), makePatternView(rig.right, right));
}
}  // namespace

ArrivalDetector::ArrivalDetector(ObjectDetector detector, const StereoRig& rig)
    : detector_(std::move(detector)),
      trajectory_(rigidTrajectory(detector_.init_mfs_[0], detector_.init_mfs_[1], detector_.mf_3d_, rig,
                                  detector_.options().trajectory)) {}

bool ArrivalDetector::movedAway(const PanelOffset& arrival_view) const {
  // Seen in an earlier frame, and now the arrival camera's MFs (at least the 3 of a consensus)
  // put it farther than the localization tolerance past its closest present offset, inside the
  // window: an occluder hiding MFs does not move the median offset away, and a median at the
  // window's edge is look-alike matches (2 Hz door-people: people in front of the panel).
  if (!std::isfinite(closest_present_px_) || arrival_view.matched < 3 || !arrival_view.interior) return false;
  return arrival_view.offset_px > closest_present_px_ + detector_.options().localization_tolerance_px;
}

Expected<ArrivalDecision> ArrivalDetector::process(const cv::Mat& left, const cv::Mat& right, double t) {
  ArrivalDecision d;
  auto sig = detector_.process(left, right);
  if (!sig) return sig.error();
  d.signatures = *sig;
  const DetectionOptions& o = detector_.options();
  if (!o.arrival_rule) {
    if (sig->detected) d.reason = DetectionReason::Localized;
    return d;
  }
  d.measured = true;
  d.present = true;
  const cv::Mat* in[2] = {&left, &right};
  // As in Fig. 4.9: the arrival camera first, the other one only once the part is present there.
  const int first = static_cast<int>(o.arrival_camera);
  for (int v : {first, 1 - first}) {
    if (!d.present) break;
    auto g = detector_.toGrey(static_cast<View>(v), *in[v]);
    if (!g) return g.error();
    d.offset[v] = detector_.measureOffset(static_cast<View>(v), *g);
    d.offset_px = std::max(d.offset_px, d.offset[v].offset_px);
    d.present = d.present && d.offset[v].interior && d.offset[v].matched >= o.arrival_min_matched_fraction * detector_.mfCount();
  }
  if (d.present)
    d.consensus = trajectory_.add(t, d.offset[0].mf_offset, d.offset[0].mf_matched, d.offset[1].mf_offset,
                                  d.offset[1].mf_matched);
  d.approach = trajectory_.predict(t);
  // The frame period: the shortest interval between processed frames so far (NaN on the first
  // frame). A dropped frame lengthens one interval, but the next frame still comes one period
  // later: door-all seed 1 dropped the frame at 16 s, and with the 4 s gap as the period, frame 8
  // (18 s) counted as nearest a closest approach predicted at 19.0 s (within half of 4 s) and fired
  // a frame early, 16 px off instead of 9 (20 s: 15 px).
  const double interval = t - last_t_;
  if (interval > 0.0 && !(interval >= period_)) period_ = interval;
  const double period = period_;
  last_t_ = t;
  // Re-initialization registers the init frames from the MFs it sees: with more than half of them
  // hidden (door-all at its closest approach: 4 of 10 MFs visible in CamR) it misplaces the
  // hidden ones by 10-18 px and tracking never recovers, so the arrival rule waits for a frame
  // whose consensus holds at least arrival_min_matched_fraction of the MFs in both views.
  const double needed = o.arrival_min_matched_fraction * detector_.mfCount();
  const bool well_seen = d.consensus.inliers[0] >= needed && d.consensus.inliers[1] >= needed;
  // Waiting for a better-seen frame is worth it only while the panel stays within the
  // localization tolerance of its predicted closest approach: at 0.5 Hz the next frame is ~11 px
  // farther (door-robot: CamR's 4/4 consensus at the minimum), at 10 fps ~0.6 px.
  // When even the predicted minimum leaves an MF beyond the tolerance (a turned or shifted
  // arrival: no frame meets "every MF within 10 px"), the acceptance is the frame nearest the
  // closest approach, within one frame: the next frame may be waited for only while it is at
  // most the one after the frame nearest the minimum (t + period <= t* + 1.5 periods). door-all
  // at 1 Hz: the next frame stays 10 px within the minimum for two frames past it (5.5 px per
  // frame) and the rule waited for the frame 3 frames late, 25 px off.
  auto can_wait = [&] {
    if (!d.approach.valid || !std::isfinite(period)) return false;
    const double next_px = trajectory_.predict(t + period).now_px;
    if (next_px > d.approach.worst_px + o.localization_tolerance_px) return false;
    return next_px <= o.localization_tolerance_px || t + period <= d.approach.t + 1.5 * period;
  };
  const bool usable = d.present && d.consensus.ok && (well_seen || !can_wait());
  // Background subtraction cannot tell a lighting change from an arrival (door-light: the
  // signatures were all reached at frame 7, 33 px before the init pose), so a full signature
  // set counts only when this frame's MF consensus confirms it: every MF (hidden ones included,
  // through the consensus motion) within the tolerance in both views.
  if (sig->detected && d.present && d.consensus.ok && d.consensus.worst_px <= o.localization_tolerance_px) {
    d.reason = DetectionReason::Localized;
  } else if (d.approach.valid && usable &&
             (d.approach.now_px <= o.localization_tolerance_px || atClosestApproach(d.approach, t, period, o.trajectory))) {
    // The trajectory says every MF is within the tolerance now, or this is the frame nearest the
    // predicted closest approach (the next frame would be farther), or the approach has passed
    // while occluders hid the MFs: the first frame since in which most MFs are seen again.
    d.reason = DetectionReason::Arrived;
  } else if (!d.approach.valid && previous_approach_.valid && usable &&
             atClosestApproach(previous_approach_, t, period, o.trajectory)) {
    // The previous frame waited for this one as the frame nearest its predicted minimum, and this
    // frame's offsets break the trajectory fit (its residual scale beyond the consensus tolerance):
    // the frames before it still agree on that minimum, and the next frame is farther from it.
    // A turned fender (25 deg, door-rotated's trajectory, seed 12): its silhouette MFs' windows
    // hold background, whose ZNCC peaks lag the panel's, and at the nearest frame the CamL fit's
    // scale rose to 2.7 px; the rule then waited until the panel left the window, 3 frames late,
    // and re-initialization there lost the panel (35 px RMS).
    d.reason = DetectionReason::Arrived;
  } else if (!d.present && (!d.approach.valid || t > d.approach.t) && movedAway(d.offset[first])) {
    // The panel was in the search window and is moving out of it, with no valid prediction or
    // past the predicted minimum, and no frame was usable (door-all at 0.5 Hz: three present
    // frames, CamR's consensus broken by the occluders; door-robot with a dropped frame: the
    // frames either side of the minimum have 4 of 10 MFs in CamR's consensus).
    // A missed panel is never marked, while re-initialization registers arrivals far larger than
    // the window (+-30 deg, +-45 cm): fire now, a frame late, rather than not at all.
    d.reason = DetectionReason::Arrived;
  }
  if (d.present) closest_present_px_ = std::min(closest_present_px_, d.offset[first].offset_px);
  previous_approach_ = d.approach;
  return d;
}

std::string describeArrival(const ArrivalDecision& d) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(2);
  for (int v = 0; v < 2; ++v)
    s << (v ? "; " : "") << viewName(static_cast<View>(v)) << " offset (" << d.offset[v].offset.x() << ", "
      << d.offset[v].offset.y() << ") px from " << d.offset[v].matched << " MFs, ZNCC " << d.offset[v].similarity
      << (d.offset[v].interior ? "" : " (window edge)");
  s << "; " << (d.present ? "present" : "not present");
  if (d.consensus.ok)
    s << ", consensus of " << d.consensus.inliers[0] << "/" << d.consensus.inliers[1] << " MFs"
      << (d.consensus.rigid[0] || d.consensus.rigid[1]
              ? std::string(" (rigid in ") + (d.consensus.rigid[0] && d.consensus.rigid[1] ? "both views"
                                              : d.consensus.rigid[0]                      ? "CamL"
                                                                                          : "CamR") + ")"
              : std::string())
      << ": worst MF " << d.consensus.worst_px << " px";
  if (d.approach.valid)
    s << ", closest approach predicted at t " << d.approach.t << " s, worst MF " << d.approach.worst_px << " px (now "
      << d.approach.now_px << " px; "
      << d.approach.frames << " frames, +-" << d.approach.t_sigma << " s, sigma L " << d.approach.sigma_px[0] << " R " << d.approach.sigma_px[1] << " px)";
  else
    s << ", no closest approach predicted (" << d.approach.frames << " frames)";
  return s.str();
}

}  // namespace pm
