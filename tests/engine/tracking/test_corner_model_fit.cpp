// Blurred-wedge corner model (corner_model_fit.h, CornerModelOptions): the MF refinement under
// defocus blur. Synthetic wedges like the door's MFs (45 deg opening, 30 grey levels of contrast,
// sigma-2 sensor noise) are rendered here with a known vertex, 8x8 box supersampling (the pixel)
// and a Gaussian defocus blur; refineMfs (Shi-Tomasi + cornerSubPix, then the model) must find
// the vertex where cornerSubPix alone moves several px into the wedge.

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "engine/tracking/corner_model_fit.h"
#include "engine/tracking/mf_refinement.h"
#include "engine/tracking/panel_type_config.h"
#include "engine/tracking/stereo_corner_model_pairing.h"

namespace pm {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A wedge of opening `opening_deg` whose bisector points along `bisector_deg`, vertex `v`, grey
// `inside` in the wedge and `outside` elsewhere; 8x8 box supersampling, Gaussian blur `blur`,
// Gaussian noise `noise`, 8-bit.
cv::Mat renderWedge(const Vec2& v, double opening_deg, double bisector_deg, double inside, double outside,
                    double blur, double noise, std::mt19937& rng) {
  constexpr int kSize = 64, kSub = 8;
  const double half = opening_deg * kPi / 360.0, b = bisector_deg * kPi / 180.0;
  cv::Mat img(kSize, kSize, CV_32F);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      double s = 0;
      for (int j = 0; j < kSub; ++j)
        for (int i = 0; i < kSub; ++i) {
          const double dx = x - 0.5 + (i + 0.5) / kSub - v.x(), dy = y - 0.5 + (j + 0.5) / kSub - v.y();
          // Angle from the bisector.
          const double a = std::atan2(-std::sin(b) * dx + std::cos(b) * dy, std::cos(b) * dx + std::sin(b) * dy);
          s += std::abs(a) < half ? inside : outside;
        }
      img.at<float>(y, x) = static_cast<float>(s / (kSub * kSub));
    }
  if (blur > 0) cv::GaussianBlur(img, img, cv::Size(0, 0), blur, blur, cv::BORDER_REFLECT);
  std::normal_distribution<float> n(0.0f, static_cast<float>(noise));
  if (noise > 0)
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x) img.at<float>(y, x) += n(rng);
  cv::Mat g;
  img.convertTo(g, CV_8U);
  return g;
}

struct Stats {
  std::vector<double> d;
  double mean() const {
    double s = 0;
    for (double x : d) s += x;
    return d.empty() ? 0.0 : s / static_cast<double>(d.size());
  }
  double max() const { return d.empty() ? 0.0 : *std::max_element(d.begin(), d.end()); }
};

struct WedgeErrors {
  Stats model, subpix, accepted;  // accepted: the MFs whose model fit was accepted
  int refined = 0, total = 0;
};

// refineMfs from a "click" 1 px off the vertex, at 16 sub-pixel phases x 4 orientations, with the
// default options (model on) and with the model off.
WedgeErrors measure(double opening_deg, double contrast, double blur, double noise) {
  std::mt19937 rng(11);
  WedgeErrors e;
  MfRefinementOptions on, off;
  off.corner_model.enabled = false;
  for (double bis : {20.0, 110.0, 200.0, 290.0})
    for (double a = 0; a < 1; a += 0.25)
      for (double b = 0; b < 1; b += 0.25) {
        const Vec2 v(32 + a, 32 + b);
        const cv::Mat g = renderWedge(v, opening_deg, bis, 150 - contrast, 150, blur, noise, rng);
        const Vec2 click(std::round(v.x()) + 1, std::round(v.y()));
        const RefinedMfs r1 = refineMfs(g, {click}, on), r0 = refineMfs(g, {click}, off);
        ++e.total;
        e.model.d.push_back((r1.points[0] - v).norm());
        e.subpix.d.push_back((r0.points[0] - v).norm());
        if (r1.model_status[0] == CornerModelStatus::Refined) {
          ++e.refined;
          e.accepted.d.push_back((r1.points[0] - v).norm());
        }
      }
  return e;
}

