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

TEST(FenderSetup, OptionsAreSetFromThePanelTypeJson) {
  auto c = panelTypeConfigFromJson(
      R"({"setup": {"refinement": {"hole_centre": {"enabled": false, "max_residual_sigma": 1.2}},
                    "silhouette": {"arm_px": 7, "min_contrast_sigma": 4}}})");
  ASSERT_TRUE(c.ok()) << c.message();
  EXPECT_FALSE(c->setup.refinement.hole_centre.enabled);
  EXPECT_DOUBLE_EQ(c->setup.refinement.hole_centre.max_residual_sigma, 1.2);
  EXPECT_DOUBLE_EQ(c->setup.silhouette.arm_px, 7.0);
  EXPECT_DOUBLE_EQ(c->setup.silhouette.min_contrast_sigma, 4.0);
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
  // MF 6 (front bottom: 1.3-3 sigma_n in CamL) has no usable contrast in CamL: not asserted.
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
