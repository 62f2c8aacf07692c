#include "engine/station/default_rigs.h"

#include <cmath>

namespace pm {
namespace {

PinholeCamera camera(int w, int h, double f, double cx, double cy, std::vector<double> dist) {
  PinholeCamera c;
  c.width = w;
  c.height = h;
  c.K << f, 0, cx, 0, f * 1.0005, cy, 0, 0, 1;  // near-square pixels, as real sensors are
  c.distortion = std::move(dist);
  return c;
}

}  // namespace

StereoRig makeVergedRig(const PinholeCamera& left, const PinholeCamera& right, double baseline_m,
                        double convergence_m) {
  StereoRig rig;
  rig.left = left;
  rig.right = right;
  // CamL's optical axis, expressed in CamR, turns by `a` towards +X about Y.
  const double a = std::atan2(baseline_m, convergence_m);
  const Mat3 R_cam_left_in_right = Eigen::AngleAxisd(a, Vec3::UnitY()).toRotationMatrix();
  const Vec3 centre_left(-baseline_m, 0.0, 0.0);
  rig.right_to_left.R = R_cam_left_in_right.transpose();
  rig.right_to_left.t = -rig.right_to_left.R * centre_left;
  return rig;
}

StereoRig defaultSspmeRig() {
  const double f = 8.5e-3 / 7.4e-6;
  StereoRig rig = makeVergedRig(camera(640, 480, f, 321.7, 238.2, {-0.081, 0.142, 4e-4, -3e-4, 0}),
                                camera(640, 480, f * 1.003, 318.4, 241.5,
                                       {-0.076, 0.129, -2e-4, 5e-4, 0}),
                                0.445, 3.1);
  rig.name = "sspme";
  return rig;
}

StereoRig defaultSlsRig() {
  const double f = 12e-3 / 6.45e-6;
  StereoRig rig = makeVergedRig(camera(1392, 1040, f, 697.3, 518.9, {-0.102, 0.171, 1e-4, 2e-4, 0}),
                                camera(1392, 1040, f * 0.998, 694.1, 521.6,
                                       {-0.097, 0.158, -3e-4, 1e-4, 0}),
                                0.30, 1.4);
  rig.name = "sls";
  return rig;
}

}  // namespace pm
