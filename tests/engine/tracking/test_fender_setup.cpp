// Set-up of MFs that are not interior corners (our additions to thesis 4.2.1): round holes
// (hole_centre_refinement.h) and corners of the panel's silhouette against the background
// (silhouette_corner_refinement.h).
//  - Synthetic: a blurred noisy disk is centred to a fraction of its fit's standard deviation;
//    a corner, an edge and flat noise are not taken for holes; a silhouette wedge on a structured
//    background is found, a panel corner with the background nowhere in the patch is refused.
//  - The simulator's fender (rendered here, one frame): set-up MF error against truth/init.json
//    in both views. Without the refinements the hole MFs keep 0.8-3.4 px of click or rim error and
//    the rear upper corner snaps to a background bar 3 px away (fender-people seed 1).
//  - The simulator's door: none of its MFs is a hole or on the silhouette, so its set-up must be
//    exactly what it is without the refinements.

#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "engine/dataset/dataset.h"
#include "engine/dataset/truth.h"
#include "engine/tracking/hole_centre_refinement.h"
#include "engine/tracking/mf_refinement.h"
#include "engine/tracking/panel_type_config.h"
#include "engine/tracking/setup_controller.h"
#include "engine/tracking/silhouette_corner_refinement.h"
#include "engine/tracking/silhouette_edge_run.h"
#include "engine/tracking/silhouette_rematch.h"
#include "engine/tracking/noise_estimate.h"
#include "sim_test_support.h"

namespace pm {
namespace {

constexpr int kSize = 64;

// 8x8 supersampled shape, blurred like the simulator's optics (0.7 px), sigma-noise, 8 bit.
cv::Mat render(double (*shade)(double, double, const Vec2&), const Vec2& c, double noise, std::mt19937& rng) {
  constexpr int kSub = 8;
  cv::Mat img(kSize, kSize, CV_32F);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      double s = 0;
      for (int j = 0; j < kSub; ++j)
        for (int i = 0; i < kSub; ++i) s += shade(x - 0.5 + (i + 0.5) / kSub, y - 0.5 + (j + 0.5) / kSub, c);
      img.at<float>(y, x) = static_cast<float>(s / (kSub * kSub));
    }
  cv::GaussianBlur(img, img, cv::Size(0, 0), 0.7);
  std::normal_distribution<float> n(0.0f, static_cast<float>(noise));
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) img.at<float>(y, x) += n(rng);
  cv::Mat g;
  img.convertTo(g, CV_8U);
  return g;
}

// A 2.7 px hole (the fender's 7 mm holes at 3.1 m), 30 grey levels darker than the skin.
double hole(double x, double y, const Vec2& c) { return (Vec2(x, y) - c).norm() < 2.7 ? 120.0 : 150.0; }
double quadrant(double x, double y, const Vec2& c) { return (x > c.x() && y > c.y()) ? 120.0 : 150.0; }
double edge(double x, double, const Vec2& c) { return x > c.x() ? 120.0 : 150.0; }
double flat(double, double, const Vec2&) { return 140.0; }
// Background: vertical bars (the station wall), one of them through the corner.
double wall(double x, double, const Vec2&) { return (std::fmod(x + 64.0, 14.0) < 4.0) ? 40.0 : 110.0; }
// The panel (a 100 deg wedge opening to the lower right) over that wall.
bool inWedge(double x, double y, const Vec2& c) {
  const double dx = x - c.x(), dy = y - c.y();
  const double a = 100.0 * M_PI / 180.0;
  return dy > 0 && (std::cos(a) * dy - std::sin(a) * dx) < 0;  // below the top edge, right of the tilted one
}
double panelOverWall(double x, double y, const Vec2& c) { return inWedge(x, y, c) ? 150.0 + 0.3 * (x - c.x()) : wall(x, y, c); }

