// A CamR corner refined around the coarse gate's prediction and re-measured where the stereo corner
// step's registration finds CamL's MF (gate_prediction_remeasure.h). The case of
// v-door-all-noise4 seed 22, MF 1, built synthetically: a 25-grey-level corner of the door's window
// band (the band darker than the skin below a straight top edge, closed on the right by a slanted
// edge), sigma-4 sensor noise, 0.7 px optics blur, seen by the default SSPME rig at 3.1 m; the
// gate's prediction had refined to a noise corner on the top edge 10 px from the vertex.
// Truth: the exact projections of the 3D vertex, so every tolerance is against them.

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "engine/station/default_rigs.h"
#include "engine/tracking/gate_prediction_remeasure.h"
#include "engine/tracking/mf_refinement.h"
#include "engine/tracking/panel_type_config.h"

namespace pm {
namespace {

constexpr double kSkin = 150, kBand = 125;  // the issue's 25-grey-level corner
constexpr double kNoise = 4.0;              // the failing render's sensor noise

// The band: below the top edge (y > 0) and left of the slanted edge through the vertex.
double band(double x, double y) { return (y > 0 && x < -0.6 * y) ? kBand : kSkin; }

// 640x480 skin image with the corner at `vertex`: 8x8 box supersampling over a 96x96 region
// around it, the simulator's 0.7 px optics blur, then Gaussian noise.
cv::Mat renderCorner(const Vec2& vertex, std::mt19937& rng) {
  cv::Mat img(480, 640, CV_32F, cv::Scalar(kSkin));
  constexpr int kSub = 8, kHalf = 48;
  const int x0 = static_cast<int>(vertex.x()) - kHalf, y0 = static_cast<int>(vertex.y()) - kHalf;
  for (int y = y0; y < y0 + 2 * kHalf; ++y)
    for (int x = x0; x < x0 + 2 * kHalf; ++x) {
      double s = 0;
      for (int j = 0; j < kSub; ++j)
        for (int i = 0; i < kSub; ++i)
          s += band(x - 0.5 + (i + 0.5) / kSub - vertex.x(), y - 0.5 + (j + 0.5) / kSub - vertex.y());
      img.at<float>(y, x) = static_cast<float>(s / (kSub * kSub));
    }
  cv::GaussianBlur(img, img, cv::Size(0, 0), 0.7);
  std::normal_distribution<float> n(0.0f, static_cast<float>(kNoise));
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) img.at<float>(y, x) += n(rng);
  cv::Mat g;
  img.convertTo(g, CV_8U);
  return g;
}

struct Case {
  StereoRig rig = defaultSspmeRig();
  Vec2 true_left, true_right;
  cv::Mat left, right;
  std::vector<Vec2> pl, pr;  // CamL's refined corner; CamR's corner refined around the prediction
  LeftCornerModels left_models;
  explicit Case(unsigned seed) {
    const Vec3 X(0.12, -0.15, 3.1);  // CamR, metres: an MF of the door at the set-up pose
    true_right = rig.right.project(X);
    true_left = rig.left.project(rig.right_to_left.apply(X));
    std::mt19937 rng(seed);
    left = renderCorner(true_left, rng);
    right = renderCorner(true_right, rng);
    const RefinedMfs l = refineMfs(left, {true_left}, MfRefinementOptions{});
    pl = l.points;
    left_models = {l.model_status, l.corner_points};
    pr = {true_right + Vec2(-10.0, 0.0)};  // on the top edge, 10 px from the vertex
  }
};

// Runs the set-up's two steps on the case: the stereo corner step, then the re-measure.
struct Outcome {
  StereoCornerResult first;
  bool remeasured = false;
  std::vector<SupervisionEvent> events;
};
Outcome run(Case& c, bool predicted, const SetupOptions& o = {}) {
  Outcome out;
  out.first = refineStereoCorners(c.left, c.right, c.pl, c.pr, {true}, o.stereo_corner, &out.events);
  out.remeasured = remeasureGatePredictions(c.left, c.right, c.rig, c.pl, c.pr, {predicted}, out.first,
                                            c.left_models, o, &out.events)[0];
  return out;
}

// The failure and its cure over 8 noise draws. Without the re-measure the stereo corner step keeps
// CamR 10 px off (its registration disagrees by more than its 1 px limit). With it, both views
// must end where a correct CamR match (refined at the truth, the control) takes them, within
// 0.05 px (5x cornerSubPix's 0.01 px convergence: the refinement starts from another point), and
// CamR's RMS against the truth within 1 px (the stereo corner step's agreement bound,
// max_disagreement_px). Measured: identical to the control in every draw, CamR 0.57 px RMS
// (the per-view refinement's noise on a 25-grey-level corner at sigma 4).
TEST(GatePredictionRemeasure, MeasuresCamRWhereTheRegistrationFindsCamLsCorner) {
  double sq_right = 0, sq_control = 0;
  int n = 0;
  for (unsigned seed = 1; seed <= 8; ++seed) {
    // Control: the same images with CamR's corner refined at the truth (what a correct match gives).
    Case ctl(seed);
    ctl.pr = refineMfs(ctl.right, {ctl.true_right}, MfRefinementOptions{}).points;
    run(ctl, false);
    sq_control += (ctl.pr[0] - ctl.true_right).squaredNorm();

    SetupOptions off;
    off.gate_prediction_remeasure.enabled = false;
    Case old(seed);
    const Outcome o_old = run(old, true, off);
    ASSERT_FALSE(o_old.first.applied[0]) << "seed " << seed;
    EXPECT_GT(o_old.first.disagreement_px[0], off.gate_prediction_remeasure.min_disagreement_px) << "seed " << seed;
    EXPECT_FALSE(o_old.remeasured);
    EXPECT_GT((old.pr[0] - old.true_right).norm(), 8.0) << "seed " << seed;  // the wrong point is kept

    Case c(seed);
    const Outcome o = run(c, true);
    EXPECT_TRUE(o.remeasured) << "seed " << seed;
    ASSERT_FALSE(o.events.empty());
    EXPECT_EQ(o.events.back().kind, "gate_prediction_remeasured") << o.events.back().detail;
    EXPECT_EQ(o.events.back().mf, 0);
    const double er = (c.pr[0] - c.true_right).norm();
    std::printf("[ measure ] seed %u: CamR %.2f -> %.3f px (control %.3f), CamL %.3f px (control %.3f)\n", seed,
                (old.pr[0] - old.true_right).norm(), er, (ctl.pr[0] - ctl.true_right).norm(),
                (c.pl[0] - c.true_left).norm(), (ctl.pl[0] - ctl.true_left).norm());
    EXPECT_LE((c.pr[0] - ctl.pr[0]).norm(), 0.05) << "seed " << seed;
    EXPECT_LE((c.pl[0] - ctl.pl[0]).norm(), 0.05) << "seed " << seed;
    sq_right += er * er;
    ++n;
  }
  const double rms = std::sqrt(sq_right / n);
  std::printf("[ measure ] re-measured CamR RMS %.3f px; control %.3f px\n", rms, std::sqrt(sq_control / n));
  EXPECT_LE(rms, 1.0);
}

// The rule is narrow: a CamR point that is an LK measurement (not the gate's prediction) stays,
// as does a prediction whose registration lands inside the window it was refined in.
TEST(GatePredictionRemeasure, LeavesMeasuredPointsAndSmallDisagreementsAlone) {
  Case c(3);
  const Vec2 start = c.pr[0];
  const Outcome o = run(c, false);
  EXPECT_FALSE(o.remeasured);
  EXPECT_EQ(c.pr[0], start);
  for (const auto& e : o.events) EXPECT_NE(e.kind.rfind("gate_prediction", 0), 0u) << e.kind;

  SetupOptions wide;
  wide.gate_prediction_remeasure.min_disagreement_px = 20.0;  // beyond this case's 10 px
  Case w(3);
  EXPECT_FALSE(run(w, true, wide).remeasured);
  EXPECT_EQ(w.pr[0], start);
}

// A registration that lands on no corner: nothing is re-measured and an event says why.
TEST(GatePredictionRemeasure, KeepsThePointWhenThereIsNoCornerAtTheRegistration) {
  Case c(4);
  StereoCornerResult first;
  first.applied = {false};
  first.registered_right = {c.true_right + Vec2(0.0, -40.0)};  // flat skin above the band
  first.disagreement_px = {40.0};
  std::vector<SupervisionEvent> events;
  const Vec2 start = c.pr[0];
  EXPECT_FALSE(remeasureGatePredictions(c.left, c.right, c.rig, c.pl, c.pr, {true}, first, c.left_models,
                                        SetupOptions{}, &events)[0]);
  EXPECT_EQ(c.pr[0], start);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, "gate_prediction_kept");
}

// On by default; the panel-type JSON sets it (setup.gate_prediction_remeasure).
TEST(GatePredictionRemeasure, IsOnByDefaultAndSetFromThePanelTypeJson) {
  EXPECT_TRUE(SetupOptions{}.gate_prediction_remeasure.enabled);
  EXPECT_DOUBLE_EQ(SetupOptions{}.gate_prediction_remeasure.min_disagreement_px,
                   MfRefinementOptions{}.window_px / 2.0);
  auto c = panelTypeConfigFromJson(
      R"({"setup": {"gate_prediction_remeasure": {"enabled": false, "min_disagreement_px": 6.0}}})", "test.json");
  ASSERT_TRUE(c.ok()) << c.message();
  EXPECT_FALSE(c->setup.gate_prediction_remeasure.enabled);
  EXPECT_DOUBLE_EQ(c->setup.gate_prediction_remeasure.min_disagreement_px, 6.0);
}

}  // namespace
}  // namespace pm
