// Scenario parameters, presets and the station geometry (no rendering: fast).

#include <gtest/gtest.h>

#include "engine/sim/panel_model.h"
#include "engine/sim/scenario.h"
#include "engine/sim/station_layout.h"
#include "engine/station/default_rigs.h"

namespace pm::sim {
namespace {

TEST(Scenario, PresetsExistAndUnknownKeysAndValuesAreNamed) {
  for (const char* n : {"door-clean", "door-robot", "door-people", "door-light", "door-curved", "door-rotated",
                        "fender-people", "door-all"})
    EXPECT_TRUE(scenarioPreset(n).ok()) << n;
  auto bad = scenarioPreset("door-dirty");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("door-dirty"), std::string::npos);
  ScenarioParameters p;
  auto unknown = applySetting(p, "conveyor.sped", "1");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.message().find("conveyor.sped"), std::string::npos) << unknown.message();
  auto range = applySetting(p, "conveyor.speed_cm_s", "5");
  ASSERT_FALSE(range.ok());
  EXPECT_NE(range.message().find("between 0.5 and 2.2"), std::string::npos) << range.message();
  EXPECT_FALSE(applySetting(p, "occluders.people", "1.5").ok());
  EXPECT_FALSE(applySetting(p, "panel.type", "hood").ok());
  EXPECT_FALSE(applySetting(p, "fps", "abc").ok());
  ASSERT_TRUE(applySetting(p, "panel.type", "fender").ok());
  ASSERT_TRUE(applySetting(p, "fps", "30").ok());
  EXPECT_EQ(p.panel_type, "fender");
  EXPECT_EQ(parameterMap(p).at("fps"), "30");
  EXPECT_EQ(parameterMap(p).size(), settingKeys().size());
}

TEST(Conveyor, TravelsFiftyFourCentimetresWithRamps) {
  for (double v : {0.005, 0.015, 0.022}) {
    ConveyorProfile c{v, 4.0};
    EXPECT_NEAR(c.travelAt(c.duration()), kTravel, 1e-12);
    EXPECT_EQ(c.travelAt(0), 0.0);
    double prev = 0, vmax = 0;
    for (double t = 0.1; t <= c.duration(); t += 0.1) {
      const double s = c.travelAt(t);
      EXPECT_GE(s, prev);
      vmax = std::max(vmax, (s - prev) / 0.1);
      prev = s;
    }
    EXPECT_NEAR(vmax, v, v * 0.02);                    // reaches but never exceeds the set speed
    EXPECT_LT(c.travelAt(1.0), 0.5 * v * 1.0 + 1e-12);  // ramp-up: slower than full speed at first
    EXPECT_NEAR(c.travelAt(c.timeAt(kInitTravel)), kInitTravel, 1e-9);
  }
}

TEST(Conveyor, InitPoseIsMidTravelAndArrivalOffsetsAreRelativeToIt) {
  ScenarioParameters p;
  const RigidTransform a = panelPoseAt(p, kInitTravel), b = initPanelPose();
  EXPECT_LT((a.R - b.R).norm(), 1e-12);
  EXPECT_LT((a.t - b.t).norm(), 1e-12);
  p.yaw_deg = 20;
  p.offset_z_cm = -30;
  const RigidTransform c = panelPoseAt(p, kInitTravel);
  const RigidTransform rel = c * b.inverse();
  EXPECT_NEAR(rotationAngle(rel.R) * 180 / M_PI, 20.0, 1e-9);
  EXPECT_NEAR((c.t - b.t).z(), -0.30, 1e-12);
  // The panel moves along CamR's +X, so it starts on CamL's side (-X).
  ScenarioParameters straight;
  EXPECT_NEAR(panelPoseAt(straight, 0).t.x() - b.t.x(), -kInitTravel, 1e-12);
  EXPECT_NEAR(panelPoseAt(straight, kTravel).t.x() - b.t.x(), kTravel - kInitTravel, 1e-12);
}

// The re-initialization must cope with arrivals at yaw in [-30, 30] deg and dz in [-45, 45] cm:
// at those extremes, over the whole travel, every MF stays inside both images.
TEST(Conveyor, ExtremeArrivalsKeepEveryMfInBothViews) {
  const StereoRig rig = defaultSspmeRig();
  for (const char* type : {"door", "fender"}) {
    const PanelModel m = makePanel(type);
    ASSERT_GE(m.mf.cols(), 8);
    ASSERT_LE(m.mf.cols(), 12);
    for (double yaw : {-30.0, 0.0, 30.0})
      for (double dz : {-45.0, 0.0, 45.0})
        for (double s : {0.0, kInitTravel, kTravel}) {
          ScenarioParameters p;
          p.yaw_deg = yaw;
          p.offset_z_cm = dz;
          const Points3 X = panelPoseAt(p, s).applyAll(m.mf);
          for (int i = 0; i < X.cols(); ++i) {
            EXPECT_TRUE(rig.right.contains(rig.right.project(X.col(i)), 3.0))
                << type << " yaw " << yaw << " dz " << dz << " s " << s << " MF " << i;
            EXPECT_TRUE(rig.left.contains(rig.left.project(rig.right_to_left.apply(X.col(i))), 3.0))
                << type << " yaw " << yaw << " dz " << dz << " s " << s << " MF " << i;
          }
        }
  }
}

TEST(PanelModel, DoorMfsAreMeshVertices) {
  for (const char* type : {"door", "fender"}) {
    const PanelModel m = makePanel(type);
    EXPECT_EQ(m.dings.size(), 3u);
    for (const auto& d : m.dings) {
      EXPECT_GE(d.width, 0.01);
      EXPECT_LE(d.width, 0.03);
    }
    for (int i = 0; i < m.mf.cols(); ++i) {
      double best = 1e9;
      for (const auto& v : m.mesh->vertices) best = std::min(best, (v.cast<double>() - m.mf.col(i)).norm());
      // Door MFs are corners of steps, hence vertices of the mesh (< 0.05 mm: grid lines closer
      // than that are merged). Fender MFs are corners of the analytic cut-out and hole centres.
      if (std::string(type) == "door") {
        EXPECT_LT(best, 5e-5) << type << " " << i;
      }
    }
  }
}

}  // namespace
}  // namespace pm::sim