TEST(HoleCentre, CentresABlurredNoisyDiskAndRefusesOtherShapes) {
  std::mt19937 rng(11);
  const HoleCentreOptions o;
  double worst = 0;
  for (double a = 0; a < 1; a += 0.25)
    for (double b = 0; b < 1; b += 0.25) {
      const Vec2 c(32 + a, 31 + b);
      const cv::Mat g = render(hole, c, 2.0, rng);
      // Start 3 px off, as a click: inside the 9x9 window.
      const HoleCentreResult r = refineHoleCentre(g, c + Vec2(3.0, -2.5), 4.5, estimateNoiseSigma(g), o);
      ASSERT_EQ(r.status, HoleCentreStatus::Refined) << holeCentreStatusName(r.status);
      worst = std::max(worst, (r.centre - c).norm());
      EXPECT_NEAR(r.radius_px, 2.7, 0.3);
      EXPECT_LT(r.contrast_grey, 0.0);  // dark
    }
  // A 2.7 px, 15-sigma disk: the fit's centre std is ~0.05 px; 0.15 px = 3 std (16 trials), and
  // the max_centre_std_px the refinement promises.
  EXPECT_LT(worst, 0.15);
  std::printf("[ measure ] hole centre worst error %.3f px over 16 phases (sigma 2 noise)\n", worst);

  for (auto shape : {quadrant, edge, flat}) {
    const cv::Mat g = render(shape, Vec2(32.3, 31.6), 2.0, rng);
    const HoleCentreResult r = refineHoleCentre(g, Vec2(32, 32), 4.5, estimateNoiseSigma(g), o);
    EXPECT_NE(r.status, HoleCentreStatus::Refined) << "radius " << r.radius_px << " residual " << r.residual_sigma;
    EXPECT_EQ(r.centre, Vec2(32, 32));
  }
  const cv::Mat g = render(hole, Vec2(32, 32), 2.0, rng);
  HoleCentreOptions off = o;
  off.enabled = false;
  EXPECT_EQ(refineHoleCentre(g, Vec2(32, 32), 4.5, 2.0, off).status, HoleCentreStatus::Disabled);
  EXPECT_EQ(refineHoleCentre(g, Vec2(1, 1), 4.5, 2.0, o).status, HoleCentreStatus::OutsideImage);
  EXPECT_EQ(refineHoleCentre(g, Vec2(std::nan(""), 32), 4.5, 2.0, o).status, HoleCentreStatus::OutsideImage);
  // The noise estimate: sigma 2 noise on flat grey, and edges do not inflate it (median).
  EXPECT_NEAR(estimateNoiseSigma(render(flat, Vec2(), 2.0, rng)), 2.0, 0.3);
  EXPECT_NEAR(estimateNoiseSigma(render(quadrant, Vec2(32, 32), 2.0, rng)), 2.0, 0.3);
}

