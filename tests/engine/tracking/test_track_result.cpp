// Tracking result JSON round trip and errors, tracking options JSON, evaluation on known errors.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "engine/tracking/evaluation.h"
#include "engine/tracking/track_result.h"
#include "engine/tracking/tracking_options_json.h"

namespace pm {
namespace {

std::string tmpPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("pm_track_" + std::to_string(::getpid()) + name)).string();
}

TrackResult sample() {
  TrackResult r;
  r.dataset = "DS";
  r.panel_type = "door";
  r.mf_count = 3;
  r.detected_frame = 1;
  r.frames.resize(3);
  for (int k = 0; k < 3; ++k) {
    TrackFrameResult& f = r.frames[size_t(k)];
    f.index = k;
    f.t = 2.0 * k;
    f.state = k == 0 ? kStateWaiting : (k == 1 ? kStateReinit : kStateTracking);
    if (k == 0) continue;
    f.mf_left = {{100.25, 200.5}, {150, 210}, {130, 260}};
    f.mf_right = {{90, 201}, {141, 211}, {120, 261}};
    f.mf_3d = Points3(3, 3);
    f.mf_3d << 0.1, 0.2, 0.15, -0.1, -0.1, 0.05, 3.1, 3.12, 3.11;
    f.motion.t = Vec3(0.01 * k, 0, 0);
    f.motion_valid = k == 2;
  }
  r.frames[2].mf_left[1] = Vec2(std::nan(""), std::nan(""));  // a lost MF
  r.frames[2].events.push_back({"coarse_corrected", View::Right, 2, "LK off by (3, 0) px"});
  return r;
}

TEST(TrackResult, RoundTripsEveryField) {
  const std::string p = tmpPath("rt.json");
  const TrackResult r = sample();
  ASSERT_TRUE(writeTrackResult(r, p).ok());
  auto back = readTrackResult(p);
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_EQ(back->detected_frame, 1);
  ASSERT_EQ(back->frames.size(), 3u);
  EXPECT_EQ(back->frames[0].state, kStateWaiting);
  EXPECT_TRUE(back->frames[0].mf_left.empty());
  EXPECT_EQ(back->frames[1].mf_left[0], Vec2(100.25, 200.5));
  EXPECT_FALSE(back->frames[2].mf_left[1].allFinite());
  EXPECT_TRUE(back->frames[2].mf_3d.isApprox(r.frames[2].mf_3d));
  EXPECT_TRUE(back->frames[2].motion_valid);
  EXPECT_DOUBLE_EQ(back->frames[2].motion.t.x(), 0.02);
  ASSERT_EQ(back->frames[2].events.size(), 1u);
  EXPECT_EQ(back->frames[2].events[0].kind, "coarse_corrected");
  EXPECT_EQ(back->frames[2].events[0].view, View::Right);
  EXPECT_EQ(back->frames[2].events[0].mf, 2);
  std::filesystem::remove(p);
}

TEST(TrackResult, ErrorsNameTheFileAndTheKey) {
  const std::string p = tmpPath("bad.json");
  EXPECT_NE(readTrackResult(p).message().find("cannot open"), std::string::npos);
  std::ofstream(p) << "{ not json";
  EXPECT_NE(readTrackResult(p).message().find("not valid JSON"), std::string::npos);
  std::ofstream(p) << R"({"format":"panelmark-track-result","format_version":1,
    "frames":[{"index":0,"mf_left":[[1,2],[3]]}]})";
  auto r = readTrackResult(p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find(p), std::string::npos);
  EXPECT_NE(r.message().find("frames[0].mf_left[1]"), std::string::npos) << r.message();
  std::ofstream(p) << R"({"format":"something-else","frames":[]})";
  EXPECT_NE(readTrackResult(p).message().find("format"), std::string::npos);
  std::filesystem::remove(p);
}