// Phi2 against a direct quadrature of P(X <= h, Y <= k) = int_{-inf}^{h} phi(x) Phi((k - rho x) /
// sqrt(1 - rho^2)) dx, for each of the three quadrature branches and the high-|rho| expansion.
TEST(CornerModelFit, BivariateNormalCdfMatchesQuadrature) {
  const auto Phi = [](double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); };
  for (double rho : {-0.97, -0.9, -0.707, -0.5, -0.1, 0.0, 0.2, 0.6, 0.95})
    for (double h : {-2.0, -0.3, 0.0, 0.8, 2.5})
      for (double k : {-1.5, 0.0, 0.4, 3.0}) {
        const double s = std::sqrt(1 - rho * rho);
        double sum = 0;
        const int n = 20000;
        const double lo = -9.0, dx = (h - lo) / n;
        for (int i = 0; i <= n; ++i) {
          const double x = lo + i * dx, w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
          sum += w * std::exp(-0.5 * x * x) / std::sqrt(2 * kPi) * Phi((k - rho * x) / s);
        }
        EXPECT_NEAR(bivariateNormalCdf(h, k, rho), sum * dx / 3, 1e-7) << h << " " << k << " " << rho;
      }
}

// Noise-free blur 2: the model describes the image up to the pixel box (a Gaussian of variance
// 1/12 px^2 absorbed by sigma) and 8-bit rounding (measured <= 0.12 px): bound 0.15 px, where
// cornerSubPix is >= 1 px inside the wedge.
TEST(CornerModelFit, FindsTheVertexOfANoiseFreeBlurredWedge) {
  const WedgeErrors e = measure(45, 30, 2.0, 0.0);
  std::printf("[ measure ] noise-free 45 deg blur 2: model mean %.3f max %.3f | cornerSubPix mean %.3f max %.3f px (%d/%d)\n",
              e.model.mean(), e.model.max(), e.subpix.mean(), e.subpix.max(), e.refined, e.total);
  EXPECT_EQ(e.refined, e.total);
  EXPECT_LE(e.model.max(), 0.15);
  EXPECT_GE(e.subpix.mean(), 1.0);
}

// Sensor noise sigma 2, contrast 30, blur 2 and 3, openings 45 and 70 deg. Scale of the random
// error, from the Fisher information of a blurred edge: per unit length var(offset) =
// 2 sqrt(pi) sigma_b sigma_n^2 / C^2 (0.016 px^2 at blur 2), 0.05 px over the ~6 px of each edge
// inside the disk; the vertex is where two such lines meet at 45-70 deg, and the free angles,
// sigma and grey levels (correlated with the vertex along the bisector) multiply that several
// times: a few tenths of a px. Measured (accepted fits): mean 0.3-0.5 px, max ~1.4-2 px at 45 deg.
// Bounds: accepted mean <= 0.6 px, accepted max <= 2.5 px, >= 85% accepted, and the mean over
// all MFs (rejected ones keep cornerSubPix) at most 40% of cornerSubPix's mean error.
TEST(CornerModelFit, FindsTheVertexOfANoisyBlurredWedge) {
  for (double blur : {2.0, 3.0})
    for (double opening : {45.0, 70.0}) {
      const WedgeErrors e = measure(opening, 30, blur, 2.0);
      std::printf("[ measure ] noisy %.0f deg blur %.0f: accepted mean %.3f max %.3f (%d/%d) | all %.3f | "
                  "cornerSubPix mean %.3f max %.3f px\n",
                  opening, blur, e.accepted.mean(), e.accepted.max(), e.refined, e.total, e.model.mean(),
                  e.subpix.mean(), e.subpix.max());
      EXPECT_GE(e.refined, static_cast<int>(0.85 * e.total)) << opening << " deg, blur " << blur;
      EXPECT_LE(e.accepted.mean(), 0.6) << opening << " deg, blur " << blur;
      EXPECT_LE(e.accepted.max(), 2.5) << opening << " deg, blur " << blur;
      EXPECT_LE(e.model.mean(), 0.4 * e.subpix.mean()) << opening << " deg, blur " << blur;
    }
}