TEST(SilhouetteCorner, FindsThePanelCornerOverAStructuredBackground) {
  std::mt19937 rng(5);
  const SilhouetteCornerOptions o;
  double worst = 0;
  for (double a = 0; a < 1; a += 0.5)
    for (double b = 0; b < 1; b += 0.5) {
      const Vec2 c(31 + a, 30 + b);
      const cv::Mat bg = render(wall, c, 2.0, rng);
      const cv::Mat img = render(panelOverWall, c, 2.0, rng);
      const SilhouetteCornerResult r = refineSilhouetteCorner(img, bg, c + Vec2(-2.5, 3.0), 4.5, 2.0, o);
      ASSERT_EQ(r.status, SilhouetteCornerStatus::Refined) << silhouetteCornerStatusName(r.status);
      EXPECT_NEAR(r.angle_deg, 100.0, 3.0);
      worst = std::max(worst, (r.vertex - c).norm());
    }
  // Strong corner (40+ grey levels): the fit's vertex std is ~0.05 px, but its blur model (product
  // of two edge profiles) is exact only at 90 deg; at 100 deg it errs by up to ~0.2 px (measured
  // 0.19). Bound: the 0.25 px precision the refinement promises (max_vertex_std_px) + 0.05 px.
  EXPECT_LT(worst, 0.3);
  std::printf("[ measure ] silhouette vertex worst error %.3f px over 4 phases (sigma 2 noise)\n", worst);

  // A panel corner with panel all around (the background is a flat grey that never shows): the
  // patch is not background + wedge.
  const cv::Mat other = render(flat, Vec2(), 2.0, rng);
  const cv::Mat corner = render(quadrant, Vec2(32.2, 31.7), 2.0, rng);
  const SilhouetteCornerResult r = refineSilhouetteCorner(corner, other, Vec2(32, 32), 4.5, 2.0, o);
  EXPECT_NE(r.status, SilhouetteCornerStatus::Refined) << silhouetteCornerStatusName(r.status);
  EXPECT_EQ(r.vertex, Vec2(32, 32));
  SilhouetteCornerOptions off = o;
  off.enabled = false;
  EXPECT_EQ(refineSilhouetteCorner(corner, other, Vec2(32, 32), 4.5, 2.0, off).status, SilhouetteCornerStatus::Disabled);
  EXPECT_EQ(refineSilhouetteCorner(corner, other(cv::Rect(0, 0, 32, 32)), Vec2(16, 16), 4.5, 2.0, o).status,
            SilhouetteCornerStatus::OutsideImage);
}

// The fender's front bottom corner in CamL, synthetic: a 160x160 view of a panel corner (panel to
// the upper right of the vertex, edges tilted a few degrees, 88 deg between them) over a wall of
// nearly the same grey at the vertex; the panel brightens away from it (3 + 0.5 r grey levels
// above the wall at r px: 1.5 sigma_n at the vertex, 4 at 10 px, 14 at 50 px), as the fender's
// does in CamL (seed 1: 5 grey levels next to the vertex, 15 at 20 px, 25 at 44 px). `bend`:
// curvature of the left edge (1/px, the fender's outline bends ~1 px over 60 px); `arch`: the bottom
// edge is instead a circle of that radius (the wheel arch: 58 px at 3.1 m) through the vertex.
struct RunScene {
  Vec2 c{70.3, 95.6};
  Vec2 n1{std::cos(5.0 * M_PI / 180), std::sin(5.0 * M_PI / 180)};     // left edge, panel to the right
  Vec2 n2{std::sin(3.0 * M_PI / 180), -std::cos(3.0 * M_PI / 180)};    // bottom edge, panel above
  double bend = 0.0, arch = 0.0;
  bool inside(double x, double y) const {
    const Vec2 p = Vec2(x, y) - c;
    const Vec2 t1(-n1.y(), n1.x());
    const double along = t1.dot(p);
    if (n1.dot(p) - 0.5 * bend * along * along <= 0) return false;
    if (arch > 0) {
      // The arch's centre below-right of the vertex: the circle passes through it, tangent to -n2's
      // normal there, bulging into the panel side.
      const Vec2 centre = -n2 * arch;
      return (p - centre).norm() > arch;
    }
    return n2.dot(p) > 0;
  }
  static double wall(double x) { return 110.0 + 0.05 * x; }
  double panel(double x, double y) const { return wall(x) + 3.0 + 0.5 * (Vec2(x, y) - c).norm(); }
};

cv::Mat renderRun(const RunScene& s, bool with_panel, std::mt19937& rng) {
  constexpr int kN = 160, kSub = 4;
  cv::Mat img(kN, kN, CV_32F);
  for (int y = 0; y < kN; ++y)
    for (int x = 0; x < kN; ++x) {
      double sum = 0;
      for (int j = 0; j < kSub; ++j)
        for (int i = 0; i < kSub; ++i) {
          const double u = x - 0.5 + (i + 0.5) / kSub, v = y - 0.5 + (j + 0.5) / kSub;
          sum += with_panel && s.inside(u, v) ? s.panel(u, v) : RunScene::wall(u);
        }
      img.at<float>(y, x) = static_cast<float>(sum / (kSub * kSub));
    }
  cv::GaussianBlur(img, img, cv::Size(0, 0), 0.7);
  std::normal_distribution<float> n(0.0f, 2.0f);
  for (int y = 0; y < kN; ++y)
    for (int x = 0; x < kN; ++x) img.at<float>(y, x) += n(rng);
  cv::Mat g;
  img.convertTo(g, CV_8U);
  return g;
}

