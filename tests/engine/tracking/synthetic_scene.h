#pragma once
// A small synthetic stereo sequence for tracker tests, independent of the station simulator:
// a flat panel (1.0 x 0.6 m) carrying low-contrast polygons (15-40 grey levels) whose corners are
// the MFs, seen by the default SSPME rig (with its distortion) at ~3.1 m, moved by known rigid
// motions, rendered with 0.7 px blur and sigma 2 noise, optionally crossed by an occluder.

#include <cmath>
#include <random>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/geometry/stereo_rig.h"
#include "engine/station/default_rigs.h"
#include "engine/tracking/stereo_measurement.h"

namespace pm::test {

struct SceneFrame {
  cv::Mat left, right;
  std::vector<Vec2> mf_left, mf_right;  // truth, image pixels
  Points3 mf_3d;                        // truth, CamR
  RigidTransform pose;                  // panel -> CamR
  std::vector<bool> hidden_left, hidden_right;
};

struct Occluder {
  bool enabled = false;
  // An image-space rectangle (grey, textured) sliding left to right over the MFs.
  int width_px = 120, height_px = 260;
  double start_x = 40.0, speed_px = 60.0;  // left edge at frame k: start_x + k * speed_px
  int top_y = 60;
};

class SyntheticScene {
 public:
  // `scale` > 1 gives the same optics at a higher resolution (2.175: 1392x1040, for benchmarks).
  explicit SyntheticScene(unsigned seed = 7, double scale = 1.0) : rng_(seed) {
    rig_ = defaultSspmeRig();
    for (PinholeCamera* c : {&rig_.left, &rig_.right}) {
      c->width = int(std::lround(c->width * scale));
      c->height = int(std::lround(c->height * scale));
      c->K.topRows<2>() *= scale;
    }
    makeTexture();
    makeBackdrop();
    // MFs: polygon corners, texture pixels (1 mm each).
    const int c[][2] = {{250, 150}, {650, 150}, {650, 380}, {250, 380},   // window
                        {720, 430}, {860, 430}, {860, 480}, {720, 480},   // handle
                        {120, 470}, {380, 520}};                          // triangle
    for (auto& p : c) mf_model_.push_back(Vec3(p[0] * 1e-3 - 0.5, p[1] * 1e-3 - 0.3, 0.0));
    precomputeRays();
  }

  const StereoRig& rig() const { return rig_; }
  int mfCount() const { return int(mf_model_.size()); }
  void setMfModel(const std::vector<Vec3>& m) { mf_model_ = m; }

  // The panel pose of frame k: translation along X by `step` m per frame plus a slow yaw.
  static RigidTransform poseAt(int k, double step = 0.015, double yaw_per_frame = 0.002) {
    RigidTransform p;
    p.R = Eigen::AngleAxisd(0.15 + yaw_per_frame * k, Vec3::UnitY()).toRotationMatrix() *
          Eigen::AngleAxisd(0.05, Vec3::UnitX()).toRotationMatrix();
    p.t = Vec3(-0.12 + step * k, 0.02, 3.1 + 0.002 * k);
    return p;
  }

  SceneFrame render(const RigidTransform& pose, int k = 0, const Occluder& occ = {},
                    double gain = 1.0) {
    SceneFrame f;
    f.pose = pose;
    f.mf_3d.resize(3, mfCount());
    for (int i = 0; i < mfCount(); ++i) {
      const Vec3 X = pose.apply(mf_model_[i]);
      f.mf_3d.col(i) = X;
      f.mf_left.push_back(projectLeft(rig_, X));
      f.mf_right.push_back(projectRight(rig_, X));
    }
    f.left = renderView(0, pose, k, occ, gain, f.mf_left, f.hidden_left);
    f.right = renderView(1, pose, k, occ, gain, f.mf_right, f.hidden_right);
    return f;
  }