// A mitred bevel corner like the door's MFs: a 90 deg corner whose band (width `band` px) has
// two sloping facets split by the mitre, facet A (along the first arm) `a` grey levels, facet B
// `b`, skin and the floor inside the band 150; arm 1 along `dir_deg`, the corner opening
// clockwise from it. 8x8 box supersampling, Gaussian blur, noise, 8-bit.
cv::Mat renderBevel(const Vec2& v, double dir_deg, double band, double a, double b, double blur, double noise,
                    std::mt19937& rng) {
  constexpr int kSize = 64, kSub = 8;
  const double d = dir_deg * kPi / 180.0, c = std::cos(d), s = std::sin(d);
  cv::Mat img(kSize, kSize, CV_32F);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      double sum = 0;
      for (int j = 0; j < kSub; ++j)
        for (int i = 0; i < kSub; ++i) {
          const double dx = x - 0.5 + (i + 0.5) / kSub - v.x(), dy = y - 0.5 + (j + 0.5) / kSub - v.y();
          const double u = c * dx + s * dy, w = -s * dx + c * dy;  // u along arm 1, w along arm 2
          double g = 150;
          if (u > 0 && w > 0 && std::min(u, w) < band) g = w < u ? a : b;
          sum += g;
        }
      img.at<float>(y, x) = static_cast<float>(sum / (kSub * kSub));
    }
  if (blur > 0) cv::GaussianBlur(img, img, cv::Size(0, 0), blur, blur, cv::BORDER_REFLECT);
  std::normal_distribution<float> n(0.0f, static_cast<float>(noise));
  if (noise > 0)
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x) img.at<float>(y, x) += n(rng);
  cv::Mat g;
  img.convertTo(g, CV_8U);
  return g;
}

// refineMfs on bevel corners from a click 1 px off, 4 sub-pixel phases x 4 orientations: the
// model's error (all MFs; a rejected fit keeps cornerSubPix) with the given options.
Stats measureBevel(const MfRefinementOptions& o, double band, double b, double blur, double noise) {
  std::mt19937 rng(21);
  Stats e;
  for (double dir : {0.0, 90.0, 180.0, 270.0})
    for (double ph : {0.0, 0.25, 0.5, 0.75}) {
      const Vec2 v(32 + ph, 32 + 0.5 * ph);
      const cv::Mat g = renderBevel(v, dir, band, 120, b, blur, noise, rng);
      const RefinedMfs r = refineMfs(g, {Vec2(std::round(v.x()) + 1, std::round(v.y()))}, o);
      e.d.push_back((r.points[0] - v).norm());
    }
  return e;
}

// The bevel corner (CornerModelOptions::junction, bevel): the window band's facets (11 px, facet
// B 4 grey levels off the skin, as the door's light facet under the station's lights) and the
// handle pocket's narrow band (4.4 px). The two-region wedge takes facet B for skin and the
// pocket band's inner edges for part of the wedge: noise-free it errs by 0.5-0.9 px (window band)
// and 1.7 px (pocket, blur 2). Bounds: noise-free, the bevel's vertex within 0.3 px (the
// wedge's own noise-free bound is 0.15 px; the three facet edges add the box pixel's
// approximation by the Gaussian twice more) where the wedge is at least 0.5 px off on average.
// The pocket under blur 3 (a band narrower than 1.5 blur sigmas) is not asserted: some fits
// there still fail (measured max 4.4 px). With sigma 2 noise the bevel's mean error must be the
// smaller (measured 0.65 vs 0.90 px, window band, blur 3).
TEST(CornerModelFit, FindsTheVertexOfABlurredBevelCorner) {
  MfRefinementOptions full, wedge;
  wedge.corner_model.junction = false;
  for (const auto& [band, blur] : {std::pair{11.0, 2.0}, std::pair{11.0, 3.0}, std::pair{4.4, 2.0}}) {
    const Stats f = measureBevel(full, band, 146, blur, 0.0), w = measureBevel(wedge, band, 146, blur, 0.0);
    std::printf("[ measure ] bevel band %.1f blur %.0f noise-free: model mean %.3f max %.3f | wedge only mean %.3f "
                "max %.3f px\n", band, blur, f.mean(), f.max(), w.mean(), w.max());
    EXPECT_LE(f.mean(), 0.3) << "band " << band << " blur " << blur;
    if (band > 10) {
      EXPECT_LE(f.max(), 0.3) << "band " << band << " blur " << blur;
    }
    EXPECT_GE(w.mean(), 0.5) << "band " << band << " blur " << blur;
  }
  const Stats fn = measureBevel(full, 11.0, 146, 3.0, 2.0), wn = measureBevel(wedge, 11.0, 146, 3.0, 2.0);
  std::printf("[ measure ] bevel band 11 blur 3 noise 2: model mean %.3f max %.3f | wedge only mean %.3f max %.3f px\n",
              fn.mean(), fn.max(), wn.mean(), wn.max());
  EXPECT_LT(fn.mean(), wn.mean());
}

