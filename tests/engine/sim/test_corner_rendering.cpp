// The rendered door MF corners carry no renderer-made disparity bias (docs/calibration.md, "Where
// the Z error comes from"). A pixel is the integral of the irradiance over its area; a regular
// supersampling grid estimates it with the same error in every pixel that an edge of a given
// slope crosses (the door's bevel edges and mitres run at 0 / 45 / 90 deg), which shifts whole
// edges by up to 1/(2n) px, differently in each view, and reads as disparity.

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "engine/sim/panel_model.h"
#include "engine/sim/station_layout.h"
#include "engine/sim/view_renderer.h"
#include "engine/station/default_rigs.h"

namespace pm::sim {
namespace {

// cornerSubPix (9x9, thesis 4.2.1's window) from the truth pixel + (0.6, -0.4) on the noise-free,
// blur-0.7 render: x-disparity error against truth of each of the 8 window-flange MFs.
std::vector<double> disparityErrors(const RenderOptions& opt) {
  const PanelModel panel = makePanel("door");
  const StereoRig rig = defaultSspmeRig();
  const std::vector<Object> objs = {panelObject(panel, initPanelPose())};
  double x[2][8];
  for (int v = 0; v < 2; ++v) {
    const PinholeCamera& cam = v == 0 ? rig.left : rig.right;
    const RigidTransform cam_to_world = v == 0 ? rig.right_to_left.inverse() : RigidTransform::identity();
    const ViewRenderer vr(cam, cam_to_world, {}, Lighting{}, opt);
    const cv::Mat img = finishImage(vr.render(objs, Lighting{}, {}).radiance, 0.7, 0.0, 0);
    for (int m = 0; m < 8; ++m) {
      const Vec3 X = initPanelPose().apply(panel.mf.col(m));
      const Vec2 t = cam.project(cam_to_world.inverse().apply(X));
      std::vector<cv::Point2f> p{cv::Point2f(static_cast<float>(t.x() + 0.6), static_cast<float>(t.y() - 0.4))};
      cv::cornerSubPix(img, p, cv::Size(4, 4), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 40, 0.001));
      x[v][m] = p[0].x - t.x();
    }
  }
  std::vector<double> out;
  for (int m = 0; m < 8; ++m) out.push_back(x[0][m] - x[1][m]);
  return out;
}

double rms(const std::vector<double>& v) {
  double s = 0;
  for (double e : v) s += e * e;
  return std::sqrt(s / static_cast<double>(v.size()));
}

TEST(CornerRendering, DoorMfDisparityHasNoRenderingBias) {
  const std::vector<double> e = disparityErrors(RenderOptions{});
  std::printf("default (jittered 12x12): MF x-disparity error RMS %.3f px\n", rms(e));
  // What remains is cornerSubPix's own bias on a junction that looks different from 8 deg apart:
  // 0.044 px RMS with a converged regular 16x16 or 32x32 grid; the default jittered 12x12 gives
  // 0.043. The former regular 4x4 grid gave 0.132 px, a regular 8x8 one 0.083, jittered 8x8
  // 0.065. Bar: 0.06 px, under every grid that is not converged.
  EXPECT_LT(rms(e), 0.06);
  for (double d : e) EXPECT_LT(std::fabs(d), 0.15);
}

TEST(CornerRendering, RegularFourByFourGridIsWhatBiasedTheDisparity) {
  // The same measure on the former sampling: shows the test above can fail, and why.
  RenderOptions old;
  old.supersample = 4;
  old.jitter = false;
  const double r = rms(disparityErrors(old));
  std::printf("regular 4x4: MF x-disparity error RMS %.3f px\n", r);
  EXPECT_GT(r, 0.10);
}

}  // namespace
}  // namespace pm::sim