 private:
  void makeTexture() {
    const int s = 4;  // drawn at 4x and reduced: anti-aliased edges
    cv::Mat big(600 * s, 1000 * s, CV_8U, cv::Scalar(118));
    auto poly = [&](std::vector<cv::Point> pts, int grey) {
      for (auto& p : pts) p *= s;
      cv::fillConvexPoly(big, pts, cv::Scalar(grey), cv::LINE_8);
    };
    poly({{250, 150}, {650, 150}, {650, 380}, {250, 380}}, 118 + 28);  // window, +28
    poly({{720, 430}, {860, 430}, {860, 480}, {720, 480}}, 118 - 22);  // handle, -22
    poly({{120, 470}, {380, 520}, {150, 560}}, 118 + 18);              // triangle, +18
    cv::resize(big, texture_, cv::Size(1000, 600), 0, 0, cv::INTER_AREA);
    texture_.convertTo(texture_, CV_32F);
    cv::GaussianBlur(texture_, texture_, cv::Size(0, 0), 1.2);  // texels are ~0.37 image px
  }

  void makeBackdrop() {
    cv::Mat noise(60, 80, CV_32F);
    cv::randu(noise, 50, 100);
    cv::resize(noise, backdrop_, cv::Size(rig_.left.width, rig_.left.height), 0, 0, cv::INTER_CUBIC);
  }

  void precomputeRays() {
    if (!rays_[0].empty()) return;
    for (int v = 0; v < 2; ++v) {
      const PinholeCamera& cam = v == 0 ? rig_.left : rig_.right;
      rays_[v].create(cam.height, cam.width, CV_64FC3);
      for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
          const Vec3 r = cam.ray(Vec2(x, y));
          rays_[v].at<cv::Vec3d>(y, x) = cv::Vec3d(r.x(), r.y(), r.z());
        }
    }
  }

  cv::Mat renderView(int v, const RigidTransform& pose, int k, const Occluder& occ, double gain,
                     const std::vector<Vec2>& mfs, std::vector<bool>& hidden) {
    const PinholeCamera& cam = v == 0 ? rig_.left : rig_.right;
    // Panel (model) frame -> this camera.
    RigidTransform to_cam = pose;
    if (v == 0) to_cam = rig_.right_to_left * pose;
    const Vec3 n = to_cam.R.col(2), o = to_cam.t;  // plane normal and a point, camera frame
    const Mat3 Rt = to_cam.R.transpose();
    cv::Mat mapx(cam.height, cam.width, CV_32F), mapy(cam.height, cam.width, CV_32F);
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x) {
        const cv::Vec3d rr = rays_[v].at<cv::Vec3d>(y, x);
        const Vec3 r(rr[0], rr[1], rr[2]);
        const double s = n.dot(o) / n.dot(r);
        const Vec3 m = Rt * (s * r - o);  // model coordinates on the plane
        mapx.at<float>(y, x) = float((m.x() + 0.5) * 1e3);
        mapy.at<float>(y, x) = float((m.y() + 0.3) * 1e3);
      }
    cv::Mat panel;
    cv::remap(texture_, panel, mapx, mapy, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(-1));
    cv::Mat img = backdrop_.clone();
    panel.copyTo(img, panel >= 0);
    img *= gain;
    hidden.assign(mfs.size(), false);
    if (occ.enabled) {
      const int x0 = int(occ.start_x + k * occ.speed_px) + (v == 0 ? 25 : 0);
      const cv::Rect r = cv::Rect(x0, occ.top_y, occ.width_px, occ.height_px) &
                         cv::Rect(0, 0, cam.width, cam.height);
      if (r.area() > 0) {
        cv::Mat stripes(r.size(), CV_32F);
        for (int y = 0; y < r.height; ++y)
          for (int x = 0; x < r.width; ++x)
            stripes.at<float>(y, x) = float(60 + 40 * (((x + y + k * 7) / 9) % 2));
        stripes.copyTo(img(r));
        for (size_t i = 0; i < mfs.size(); ++i)
          hidden[i] = r.contains(cv::Point(int(mfs[i].x()), int(mfs[i].y())));
      }
    }
    cv::GaussianBlur(img, img, cv::Size(0, 0), 0.7);
    cv::Mat noise(img.size(), CV_32F);
    cv::theRNG().state = rng_();
    cv::randn(noise, 0.0, 2.0);
    img += noise;
    cv::Mat out;
    img.convertTo(out, CV_8U);
    return out;
  }

  std::mt19937 rng_;
  StereoRig rig_;
  cv::Mat texture_, backdrop_;
  cv::Mat rays_[2];
  std::vector<Vec3> mf_model_;
};

}  // namespace pm::test