// Sharp optics (the simulator's 0.7 px): the fitted sigma is below min_sigma_px and refineMfs
// returns cornerSubPix's point unchanged (its bias there is common to both views).
// The model restricted to some MFs (refineMfs' corner_model_mfs; re-initialization under blur
// fits it to the set-up's corner MFs only): an unmarked MF is refined exactly as with the model
// off, a marked one by the model.
TEST(CornerModelFit, RunsOnlyOnTheMarkedMfs) {
  std::mt19937 rng(5);
  const Vec2 v(32.25, 32.5);
  const cv::Mat g = renderWedge(v, 45.0, 20.0, 120, 150, 2.0, 2.0, rng);
  const Vec2 click(std::round(v.x()) + 1, std::round(v.y()));
  MfRefinementOptions on, off;
  off.corner_model.enabled = false;
  const std::vector<bool> none{false}, all{true};
  const RefinedMfs masked = refineMfs(g, {click}, on, &none), plain = refineMfs(g, {click}, off);
  const RefinedMfs marked = refineMfs(g, {click}, on, &all), model = refineMfs(g, {click}, on);
  EXPECT_EQ(masked.model_status[0], CornerModelStatus::Disabled);
  EXPECT_EQ(masked.points[0], plain.points[0]);
  EXPECT_EQ(masked.refined[0], plain.refined[0]);
  ASSERT_EQ(marked.model_status[0], CornerModelStatus::Refined);
  EXPECT_EQ(marked.points[0], model.points[0]);
  // cornerSubPix slides into the blurred wedge; the model's corner is the vertex (see above).
  EXPECT_LT((marked.points[0] - v).norm(), (plain.points[0] - v).norm());
  EXPECT_TRUE(std::isfinite(marked.model_sigma_px[0]));
  EXPECT_TRUE(std::isnan(masked.model_sigma_px[0]));
}

TEST(CornerModelFit, KeepsCornerSubPixOnSharpImages) {
  std::mt19937 rng(5);
  MfRefinementOptions on, off;
  off.corner_model.enabled = false;
  for (double a : {0.0, 0.3, 0.6}) {
    const Vec2 v(32 + a, 32.2);
    const cv::Mat g = renderWedge(v, 45, 30, 120, 150, 0.7, 2.0, rng);
    const RefinedMfs r1 = refineMfs(g, {Vec2(32, 32)}, on), r0 = refineMfs(g, {Vec2(32, 32)}, off);
    ASSERT_TRUE(r0.refined[0]);
    EXPECT_EQ(r1.model_status[0], CornerModelStatus::Sharp) << cornerModelStatusName(r1.model_status[0]);
    EXPECT_EQ(r1.points[0], r0.points[0]);
  }
}

// Not a wedge: a straight edge, a bar end (two corners 4 px apart) and a flat patch are refused
// and the start point is kept.
TEST(CornerModelFit, RefusesWhatIsNoWedge) {
  std::mt19937 rng(9);
  const CornerModelOptions o;
  const auto render = [&](const std::function<double(double, double)>& f) {
    cv::Mat img(64, 64, CV_32F);
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) img.at<float>(y, x) = static_cast<float>(f(x - 32.0, y - 32.0));
    cv::GaussianBlur(img, img, cv::Size(0, 0), 2.0);
    std::normal_distribution<float> n(0.0f, 2.0f);
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) img.at<float>(y, x) += n(rng);
    cv::Mat g;
    img.convertTo(g, CV_8U);
    return g;
  };
  const cv::Mat edge = render([](double x, double) { return x > 0.3 ? 120.0 : 150.0; });
  const CornerModelFit fe = fitCornerModel(edge, Vec2(32, 32), Vec2(32, 32), 4.5, 2.0, o);
  EXPECT_NE(fe.status, CornerModelStatus::Refined) << cornerModelStatusName(fe.status);
  EXPECT_EQ(fe.point, Vec2(32, 32));
  const cv::Mat flat = render([](double, double) { return 140.0; });
  EXPECT_EQ(fitCornerModel(flat, Vec2(32, 32), Vec2(32, 32), 4.5, 2.0, o).status, CornerModelStatus::NoWedge);
  // Bar end: a 4 px dark bar to the right of x = 0 (the door's handle-pocket ends).
  const cv::Mat bar = render([](double x, double y) { return (x > 0 && y > -2 && y < 2) ? 100.0 : 150.0; });
  const CornerModelFit fb = fitCornerModel(bar, Vec2(32, 30), Vec2(32, 30), 4.5, 2.0, o);
  EXPECT_NE(fb.status, CornerModelStatus::Refined) << cornerModelStatusName(fb.status);
  // Disabled, outside the image, wrong type.
  CornerModelOptions off = o;
  off.enabled = false;
  EXPECT_EQ(fitCornerModel(edge, Vec2(32, 32), Vec2(32, 32), 4.5, 2.0, off).status, CornerModelStatus::Disabled);
  EXPECT_EQ(fitCornerModel(edge, Vec2(3, 32), Vec2(3, 32), 4.5, 2.0, o).status, CornerModelStatus::OutsideImage);
  cv::Mat f32;
  edge.convertTo(f32, CV_32F);
  EXPECT_EQ(fitCornerModel(f32, Vec2(32, 32), Vec2(32, 32), 4.5, 2.0, o).status, CornerModelStatus::OutsideImage);
}