TEST(SilhouetteEdgeRun, PlacesAFaintCornerFromItsEdgesFartherAlong) {
  std::mt19937 rng(3);
  const SilhouetteCornerOptions co;
  const SilhouetteEdgeRunOptions ro;
  // Seed directions off by the prior's 3 deg (SilhouetteEdgeRunOptions::seed_direction_std_deg),
  // start 2.5 px off (a click).
  const double dev = ro.seed_direction_std_deg * M_PI / 180;
  const double seed[2] = {5.0 * M_PI / 180 + dev, std::atan2(-std::cos(3.0 * M_PI / 180), std::sin(3.0 * M_PI / 180)) - dev};
  for (double bend : {0.0, 1.0 / 1000.0}) {
    RunScene s;
    s.bend = bend;
    const cv::Mat bg = renderRun(s, false, rng), img = renderRun(s, true, rng);
    const Vec2 start = s.c + Vec2(2.0, -1.5);
    // The premise: the disk fit cannot place it (2-5 sigma_n on its 13.5 px disk).
    const SilhouetteCornerResult disk = refineSilhouetteCorner(img, bg, start, 4.5, 2.0, co, false);
    const bool disk_ok = disk.status == SilhouetteCornerStatus::Refined && (disk.vertex - s.c).norm() < 0.3;
    EXPECT_FALSE(disk_ok) << silhouetteCornerStatusName(disk.status) << " " << (disk.vertex - s.c).norm();
    const SilhouetteCornerResult r = refineSilhouetteEdgeRun(img, bg, start, 4.5, 2.0, co, ro, false, seed, 1.0);
    ASSERT_EQ(r.status, SilhouetteCornerStatus::Refined)
        << silhouetteCornerStatusName(r.status) << " runs " << r.run_px[0] << " / " << r.run_px[1] << " angle "
        << r.angle_deg << " vertex " << (r.vertex - s.c).transpose();
    const double err = (r.vertex - s.c).norm();
    std::printf("[ measure ] edge run bend %.4f: vertex error %.3f px, std %.3f px, runs %.0f / %.0f px\n", bend, err,
                r.vertex_std_px, r.run_px[0], r.run_px[1]);
    // Within 3 std of the fit's own covariance (+0.05 px of model error: the panel's radial shading
    // is not linear across the band), and within the click bar the fit promises
    // (max_vertex_std_click_px, 0.6 px; the start is 2.5 px off). The seeds' 3 deg pull the
    // directions through the prior while the edge next to the vertex is faint: angle within 3 deg.
    EXPECT_LT(err, std::min(co.max_vertex_std_click_px, 3.0 * r.vertex_std_px + 0.05));
    EXPECT_GE(std::min(r.run_px[0], r.run_px[1]), ro.min_segments * ro.segment_px);
    EXPECT_NEAR(r.angle_deg, 88.0, 3.0);
  }
  // The wheel arch: the circular edge does not continue a line (or a constant curvature) for
  // min_segments, so the corner is refused rather than placed on a chord.
  {
    RunScene s;
    s.arch = 58.0;
    const cv::Mat bg = renderRun(s, false, rng), img = renderRun(s, true, rng);
    const SilhouetteCornerResult r =
        refineSilhouetteEdgeRun(img, bg, s.c + Vec2(2.0, -1.5), 4.5, 2.0, co, ro, false, seed, 1.0);
    EXPECT_TRUE(r.status != SilhouetteCornerStatus::Refined || (r.vertex - s.c).norm() < 3.0 * r.vertex_std_px)
        << "error " << (r.vertex - s.c).norm() << " std " << r.vertex_std_px;
  }
  // A panel corner with panel all around (no background in the bands): refused.
  {
    std::mt19937 rng2(8);
    const cv::Mat flat_bg = render(flat, Vec2(), 2.0, rng2);
    const cv::Mat corner = render(quadrant, Vec2(32.2, 31.7), 2.0, rng2);
    const double q[2] = {0.0, -M_PI / 2};
    SilhouetteEdgeRunOptions short_run = ro;
    short_run.max_run_px = 24.0;
    EXPECT_NE(refineSilhouetteEdgeRun(corner, flat_bg, Vec2(32, 32), 4.5, 2.0, co, short_run, false, q, 1.0).status,
              SilhouetteCornerStatus::Refined);
  }
  SilhouetteEdgeRunOptions off = ro;
  off.enabled = false;
  EXPECT_EQ(refineSilhouetteEdgeRun(cv::Mat(), cv::Mat(), Vec2(0, 0), 4.5, 2.0, co, off, false, seed, 1.0).status,
            SilhouetteCornerStatus::Disabled);
  EXPECT_EQ(refineSilhouetteEdgeRun(cv::Mat(), cv::Mat(), Vec2(0, 0), 4.5, 2.0, co, ro, false, seed, 1.0).status,
            SilhouetteCornerStatus::OutsideImage);
}

