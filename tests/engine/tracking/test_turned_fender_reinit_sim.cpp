// Re-initialization of the fender arriving turned like door-rotated (25 deg from its set-up pose,
// 20 cm closer), seed 12, at frame 10 (where detection fires; the same 11-frame render as
// test_turned_fender_sim). Every fender MF is a silhouette corner or a round hole, refined at
// set-up by those models (InitializationData::mf_kind); re-initialization refines each the same
// way (ReinitializationOptions::refine_by_setup_kind, thesis 4.2.2). With Shi-Tomasi for every
// MF the hole MFs moved from their registered centres to corners of their rims (2.2-3.9 px),
// the unrefined silhouette matches (3.4 and 5.3 px off) stayed, and the motion re-fitted to
// those put the two unmatched silhouette MFs 2.3-3.5 px off: 2.2 px RMS, tracked max 3.45 px.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/dataset/dataset.h"
#include "engine/dataset/truth.h"
#include "engine/tracking/initialization_folder.h"
#include "engine/tracking/mf_kind_refinement.h"
#include "engine/tracking/reinitialization_controller.h"
#include "tests/engine/tracking/sim_test_support.h"

namespace pm {
namespace {

namespace fs = std::filesystem;

constexpr int kFrame = 10;  // the detection frame of this render (test_turned_fender_sim)

struct ReinitErrors {
  double rms_px = 0.0;       // over both views' MFs
  double max_px = 0.0;
  double hole_max_px = 0.0;  // over the set-up's hole MFs
};

ReinitErrors errors(const ReinitializationResult& r, const TruthFrame& t, const InitializationData& init) {
  ReinitErrors e;
  double sum = 0.0;
  for (int i = 0; i < init.mfCount(); ++i)
    for (const double d : {(r.mf_left[i] - t.pose.mf_left[i]).norm(), (r.mf_right[i] - t.pose.mf_right[i]).norm()}) {
      sum += d * d;
      e.max_px = std::max(e.max_px, d);
      if (init.kind(i) == MfKind::Hole) e.hole_max_px = std::max(e.hole_max_px, d);
    }
  e.rms_px = std::sqrt(sum / (2.0 * init.mfCount()));
  return e;
}

struct TurnedFender {
  std::string dir;
  Expected<Dataset> ds = makeError("not opened");
  Expected<Truth> truth = makeError("not opened");
  Expected<InitializationData> init = makeError("not set up");
};

const TurnedFender& turnedFender() {
  static const TurnedFender f = [] {
    TurnedFender t;
    t.dir = test::renderSim("pm_turned_fender", "fender_rotated_s12", "door-rotated", "--seed 12 --set panel.type=fender", 11);
    if (t.dir.empty()) return t;
    t.ds = openDataset(t.dir);
    t.truth = openTruth(t.dir);
    if (t.ds) t.init = test::setupFromDataset(*t.ds);
    return t;
  }();
  return f;
}

Expected<ReinitializationResult> reinitAt(const TurnedFender& f, const InitializationData& init,
                                          const ReinitializationOptions& o) {
  auto l = f.ds->loadFrame(kFrame, View::Left), r = f.ds->loadFrame(kFrame, View::Right);
  if (!l || !r) return makeError("frame " + std::to_string(kFrame) + " missing");
  return reinitialize(init, f.ds->sspme, *l, *r, o);
}

// The set-up's edge normals moved by an image homography stay normals of the moved edges.
TEST(MovedSetupEdges, NormalsFollowTheHomography) {
  const SilhouetteEdges e{{0.3, 2.0}, 0.9};
  const Vec2 x(100.0, 50.0);
  // A rotation by 0.2 rad about x (plus a translation): both normals turn by 0.2 rad.
  Mat3 R = Mat3::Identity();
  R << std::cos(0.2), -std::sin(0.2), 7.0, std::sin(0.2), std::cos(0.2), -3.0, 0.0, 0.0, 1.0;
  const SilhouetteCornerResult r = movedSetupEdges(e, R, x);
  ASSERT_EQ(r.status, SilhouetteCornerStatus::Refined);
  EXPECT_NEAR(r.normal_rad[0], 0.5, 1e-12);
  EXPECT_NEAR(r.normal_rad[1], 2.2, 1e-12);
  EXPECT_EQ(r.blur_px, 0.9);
  // A foreshortening in x and a keystone: each moved normal is orthogonal to its moved edge
  // (the edge direction mapped by the homography's Jacobian, taken here by finite differences).
  Mat3 H;
  H << 0.87, 0.05, 12.0, -0.02, 1.01, 4.0, 2e-4, -1e-4, 1.0;
  const SilhouetteCornerResult k = movedSetupEdges(e, H, x);
  ASSERT_EQ(k.status, SilhouetteCornerStatus::Refined);
  auto apply = [&](const Vec2& p) { return Vec2((H * p.homogeneous()).hnormalized()); };
  for (int i = 0; i < 2; ++i) {
    const Vec2 edge(-std::sin(e.normal_rad[i]), std::cos(e.normal_rad[i]));
    const Vec2 moved = (apply(x + 1e-4 * edge) - apply(x - 1e-4 * edge)).normalized();
    const Vec2 n(std::cos(k.normal_rad[i]), std::sin(k.normal_rad[i]));
    EXPECT_NEAR(n.dot(moved), 0.0, 1e-6) << "edge " << i;
    // Same side: the inward normal keeps pointing into the panel.
    EXPECT_GT(n.dot(Vec2(std::cos(e.normal_rad[i]), std::sin(e.normal_rad[i]))), 0.0) << "edge " << i;
  }
  // Not fitted at set-up: no seed.
  EXPECT_EQ(movedSetupEdges(SilhouetteEdges{}, H, x).status, SilhouetteCornerStatus::Disabled);
}

TEST(TurnedFenderReinitialization, SetUpRecordsEachMfsKind) {
  const TurnedFender& f = turnedFender();
  ASSERT_FALSE(f.dir.empty());
  ASSERT_TRUE(f.ds.ok() && f.truth.ok()) << f.dir;
  ASSERT_TRUE(f.init.ok()) << f.init.message();
  // The simulated fender (like the thesis', 4.2.1): MFs 0-6 on its contour, 7-9 round holes.
  ASSERT_EQ(f.init->mf_kind.size(), 10u);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(f.init->kind(i), MfKind::Silhouette) << "MF " << i;
  for (int i = 7; i < 10; ++i) EXPECT_EQ(f.init->kind(i), MfKind::Hole) << "MF " << i;
}

TEST(TurnedFenderReinitialization, MfsAreRefinedAsAtSetUp) {
  const TurnedFender& f = turnedFender();
  ASSERT_FALSE(f.dir.empty());
  ASSERT_TRUE(f.ds.ok() && f.truth.ok() && f.init.ok());
  const TruthFrame& t = f.truth->frames[size_t(kFrame)];
  auto by_kind = reinitAt(f, *f.init, ReinitializationOptions{});
  ASSERT_TRUE(by_kind.ok()) << by_kind.message();
  ReinitializationOptions corners;
  corners.refine_by_setup_kind = false;
  auto as_corners = reinitAt(f, *f.init, corners);
  ASSERT_TRUE(as_corners.ok()) << as_corners.message();
  const ReinitErrors k = errors(*by_kind, t, *f.init), c = errors(*as_corners, t, *f.init);
  std::printf("[ measure ] turned fender re-initialized at frame %d: RMS %.2f px, max %.2f, holes max %.2f "
              "(every MF as a corner: %.2f, %.2f, %.2f)\n",
              kFrame, k.rms_px, k.max_px, k.hole_max_px, c.rms_px, c.max_px, c.hole_max_px);
  // Issue 5's re-initialization bar (0.6 px RMS, stated for door arrivals over the thesis' range).
  EXPECT_LE(k.rms_px, 0.6);
  // Issue 5's bar for visible MFs of the disturbed scenarios (the tracker starts here).
  EXPECT_LE(k.max_px, 2.5);
  // A hole's rim is its radius (~2.8 px here) from its centre; the centre fit is within a pixel.
  EXPECT_LE(k.hole_max_px, 1.0);
  // Which MFs were measured: a silhouette vertex fitted from the motion's projection is one.
  int model_matched = 0;
  for (const auto& e : by_kind->events) model_matched += e.kind == "model_matched";
  EXPECT_GT(model_matched, 0);
}

// The kinds and silhouette edges are stored in the initialization folder; a folder without them
// (written before) reads as corners, re-initialized as before; an unknown kind or a list of the
// wrong length is refused with the file named.
TEST(TurnedFenderReinitialization, KindsRoundTripThroughTheInitializationFolder) {
  const TurnedFender& f = turnedFender();
  ASSERT_FALSE(f.dir.empty());
  ASSERT_TRUE(f.ds.ok() && f.truth.ok() && f.init.ok());
  const fs::path dir = fs::temp_directory_path() / ("pm_kinds_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const fs::path target = dir / "fender";
  ASSERT_TRUE(writeInitializationFolder(target.string(), *f.init, PanelTypeConfig{}).ok());
  auto back = readInitializationFolder(target.string());
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_EQ(back->data.mf_kind, f.init->mf_kind);
  // The set-up's silhouette edges (re-initialization's seeds) come back as written.
  for (int v = 0; v < 2; ++v) {
    const auto& a = v == 0 ? f.init->silhouette_edges_left : f.init->silhouette_edges_right;
    const auto& b = v == 0 ? back->data.silhouette_edges_left : back->data.silhouette_edges_right;
    ASSERT_EQ(a.size(), 10u);
    ASSERT_EQ(b.size(), a.size());
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].normal_rad[0], b[i].normal_rad[0]);
      EXPECT_EQ(a[i].normal_rad[1], b[i].normal_rad[1]);
      EXPECT_EQ(a[i].blur_px, b[i].blur_px);
      if (f.init->kind(int(i)) == MfKind::Hole) {
        EXPECT_EQ(a[i].blur_px, 0.0) << "a hole has no silhouette edges";
      }
    }
  }