// The robust noise estimate: sigma 2 noise on a blurred wedge image reads as 2 within 15%.
TEST(CornerModelFit, EstimatesTheImageNoise) {
  std::mt19937 rng(2);
  const cv::Mat g = renderWedge(Vec2(32, 32), 45, 0, 120, 150, 2.0, 2.0, rng);
  EXPECT_NEAR(estimateNoiseSigma(g), 2.0, 0.3);
  const cv::Mat clean = renderWedge(Vec2(32, 32), 45, 0, 120, 150, 2.0, 0.0, rng);
  EXPECT_LT(estimateNoiseSigma(clean), 0.5);
}

// The estimate resolves noise levels 0.2 grey apart (the arrival rule scales its ZNCC level with
// it): pure rounded Gaussian noise on a flat 256x256 image, sigma 1.6..2.4, reads within 3 % of
// sqrt(sigma^2 + 1/12) (the rounding's variance). The median's standard error over 64k values is
// ~0.5 %; an integer median (steps of 0.25 grey) errs by up to 6 %.
TEST(CornerModelFit, NoiseEstimateResolvesSmallDifferences) {
  std::mt19937 rng(7);
  for (double sigma : {1.6, 1.8, 2.0, 2.2, 2.4, 6.0}) {
    std::normal_distribution<double> n(0.0, sigma);
    cv::Mat g(256, 256, CV_8UC1);
    for (int y = 0; y < g.rows; ++y)
      for (int x = 0; x < g.cols; ++x) g.at<uchar>(y, x) = cv::saturate_cast<uchar>(std::lround(128.0 + n(rng)));
    const double expected = std::sqrt(sigma * sigma + 1.0 / 12.0);
    EXPECT_NEAR(estimateNoiseSigma(g), expected, 0.03 * expected) << "sigma " << sigma;
  }
}