TEST(FenderSetup, OptionsAreSetFromThePanelTypeJson) {
  auto c = panelTypeConfigFromJson(
      R"({"setup": {"refinement": {"hole_centre": {"enabled": false, "max_residual_sigma": 1.2}},
                    "silhouette": {"arm_px": 7, "min_contrast_sigma": 4},
                    "silhouette_run": {"max_run_px": 40, "seed_direction_std_deg": 2}}})");
  ASSERT_TRUE(c.ok()) << c.message();
  EXPECT_FALSE(c->setup.refinement.hole_centre.enabled);
  EXPECT_DOUBLE_EQ(c->setup.refinement.hole_centre.max_residual_sigma, 1.2);
  EXPECT_DOUBLE_EQ(c->setup.silhouette.arm_px, 7.0);
  EXPECT_DOUBLE_EQ(c->setup.silhouette.min_contrast_sigma, 4.0);
  EXPECT_DOUBLE_EQ(c->setup.silhouette_run.max_run_px, 40.0);
  EXPECT_DOUBLE_EQ(c->setup.silhouette_run.seed_direction_std_deg, 2.0);
  EXPECT_TRUE(c->setup.silhouette_run.enabled);
  EXPECT_FALSE(panelTypeConfigFromJson(R"({"setup": {"silhouette_run": {"run_px": 40}}})").ok());
  EXPECT_TRUE(c->setup.silhouette.enabled);
  EXPECT_TRUE(c->setup.refinement.hole_centre.enabled == false && SetupOptions{}.refinement.hole_centre.enabled);
  // Off at re-initialization by default (its cost; ReinitializationOptions::refinement).
  EXPECT_FALSE(c->reinitialization.refinement.hole_centre.enabled);
}

Expected<SetupReport> setupOf(const Dataset& ds, const SetupOptions& o) { return test::setupReportFromDataset(ds, o); }

SetupOptions withoutRefinements() {
  SetupOptions o;
  o.refinement.hole_centre.enabled = false;
  o.silhouette.enabled = false;
  return o;
}

