#pragma once
// A synthetic station for the set-up / detection / re-initialization tests, independent of the
// station simulator: a flat door-like panel (1.0 x 0.7 m, grey 110) with a darker window frame
// (88) around a see-through window opening and a darker handle (90), in front of a smooth
// backdrop (40-60 grey levels), seen by the default SSPME rig (with its distortion) at 3.1 m.
// Rendering: exact ray-plane intersection per pixel into a 1 mm texture drawn at 4x and reduced
// (anti-aliased edges), 0.7 px blur, sigma-2 noise. The 10 MFs are polygon corners: 4 outer and
// 4 inner window-frame corners and 2 handle corners; truth is their exact projection.

#include <cmath>
#include <random>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/geometry/stereo_rig.h"
#include "engine/station/default_rigs.h"

namespace pm::test {

struct SetupFrame {
  cv::Mat left, right;
  std::vector<Vec2> mf_left, mf_right;  // truth, image pixels
  Points3 mf_3d;                        // truth, CamR
};

class SetupScene {
 public:
  explicit SetupScene(unsigned seed = 11) : rng_(seed) {
    rig_ = defaultSspmeRig();
    makeTexture();
    cv::Mat coarse(6, 8, CV_32F);  // a smooth wall: no corners of its own
    cv::RNG r(seed);
    r.fill(coarse, cv::RNG::UNIFORM, 40, 60);
    cv::resize(coarse, backdrop_, cv::Size(rig_.left.width, rig_.left.height), 0, 0, cv::INTER_CUBIC);
    for (int v = 0; v < 2; ++v) {
      const PinholeCamera& cam = v == 0 ? rig_.left : rig_.right;
      rays_[v].create(cam.height, cam.width, CV_64FC3);
      for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
          const Vec3 ray = cam.ray(Vec2(x, y));
          rays_[v].at<cv::Vec3d>(y, x) = cv::Vec3d(ray.x(), ray.y(), ray.z());
        }
    }
  }

  double noise_sigma = 2.0;  // grey levels
  double blur_sigma = 0.7;   // px

  const StereoRig& rig() const { return rig_; }
  int mfCount() const { return static_cast<int>(mf_model_.size()); }

  // Initialization pose: fronto-parallel, centred between the two optical axes at 3.1 m.
  static RigidTransform initPose() {
    RigidTransform p;
    p.t = Vec3(-0.2225, 0.0, 3.1);
    return p;
  }
  // An arrival pose: rotated by theta_y about the panel's Y axis, moved by (dx, dz) (metres).
  static RigidTransform arrivalPose(double theta_y_deg, double dz, double dx = 0.0) {
    RigidTransform p = initPose();
    p.R = Eigen::AngleAxisd(theta_y_deg * M_PI / 180.0, Vec3::UnitY()).toRotationMatrix();
    p.t += Vec3(dx, 0.0, dz);
    return p;
  }

  cv::Mat background(int /*view*/) { return finish(backdrop_.clone()); }

  SetupFrame render(const RigidTransform& pose) {
    SetupFrame f;
    f.mf_3d.resize(3, mfCount());
    for (int i = 0; i < mfCount(); ++i) {
      const Vec3 X = pose.apply(mf_model_[i]);
      f.mf_3d.col(i) = X;
      f.mf_left.push_back(rig_.left.project(rig_.right_to_left.apply(X)));
      f.mf_right.push_back(rig_.right.project(X));
    }
    f.left = renderView(0, pose);
    f.right = renderView(1, pose);
    return f;
  }

 private:
  void makeTexture() {
    const int s = 4;
    cv::Mat big(700 * s, 1000 * s, CV_32F, cv::Scalar(110));
    cv::Mat alpha(700 * s, 1000 * s, CV_32F, cv::Scalar(1));
    auto poly = [&](cv::Mat& m, std::vector<cv::Point> pts, float v) {
      for (auto& p : pts) p *= s;
      cv::fillConvexPoly(m, pts, cv::Scalar(v), cv::LINE_8);
    };
    const std::vector<cv::Point> outer{{220, 100}, {780, 100}, {840, 360}, {160, 360}};
    const std::vector<cv::Point> inner{{265, 140}, {735, 140}, {785, 320}, {215, 320}};
    const std::vector<cv::Point> handle{{600, 470}, {720, 470}, {720, 510}, {600, 510}};
    poly(big, outer, 88);
    poly(alpha, inner, 0);  // see-through window opening: the backdrop shows
    poly(big, handle, 90);
    cv::resize(big, texture_, cv::Size(1000, 700), 0, 0, cv::INTER_AREA);
    cv::resize(alpha, alpha_, cv::Size(1000, 700), 0, 0, cv::INTER_AREA);
    // Texels are 1 mm = ~0.37 image px at 3.1 m and are point-sampled by the remap; a blur of
    // 0.8 texel (= sigma of a 1-px box, 0.29 px) stands in for the pixel's area integration.
    cv::GaussianBlur(texture_, texture_, cv::Size(0, 0), 0.8);
    cv::GaussianBlur(alpha_, alpha_, cv::Size(0, 0), 0.8);
    auto add = [&](const std::vector<cv::Point>& pts, int count) {
      for (int i = 0; i < count; ++i)
        mf_model_.push_back(Vec3(pts[i].x * 1e-3 - 0.5, pts[i].y * 1e-3 - 0.35, 0.0));
    };
    add(outer, 4);
    add(inner, 4);
    add(handle, 2);
  }

  cv::Mat renderView(int v, const RigidTransform& pose) {
    const PinholeCamera& cam = v == 0 ? rig_.left : rig_.right;
    const RigidTransform to_cam = v == 0 ? rig_.right_to_left * pose : pose;
    const Vec3 n = to_cam.R.col(2), o = to_cam.t;
    const Mat3 Rt = to_cam.R.transpose();
    cv::Mat mapx(cam.height, cam.width, CV_32F), mapy(cam.height, cam.width, CV_32F);
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x) {
        const cv::Vec3d rr = rays_[v].at<cv::Vec3d>(y, x);
        const Vec3 r(rr[0], rr[1], rr[2]);
        const Vec3 m = Rt * (n.dot(o) / n.dot(r) * r - o);
        // Texel centres: texel (i, j) covers [i, i+1) mm.
        mapx.at<float>(y, x) = static_cast<float>((m.x() + 0.5) * 1e3 - 0.5);
        mapy.at<float>(y, x) = static_cast<float>((m.y() + 0.35) * 1e3 - 0.5);
      }
    cv::Mat panel, a;
    cv::remap(texture_, panel, mapx, mapy, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::remap(alpha_, a, mapx, mapy, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::Mat img = panel.mul(a) + backdrop_.mul(1.0 - a);
    return finish(img);
  }

  cv::Mat finish(cv::Mat img) {
    if (blur_sigma > 0) cv::GaussianBlur(img, img, cv::Size(0, 0), blur_sigma);
    cv::Mat noise(img.size(), CV_32F);
    cv::theRNG().state = rng_();
    cv::randn(noise, 0.0, noise_sigma);
    img += noise;
    cv::Mat out;
    img.convertTo(out, CV_8U);
    return out;
  }

  std::mt19937 rng_;
  StereoRig rig_;
  cv::Mat texture_, alpha_, backdrop_;
  cv::Mat rays_[2];
  std::vector<Vec3> mf_model_;
};

}  // namespace pm::test