// Stereo: the model's corner is kept only where both views accepted it, unless the other view
// found no corner (its point is then no cornerSubPix point whose bias the pair would share) or
// this view's cornerSubPix point is farther from the model's corner than a common bias can be.
TEST(CornerModelFit, StereoKeepsTheModelOnlyInBothViews) {
  RefinedMfs l, r;
  l.points = {Vec2(1, 1), Vec2(2, 2), Vec2(3, 3), Vec2(4, 4), Vec2(5, 5)};
  l.corner_points = {Vec2(1.5, 1), Vec2(2.5, 2), Vec2(3.5, 3), Vec2(4.5, 4), Vec2(5.5, 5)};
  l.model_status = {CornerModelStatus::Refined, CornerModelStatus::Refined, CornerModelStatus::Sharp,
                    CornerModelStatus::Refined, CornerModelStatus::NoWedge};
  l.refined = {true, true, true, true, false};
  r.points = {Vec2(5, 1), Vec2(6, 2), Vec2(7, 3), Vec2(8, 4), Vec2(9, 5)};
  r.corner_points = {Vec2(5.5, 1), Vec2(6.5, 2), Vec2(7.5, 3), Vec2(8.5, 4), Vec2(9.5, 5)};
  r.model_status = {CornerModelStatus::Refined, CornerModelStatus::BadResidual, CornerModelStatus::Refined,
                    CornerModelStatus::NoWedge, CornerModelStatus::Refined};
  r.refined = {true, true, true, false, true};
  r.points[1] = r.corner_points[1];
  r.points[3] = r.corner_points[3];  // no corner: the unrefined point (the stereo match)
  // MF 5: CamL's model accepted, CamR's sharp; CamL's cornerSubPix point had slid 3 px from its
  // model corner (blur): no common bias, CamL keeps the model (unpaired_max_shift_px 1).
  l.points.push_back(Vec2(6, 6));
  l.corner_points.push_back(Vec2(9, 6));
  l.model_status.push_back(CornerModelStatus::Refined);
  l.refined.push_back(true);
  r.points.push_back(Vec2(10.5, 6));
  r.corner_points.push_back(Vec2(10.5, 6));
  r.model_status.push_back(CornerModelStatus::Sharp);
  r.refined.push_back(true);
  keepCornerModelInBothViews(l, r, 1.0);
  EXPECT_EQ(l.points[5], Vec2(6, 6));
  EXPECT_EQ(l.model_status[5], CornerModelStatus::Refined);
  EXPECT_EQ(r.points[5], Vec2(10.5, 6));
  EXPECT_EQ(l.points[0], Vec2(1, 1));
  EXPECT_EQ(r.points[0], Vec2(5, 1));
  EXPECT_EQ(l.points[1], Vec2(2.5, 2));
  EXPECT_EQ(l.model_status[1], CornerModelStatus::Unpaired);
  EXPECT_EQ(r.points[1], Vec2(6.5, 2));
  EXPECT_EQ(l.points[2], Vec2(3, 3));
  EXPECT_EQ(r.points[2], Vec2(7.5, 3));
  EXPECT_EQ(r.model_status[2], CornerModelStatus::Unpaired);
  // CamR found no corner at MF 3, CamL none at MF 4: the other view's model stays.
  EXPECT_EQ(l.points[3], Vec2(4, 4));
  EXPECT_EQ(l.model_status[3], CornerModelStatus::Refined);
  EXPECT_EQ(r.points[4], Vec2(9, 5));
  EXPECT_EQ(r.model_status[4], CornerModelStatus::Refined);
}