TEST(FenderSetup, HoleAndSilhouetteMfsMatchTheTruthInBothViews) {
  const std::string dir = test::renderSim("fender_setup", "fender", "fender-people", "", 1);
  ASSERT_FALSE(dir.empty());
  auto ds = openDataset(dir);
  auto truth = openTruth(dir);
  ASSERT_TRUE(ds.ok() && truth.ok());
  auto on = setupOf(*ds, SetupOptions{});
  auto off = setupOf(*ds, withoutRefinements());
  ASSERT_TRUE(on.ok()) << on.message();
  ASSERT_TRUE(off.ok()) << off.message();
  const auto& names = truth->init.mf_left;
  ASSERT_EQ(on->data.mf_left.size(), names.size());
  // MFs 7-9 are the fender's holes (engine/sim/panel_model.cpp), 0-2 its upper outline corners
  // (30-45 grey levels against the wall). Tolerance: the fits' own acceptance (hole centre std
  // <= 0.15 px, vertex std <= 0.25 px) plus Sampson's shift of up to half the epipolar distance
  // of the other MFs' pair (< 0.2 px here).
  // MFs 3-5 (rear bottom, wheel-arch corners: 4-20 sigma_n) are refined from the click in at least
  // one view by the fits that promise a vertex std <= 0.6 px; bound 1 px (below every click error
  // of this render, 1.3-4.2 px; without the fits: L 3.95 px at MF 5, R 5.36 px at MF 3).
  // MF 6 (front bottom: 1.3-3 sigma_n in CamL next to the vertex): FrontBottomCornerIsPlacedFromItsEdgeRuns.
  for (int i : {7, 8, 9, 0, 1, 2, 3, 4, 5}) {
    const double tol = i >= 7 ? 0.3 : i <= 2 ? 0.5 : 1.0;
    const double el = (on->data.mf_left[i] - truth->init.mf_left[i]).norm();
    const double er = (on->data.mf_right[i] - truth->init.mf_right[i]).norm();
    const double bl = (off->data.mf_left[i] - truth->init.mf_left[i]).norm();
    const double br = (off->data.mf_right[i] - truth->init.mf_right[i]).norm();
    std::printf("[ measure ] fender MF %d set-up error L %.2f R %.2f px (without: L %.2f R %.2f)\n", i, el, er, bl, br);
    EXPECT_LT(el, tol) << "MF " << i;
    EXPECT_LT(er, tol) << "MF " << i;
  }
  int holes = 0;
  for (const auto& e : on->events) holes += e.kind == "hole_centre";
  EXPECT_EQ(holes, 3);
}

// MF 6, the front bottom corner: in CamL the panel's shading matches the wall next to the vertex
// (1.3-3 sigma_n over the disk fit's 13.5 px), so no disk fit is accepted and its click error
// stays (seed 1: 1.8 px along x, i.e. along the epipolar line, where no stereo constraint helps:
// 35 mm of Z). Its edges reach 20-35 grey levels 20-70 px farther along, and the edge-run fit
// (silhouette_edge_run.h) places it from them. Bounds: the run's acceptance bar for a click start
// (max_vertex_std_click_px, 0.6 px) per view; the x-disparity, which carries Z (19 mm per px at
// 3.1 m), within the same 0.6 px (measured seeds 1-5: 0.06-0.32 px, without the run 1.8-3 px
// in CamL on seeds 1-2).
TEST(FenderSetup, FrontBottomCornerIsPlacedFromItsEdgeRuns) {
  const std::string dir = test::renderSim("fender_setup", "fender", "fender-people", "", 1);
  ASSERT_FALSE(dir.empty());
  auto ds = openDataset(dir);
  auto truth = openTruth(dir);
  ASSERT_TRUE(ds.ok() && truth.ok());
  SetupOptions no_run;
  no_run.silhouette_run.enabled = false;
  auto on = setupOf(*ds, SetupOptions{});
  auto off = setupOf(*ds, no_run);
  ASSERT_TRUE(on.ok() && off.ok());
  constexpr int kMf = 6;
  auto errors = [&](const SetupReport& r) {
    const Vec2 el = r.data.mf_left[kMf] - truth->init.mf_left[kMf], er = r.data.mf_right[kMf] - truth->init.mf_right[kMf];
    return std::array<double, 3>{el.norm(), er.norm(), std::abs(el.x() - er.x())};
  };
  const auto e_on = errors(*on), e_off = errors(*off);
  std::printf("[ measure ] fender MF 6 set-up error L %.2f R %.2f px, x-disparity %.2f px (without the edge run: %.2f %.2f %.2f)\n",
              e_on[0], e_on[1], e_on[2], e_off[0], e_off[1], e_off[2]);
  const double bar = SetupOptions{}.silhouette.max_vertex_std_click_px;
  EXPECT_LT(e_on[0], bar);
  EXPECT_LT(e_on[1], bar);
  EXPECT_LT(e_on[2], bar);
  bool placed = false;
  for (const auto& e : on->events) placed |= e.kind == "silhouette_edge_run" && e.mf == kMf && e.view == View::Left;
  EXPECT_TRUE(placed);
  // The other MFs keep what the disk fits gave them unless the run is more precise than a
  // click-bar disk fit: the upper outline corners (strong disk fits) are unchanged.
  for (int i : {0, 1, 2}) {
    EXPECT_EQ(on->data.mf_left[i], off->data.mf_left[i]) << "MF " << i;
  }
}

