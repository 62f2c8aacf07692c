// The coarse gate's stereo prediction at set-up (stereo_gate_prediction.h) against the thesis'
// translation (5.4.3.1, Fig. 5.11) on a synthetic tilted panel seen by the default verged rig:
// exact projections, so every "corrected" event below is known to be right or wrong.

#include <gtest/gtest.h>

#include <cmath>

#include "engine/station/default_rigs.h"
#include "engine/tracking/coarse_gate.h"
#include "engine/tracking/panel_type_config.h"
#include "engine/tracking/stereo_gate_prediction.h"

namespace pm {
namespace {

struct Panel {
  StereoRig rig = defaultSspmeRig();
  std::vector<Vec2> left, right;  // exact projections (image pixels, with distortion)
};

// Ten MFs in the door's layout (0.6 x 0.3 m, two rectangles and a bottom pair) on a plane at
// 3.1 m turned by `yaw_deg` about Y and 5 deg about X: an 8 deg yaw spreads the depth over
// +-4 cm, i.e. ~+-2 px of disparity, on top of the vergence's spread at one depth (the door at
// set-up spreads over 5 cm).
Panel tiltedPanel(double yaw_deg) {
  Panel p;
  const double ty = std::tan(yaw_deg * M_PI / 180), tx = std::tan(5 * M_PI / 180);
  const std::vector<Vec2> xy{{-0.30, -0.15}, {0.24, -0.15}, {0.24, 0.06}, {-0.30, 0.06}, {-0.24, -0.10},
                             {0.18, -0.10},  {0.18, 0.01},  {-0.24, 0.01}, {-0.10, 0.12}, {0.08, 0.12}};
  const RigidTransform r2l = p.rig.right_to_left;
  for (const auto& q : xy) {
    const Vec3 X(q.x(), q.y(), 3.1 + ty * q.x() + tx * q.y());  // CamR frame
    p.right.push_back(p.rig.right.project(X));
    p.left.push_back(p.rig.left.project(r2l.apply(X)));
  }
  return p;
}

GatePredictor stereoPredictor(const Panel& p, const std::vector<Vec2>& matches) {
  return [&p, &matches](const std::vector<int>& anchors, std::string* model) {
    const std::vector<int> w(anchors.begin(), anchors.begin() + 2), a(anchors.begin() + 2, anchors.end());
    const StereoGatePrediction s = predictStereoFromAnchors(p.rig, p.left, matches, w, a, {});
    *model = describe(s);
    return s.ok ? s.right : std::vector<Vec2>{};
  };
}

std::vector<int> correctedMfs(const std::vector<SupervisionEvent>& ev) {
  std::vector<int> k;
  for (const auto& e : ev)
    if (e.kind == "corrected") k.push_back(e.mf);
  return k;
}

TEST(StereoGatePrediction, PlaneThroughExactAnchorsPredictsEveryMfExactly) {
  const Panel p = tiltedPanel(8);
  const StereoGatePrediction s = predictStereoFromAnchors(p.rig, p.left, p.right, {0, 2}, {5, 8}, {});
  ASSERT_TRUE(s.ok);
  EXPECT_TRUE(s.plane);
  EXPECT_EQ(s.anchors_used, 4);
  // A plane's inverse depth is exactly affine in CamL's normalized coordinates: only the
  // triangulation's and the distortion inversion's round-off remains.
  for (size_t k = 0; k < p.right.size(); ++k) EXPECT_LT((s.right[k] - p.right[k]).norm(), 1e-3) << "MF " << k;
}

TEST(StereoGatePrediction, TwoAnchorsUseTheirMeanDepthOnTheEpipolarLine) {
  const Panel p = tiltedPanel(0);
  const StereoGatePrediction s = predictStereoFromAnchors(p.rig, p.left, p.right, {0, 1}, {}, {});
  ASSERT_TRUE(s.ok);
  EXPECT_FALSE(s.plane);
  // The panel is turned 5 deg about X only: depth varies by tan 5 * 0.27 m = 2.4 cm top to bottom
  // (~1.2 px of disparity), so one depth still predicts within the acceptance radius everywhere
  // while the vergence alone spreads the translation's prediction further (checked below).
  for (size_t k = 0; k < p.right.size(); ++k) EXPECT_LT((s.right[k] - p.right[k]).norm(), 2.0) << "MF " << k;
}

TEST(StereoGatePrediction, TranslationFalselyCorrectsATiltedPanelTheEpipolarPlaneDoesNot) {
  const Panel p = tiltedPanel(8);
  const std::vector<bool> valid(p.left.size(), true);
  // Every match is exact: the thesis' translation still "corrects" some of them, because the
  // disparity differs from the winning pair's by more than the 3.5 px radius.
  std::vector<SupervisionEvent> ev_t;
  const GateResult t = coarseGate(p.left, p.left, p.right, valid, CoarseGateOptions{}, View::Right, &ev_t);
  ASSERT_TRUE(t.winner_found);
  EXPECT_FALSE(correctedMfs(ev_t).empty()) << "the translation should fail on this panel (test set-up)";
  double worst_t = 0;
  for (size_t k = 0; k < p.right.size(); ++k) worst_t = std::max(worst_t, (t.points[k] - p.right[k]).norm());
  EXPECT_GT(worst_t, 3.5);

  std::vector<SupervisionEvent> ev;
  const GateResult g = coarseGate(p.left, p.left, p.right, valid, CoarseGateOptions{}, View::Right, &ev,
                                  stereoPredictor(p, p.right));
  ASSERT_TRUE(g.winner_found);
  EXPECT_TRUE(correctedMfs(ev).empty());
  for (size_t k = 0; k < p.right.size(); ++k) {
    EXPECT_TRUE(g.accepted[k]) << "MF " << k;
    EXPECT_EQ(g.points[k], p.right[k]) << "MF " << k;
  }
}

TEST(StereoGatePrediction, AWrongMatchIsStillCorrectedOntoItsTruePosition) {
  const Panel p = tiltedPanel(8);
  std::vector<Vec2> matches = p.right;
  std::vector<bool> valid(p.left.size(), true);
  matches[1] += Vec2(10, 0.5);  // LK locked onto a neighbouring corner, like seed 22's MF 1
  valid[6] = false;             // and one rejected by the residual gate: replenished
  std::vector<SupervisionEvent> ev;
  const GateResult g =
      coarseGate(p.left, p.left, matches, valid, CoarseGateOptions{}, View::Right, &ev, stereoPredictor(p, matches));
  ASSERT_TRUE(g.winner_found);
  EXPECT_EQ(correctedMfs(ev), std::vector<int>{1});
  EXPECT_FALSE(g.accepted[1]);
  EXPECT_FALSE(g.accepted[6]);
  // The plane through the 8 exact matches predicts the corrected and the replenished MF almost
  // exactly, well inside the 9x9 window the Shi-Tomasi refinement then searches (4.2.1).
  EXPECT_LT((g.points[1] - p.right[1]).norm(), 0.05);
  EXPECT_LT((g.points[6] - p.right[6]).norm(), 0.05);
  for (int k : {0, 2, 3, 4, 5, 7, 8, 9}) EXPECT_TRUE(g.accepted[k]) << "MF " << k;
}

TEST(StereoGatePrediction, NoAnchorInFrontOfTheCamerasKeepsTheTranslation) {
  const Panel p = tiltedPanel(0);
  std::vector<Vec2> behind = p.right;
  // A CamR point 300 px right of the CamL MF: the two rays meet behind the rig.
  behind[0] = p.left[0] + Vec2(300, 0);
  const StereoGatePrediction s = predictStereoFromAnchors(p.rig, p.left, behind, {0}, {}, {});
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.anchors_used, 0);
}

TEST(StereoGatePrediction, IsOnByDefaultAndSetFromThePanelTypeJson) {
  EXPECT_TRUE(SetupOptions{}.stereo_gate_prediction.epipolar_plane);
  auto c = panelTypeConfigFromJson(
      R"({"setup": {"stereo_gate_prediction": {"epipolar_plane": false, "anchor_epipolar_px": 0.5}}})", "test.json");
  ASSERT_TRUE(c.ok()) << c.message();
  EXPECT_FALSE(c->setup.stereo_gate_prediction.epipolar_plane);
  EXPECT_DOUBLE_EQ(c->setup.stereo_gate_prediction.anchor_epipolar_px, 0.5);
  EXPECT_DOUBLE_EQ(c->setup.stereo_gate_prediction.min_plane_spread_ratio, 0.25);
  EXPECT_FALSE(panelTypeConfigFromJson(R"({"setup": {"stereo_gate_prediction": {"epipolar_plane": 1}}})", "t.json").ok());
}

}  // namespace
}  // namespace pm