// Stereo pairing of the model's corners (stereo_corner_model_pairing.h) on two renders of one
// blurred (2 px), noisy (sigma 2) wedge, the CamR vertex at a known disparity. Each view's model
// corner has its own error; the registered disparity must be within 0.3 px of the true one (the
// registration's 9x9 window on the blurred vertex under that noise; 0.3 px is ~6 mm of depth at
// 3.1 m, the issue's set-up depth bar), where the two independent fit errors gave 0.9 px.
TEST(CornerModelFit, StereoPairingRegistersTheDisparityAndTransfersTheModelCorner) {
  std::mt19937 rng(5);
  const Vec2 vl(31.3, 30.6), disparity(-6.45, 0.15), vr = vl + disparity;
  const cv::Mat left = renderWedge(vl, 70, 30, 130, 80, 2.0, 2.0, rng);
  const cv::Mat right = renderWedge(vr, 70, 30, 130, 80, 2.0, 2.0, rng);
  const CornerModelOptions o;
  const int window = StereoCornerOptions{}.lk_window_px;
  // MF 0: both views accepted the model, errors (+0.4, +0.3) and (-0.5, -0.2) px.
  // MF 1: CamL accepted (0.2 px off), CamR's fit failed at a cornerSubPix point 4 px inside the
  // wedge; the matching had paired CamL's point with a CamR point 0.9 px off.
  // MF 2: as MF 1 but CamR was never fitted (Disabled): nothing to pair.
  std::vector<Vec2> lp = {vl + Vec2(0.4, 0.3), vl + Vec2(0.2, -0.1), vl + Vec2(0.2, -0.1)};
  std::vector<Vec2> rp = {vr + Vec2(-0.5, -0.2), vr + Vec2(3.5, 2.0), vr + Vec2(3.5, 2.0)};
  std::vector<CornerModelStatus> ls(3, CornerModelStatus::Refined);
  std::vector<CornerModelStatus> rs = {CornerModelStatus::Refined, CornerModelStatus::NoWedge,
                                       CornerModelStatus::Disabled};
  const std::vector<Vec2> lm = lp, rm = {rp[0], vr + Vec2(0.8, -0.5), vr + Vec2(0.8, -0.5)};
  const std::vector<Vec2> lp0 = lp, rp0 = rp;
  const CornerModelPairing p = pairCornerModels(left, lp, ls, lm, right, rp, rs, rm, o, window);
  ASSERT_EQ(p.registered.size(), 3u);
  std::printf("[ measure ] disparity error registered %.3f px (fits' own %.3f), transferred %.3f px\n",
              ((rp[0] - lp[0]) - disparity).norm(), ((rp0[0] - lp0[0]) - disparity).norm(),
              ((rp[1] - lp[1]) - disparity).norm());
  EXPECT_TRUE(p.registered[0]);
  EXPECT_FALSE(p.transferred[0]);
  EXPECT_LE(((rp[0] - lp[0]) - disparity).norm(), 0.3) << "registered disparity " << (rp[0] - lp[0]).transpose();
  // The position: the mean of both views' corners (errors +-0.45 / +0.05 px), carried by it.
  EXPECT_LE((lp[0] - vl).norm(), 0.3);
  EXPECT_EQ(ls[0], CornerModelStatus::Refined);
  EXPECT_TRUE(p.transferred[1]);
  EXPECT_EQ(rs[1], CornerModelStatus::Transferred);
  EXPECT_EQ(lp[1], lp0[1]);  // the accepting view keeps its corner
  EXPECT_LE(((rp[1] - lp[1]) - disparity).norm(), 0.3) << "transferred " << (rp[1] - vr).transpose();
  EXPECT_FALSE(p.transferred[2] || p.registered[2]);
  EXPECT_EQ(rp[2], rp0[2]);
  EXPECT_EQ(rs[2], CornerModelStatus::Disabled);
  // pair_max_move_px 0: no pairing.
  CornerModelOptions off = o;
  off.pair_max_move_px = 0;
  std::vector<Vec2> lq = lp0, rq = rp0;
  std::vector<CornerModelStatus> lt(3, CornerModelStatus::Refined), rt = {CornerModelStatus::Refined,
                                                                         CornerModelStatus::NoWedge,
                                                                         CornerModelStatus::Disabled};
  pairCornerModels(left, lq, lt, lm, right, rq, rt, rm, off, window);
  EXPECT_EQ(lq, lp0);
  EXPECT_EQ(rq, rp0);
  // A transferred view pairs with the accepting one: keepCornerModelInBothViews leaves both.
  std::vector<Vec2> lc = {lp[1]}, rc = {rp0[1]}, lk = {lp[1]}, rk = {rp[1]};
  std::vector<CornerModelStatus> lks = {CornerModelStatus::Refined}, rks = {CornerModelStatus::Transferred};
  keepCornerModelInBothViews(lk, lks, lc, {true}, rk, rks, rc, {true}, 1.0);
  EXPECT_EQ(lk[0], lp[1]);
  EXPECT_EQ(rk[0], rp[1]);
  EXPECT_EQ(lks[0], CornerModelStatus::Refined);
}

// The options are panel-type settings (on by default at set-up, off at re-initialization).
TEST(CornerModelFit, IsSetFromThePanelTypeJson) {
  EXPECT_TRUE(MfRefinementOptions{}.corner_model.enabled);
  auto c = panelTypeConfigFromJson(
      R"({"setup": {"refinement": {"corner_model": {"enabled": false, "radius_px": 9, "min_sigma_px": 2}}}})");
  ASSERT_TRUE(c.ok()) << c.message();
  EXPECT_FALSE(c->setup.refinement.corner_model.enabled);
  EXPECT_DOUBLE_EQ(c->setup.refinement.corner_model.radius_px, 9.0);
  EXPECT_DOUBLE_EQ(c->setup.refinement.corner_model.min_sigma_px, 2.0);
  auto pm = panelTypeConfigFromJson(R"({"setup": {"refinement": {"corner_model": {"pair_max_move_px": 2.5}}}})");
  ASSERT_TRUE(pm.ok()) << pm.message();
  EXPECT_DOUBLE_EQ(pm->setup.refinement.corner_model.pair_max_move_px, 2.5);
  EXPECT_DOUBLE_EQ(c->setup.refinement.corner_model.max_residual_ratio, CornerModelOptions{}.max_residual_ratio);
  EXPECT_FALSE(c->reinitialization.refinement.corner_model.enabled);  // off there (its cost)
  auto bad = panelTypeConfigFromJson(R"({"setup": {"refinement": {"corner_model": {"radius": 9}}}})", "door.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("setup.refinement.corner_model.radius"), std::string::npos) << bad.message();
}

}  // namespace
}  // namespace pm