// The re-match of a silhouette MF in CamR (silhouette_rematch.h): MF 3 (rear bottom outline
// corner) refined in CamL, its CamR LK match rejected (fender-people seed 1: residual ~960 against
// the gate's 350, most of the window being background at another depth) and its CamR position
// from the topology. On the renders of the re-match's commit that position was 6 px off (seed 2:
// 5.98 px) and CamR's silhouette fit failed there; on the current renders the fit from the
// topology succeeds on seeds 1-10, so this gives the re-match the set-up's MFs with CamR's MF 3
// moved 6 px along the epipolar line from truth, unrefined. It must match it again from CamL's
// vertex (event silhouette_rematched) within 1 px of truth, as for MFs 3-5 above (the fits promise
// a vertex std <= 0.6 px); a valid LK match or a CamR position already refined is left alone.
TEST(FenderSetup, SilhouetteMfRefinedInCamLIsMatchedAgainInCamR) {
  const std::string dir = test::renderSim("fender_setup", "fender", "fender-people", "", 1);
  ASSERT_FALSE(dir.empty());
  auto ds = openDataset(dir);
  auto truth = openTruth(dir);
  ASSERT_TRUE(ds.ok() && truth.ok());
  auto rep = setupOf(*ds, SetupOptions{});
  ASSERT_TRUE(rep.ok()) << rep.message();
  constexpr int kMf = 3;
  const SetupOptions o;
  const cv::Mat il = *ds->loadInitFrame(0, View::Left), ir = *ds->loadInitFrame(0, View::Right);
  const cv::Mat bl = *ds->loadBackground(0, View::Left), br = *ds->loadBackground(0, View::Right);
  const std::vector<Vec2>& left = rep->data.mf_left;
  const size_t n = left.size();
  // CamL's silhouette fit of MF 3 as set-up makes it (disk fit from the click: no corner in its
  // window), the guide of CamR's.
  std::vector<SilhouetteCornerResult> sil_left(n);
  const double noise_l = estimateNoiseSigma(il(mfRoi(ds->init_clicks.points, o.refinement.roi_reserve_px, il.size())));
  sil_left[kMf] = refineSilhouetteCorner(il, bl, ds->init_clicks.points[kMf], o.refinement.window_px / 2.0, noise_l,
                                         o.silhouette, false);
  ASSERT_EQ(sil_left[kMf].status, SilhouetteCornerStatus::Refined);
  const Vec2 truth_r = truth->init.mf_right[kMf];
  const Vec3 line = ds->sspme.fundamental() * ds->sspme.left.undistort(left[kMf]).homogeneous();
  const Vec2 along = Vec2(line.y(), -line.x()).normalized();
  auto run = [&](bool lk_valid, bool refined, std::vector<SupervisionEvent>& events) {
    std::vector<Vec2> right = rep->data.mf_right;
    right[kMf] = truth_r + 6.0 * along;
    std::vector<bool> valid(n, true), refined_right(n, true);
    valid[kMf] = lk_valid;
    refined_right[kMf] = refined;
    std::vector<SilhouetteCornerResult> sil_right(n);
    rematchSilhouettesInRight(ds->sspme, il, ir, br, left, right, valid, refined_right, {}, sil_left, sil_right, o,
                              events);
    return right[kMf];
  };
  std::vector<SupervisionEvent> events, none1, none2;
  const Vec2 got = run(false, false, events);
  std::printf("[ measure ] fender MF 3 CamR re-matched from a topology 6 px off: %.2f px from truth\n",
              (got - truth_r).norm());
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, "silhouette_rematched");
  EXPECT_EQ(events[0].view, View::Right);
  EXPECT_EQ(events[0].mf, kMf);
  std::printf("[ measure ] %s\n", events[0].detail.c_str());
  EXPECT_LT((got - truth_r).norm(), 1.0);
  EXPECT_EQ(run(true, false, none1), truth_r + 6.0 * along);  // a valid LK match is kept
  EXPECT_EQ(run(false, true, none2), truth_r + 6.0 * along);  // so is a refined position
  EXPECT_TRUE(none1.empty() && none2.empty());
}