  const fs::path json = target / "initialization.json";
  nlohmann::json j;
  std::ifstream(json) >> j;
  j.erase("mf_kinds");
  j.erase("silhouette_edges_left");
  j.erase("silhouette_edges_right");
  std::ofstream(json) << j.dump(2);
  auto old = readInitializationFolder(target.string());
  ASSERT_TRUE(old.ok()) << old.message();
  EXPECT_TRUE(old->data.mf_kind.empty());
  EXPECT_EQ(old->data.kind(7), MfKind::Corner);
  EXPECT_TRUE(old->data.silhouette_edges_left.empty());
  // Such a folder is re-initialized as before the kinds: every MF as a corner.
  const TruthFrame& t = f.truth->frames[size_t(kFrame)];
  auto as_old = reinitAt(f, old->data, ReinitializationOptions{});
  ReinitializationOptions corners;
  corners.refine_by_setup_kind = false;
  auto as_corners = reinitAt(f, *f.init, corners);
  ASSERT_TRUE(as_old.ok() && as_corners.ok());
  EXPECT_DOUBLE_EQ(errors(*as_old, t, old->data).rms_px, errors(*as_corners, t, *f.init).rms_px);

  j["mf_kinds"] = std::vector<std::string>(10, "corner");
  j["mf_kinds"][3] = "dent";
  std::ofstream(json) << j.dump(2);
  auto bad = readInitializationFolder(target.string());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("initialization.json"), std::string::npos) << bad.message();
  EXPECT_NE(bad.message().find("'dent'"), std::string::npos) << bad.message();
  j["mf_kinds"] = std::vector<std::string>(9, "corner");
  std::ofstream(json) << j.dump(2);
  auto short_list = readInitializationFolder(target.string());
  ASSERT_FALSE(short_list.ok());
  EXPECT_NE(short_list.message().find("mf_kinds 9"), std::string::npos) << short_list.message();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pm