TEST(TrackingOptionsJson, OverridesOnlyTheGivenKeysAndRejectsUnknownOnes) {
  auto o = trackingOptionsFromJson(R"({"fine": {"drift_threshold": 0.03}, "motion": "kuang-liu"})");
  ASSERT_TRUE(o.ok()) << o.message();
  EXPECT_DOUBLE_EQ(o->fine.drift_threshold, 0.03);
  EXPECT_EQ(o->motion, MotionMethod::KuangLiu);
  EXPECT_DOUBLE_EQ(o->lk.residual_gate, 350.0);  // default kept
  auto bad = trackingOptionsFromJson(R"({"fine": {"drift": 0.03}})", "opts.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("opts.json: fine.drift: unknown key"), std::string::npos) << bad.message();
  EXPECT_FALSE(trackingOptionsFromJson(R"({"lk": {"window_px": 7.5}})").ok());
  auto round = trackingOptionsFromJson(trackingOptionsToJson(TrackingOptions{}));
  ASSERT_TRUE(round.ok()) << round.message();
  EXPECT_EQ(round->vnc.search_px, 7);
  // The drift correction's fields (tracking_options.h, ReferenceRegistrationOptions).
  auto ref = trackingOptionsFromJson(R"({"reference": {"enabled": false, "min_zncc": 0.95, "match_sigma_px": 0.5}})");
  ASSERT_TRUE(ref.ok()) << ref.message();
  EXPECT_FALSE(ref->reference.enabled);
  EXPECT_DOUBLE_EQ(ref->reference.min_zncc, 0.95);
  EXPECT_DOUBLE_EQ(ref->reference.match_sigma_px, 0.5);
  EXPECT_DOUBLE_EQ(ref->reference.max_shift_px, 3.5);  // default kept
  EXPECT_FALSE(trackingOptionsFromJson(R"({"reference": {"window_px": 1}})").ok());
}

// Evaluation against a hand-made truth: known 2D offsets, known 3D errors, a lost MF.
TEST(Evaluation, ReportsKnownErrors) {
  TrackResult r = sample();
  Truth t;
  t.dir = "DS";
  for (int k = 0; k < 3; ++k) {
    TruthFrame tf;
    tf.index = k;
    const TrackFrameResult& f = r.frames[size_t(k)];
    if (k == 0) {
      tf.pose.mf_left = tf.pose.mf_right = std::vector<Vec2>(3, Vec2::Zero());
      tf.pose.mf_3d = Points3::Zero(3, 3);
    } else {
      tf.pose.mf_left = r.frames[1].mf_left;
      tf.pose.mf_right = r.frames[1].mf_right;
      for (auto& p : tf.pose.mf_left) p.x() -= 0.5 * k;  // result is 0.5 px (k=1), 1 px (k=2) right
      tf.pose.mf_3d = f.mf_3d;
      tf.pose.mf_3d(2, 0) += 0.004;                     // 4 mm in Z on MF 0
    }
    tf.visible_left = {true, true, k != 2};
    tf.visible_right = {true, true, true};
    tf.motion.t = Vec3(0.012 * k, 0, 0);  // frame 2: 0.024 true vs 0.02 estimated
    t.frames.push_back(tf);
  }
  auto e = evaluateTrackResult(r, t);
  ASSERT_TRUE(e.ok()) << e.message();
  EXPECT_EQ(e->frames_scored, 2);
  EXPECT_EQ(e->min_mf_count, 2);
  EXPECT_EQ(e->lost_mf_frames, 1);
  EXPECT_NEAR(e->left.visible.max_norm, 1.0, 1e-12);
  EXPECT_NEAR(e->left.hidden.max_norm, 1.0, 1e-12);  // MF 2 hidden in frame 2
  EXPECT_NEAR(e->right.visible.max_norm, 0.0, 1e-12);
  EXPECT_NEAR(e->mf_3d.max_abs.z(), 0.004, 1e-12);
  EXPECT_NEAR(e->mf_3d.rmse.z(), 0.004 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(e->drift.max_norm, 0.5, 1e-12);        // 0.5 px more than at re-initialization
  ASSERT_EQ(e->motions_scored, 1);
  EXPECT_NEAR(e->translation.rmse_norm, 0.004, 1e-12);  // 0.02 estimated vs 0.024 true
}

}  // namespace
}  // namespace pm