// The same corner on seed 12: CamL's edge run moves the vertex 3.1 px from the click, after
// the stereo match, which had accepted CamR's LK match from the click (3.5 px off in CamR, no
// CamR fit converging there: Z 53 mm, tracked max 4.0 px). CamR is matched again from CamL's
// refined vertex and refined there (silhouette_rematch.cpp, its matched_from argument). Bounds as
// above: the run's click-start bar per view and on the x-disparity.
TEST(FenderSetup, CamRIsMatchedAgainFromCamLsRefinedVertex) {
  const std::string dir = test::renderSim("fender_setup", "fender_s12", "fender-people", "--seed 12", 1);
  ASSERT_FALSE(dir.empty());
  auto ds = openDataset(dir);
  auto truth = openTruth(dir);
  ASSERT_TRUE(ds.ok() && truth.ok());
  auto on = setupOf(*ds, SetupOptions{});
  ASSERT_TRUE(on.ok()) << on.message();
  constexpr int kMf = 6;
  const Vec2 el = on->data.mf_left[kMf] - truth->init.mf_left[kMf], er = on->data.mf_right[kMf] - truth->init.mf_right[kMf];
  std::printf("[ measure ] fender seed 12 MF 6 set-up error L %.2f R %.2f px, x-disparity %.2f px\n", el.norm(),
              er.norm(), std::abs(el.x() - er.x()));
  const double bar = SetupOptions{}.silhouette.max_vertex_std_click_px;
  EXPECT_LT(el.norm(), bar);
  EXPECT_LT(er.norm(), bar);
  EXPECT_LT(std::abs(el.x() - er.x()), bar);
  bool rematched = false;
  for (const auto& e : on->events) rematched |= e.kind == "silhouette_rematched" && e.mf == kMf && e.view == View::Right;
  EXPECT_TRUE(rematched);
}

TEST(FenderSetup, DoorSetUpIsUnchanged) {
  const std::string dir = test::renderSim("fender_setup", "door", "door-clean", "", 1);
  ASSERT_FALSE(dir.empty());
  auto ds = openDataset(dir);
  ASSERT_TRUE(ds.ok()) << ds.message();
  auto on = setupOf(*ds, SetupOptions{});
  auto off = setupOf(*ds, withoutRefinements());
  ASSERT_TRUE(on.ok() && off.ok());
  for (size_t i = 0; i < on->data.mf_left.size(); ++i) {
    EXPECT_EQ(on->data.mf_left[i], off->data.mf_left[i]) << "MF " << i;
    EXPECT_EQ(on->data.mf_right[i], off->data.mf_right[i]) << "MF " << i;
  }
  for (const auto& e : on->events) EXPECT_TRUE(e.kind != "hole_centre" && e.kind != "silhouette_corner") << e.kind;
}

}  // namespace
}  // namespace pm
