#include "engine/sim/station_layout.h"

#include <algorithm>
#include <cmath>

namespace pm::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;

Object box(int id, const Vec3& centre, const Vec3& half, float albedo, Texture tex = Texture::Noise,
           float amp = 0.15f, float scale = 0.2f, Category cat = Category::Background) {
  Object o;
  o.shape = Shape::Box;
  o.category = cat;
  o.id = id;
  o.pose.t = centre;
  o.half = half.cast<float>();
  o.material.albedo = albedo;
  o.material.texture = tex;
  o.material.texture_amplitude = amp;
  o.material.texture_scale = scale;
  return o;
}

// An ellipsoid (or a box) stretched between a and b.
Object limb(int id, Shape shape, const Vec3& a, const Vec3& b, double r_x, double r_y, float albedo,
            Category cat) {
  Object o;
  o.shape = shape;
  o.category = cat;
  o.id = id;
  const Vec3 axis = b - a;
  o.pose.t = 0.5 * (a + b);
  o.pose.R = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), axis.normalized()).toRotationMatrix();
  o.half = Vec3(r_x, r_y, 0.5 * axis.norm() + (shape == Shape::Ellipsoid ? 0.3 * r_x : 0.0)).cast<float>();
  o.material.albedo = albedo;
  o.material.texture = Texture::Noise;
  o.material.texture_amplitude = 0.12f;
  o.material.texture_scale = 0.05f;
  o.material.specular = 0.05f;
  o.material.shininess = 6.0f;
  return o;
}

Object sphere(int id, const Vec3& c, double r, float albedo, Category cat) {
  Object o;
  o.shape = Shape::Ellipsoid;
  o.category = cat;
  o.id = id;
  o.pose.t = c;
  o.half = V3::Constant(static_cast<float>(r));
  o.material.albedo = albedo;
  o.material.specular = 0.1f;
  o.material.shininess = 10.0f;
  return o;
}

double smoothstep(double a, double b, double x) {
  const double t = std::clamp((x - a) / (b - a), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

}  // namespace

std::vector<Object> stationBackground(double k) {
  std::vector<Object> o;
  int id = 1000;
  const double floor_y = kFloorY * std::min(1.0, k + 0.3);
  // Back wall (concrete-like), floor, and a darker skirting band.
  o.push_back(box(id++, {0, -1.0, 6.0 * k + 0.1}, {6, 3.0, 0.05}, 0.42f, Texture::Noise, 0.25f, 0.35f));
  o.push_back(box(id++, {0, floor_y + 0.05, 3.0 * k}, {6, 0.05, 3.2 * k + 0.2}, 0.30f, Texture::Noise, 0.3f, 0.25f));
  o.push_back(box(id++, {0, floor_y - 0.25, 6.0 * k}, {6, 0.25, 0.04}, 0.32f, Texture::Uniform));
  // Shelving behind the line: uprights, shelves and boxes of different greys.
  for (int i = 0; i < 5; ++i) {
    const double x = -2.2 + 1.1 * i;
    o.push_back(box(id++, {x, floor_y - 1.1, 5.0 * k}, {0.03, 1.1, 0.3 * k + 0.02}, 0.33f, Texture::Uniform));
  }
  for (int s = 0; s < 4; ++s) {
    const double y = floor_y - 0.35 - 0.55 * s;
    o.push_back(box(id++, {0, y, 5.0 * k}, {2.25, 0.02, 0.3 * k + 0.02}, 0.35f, Texture::Uniform));
    for (int b = 0; b < 7; ++b) {
      const uint64_t h = hashKey(0xB0C5ull, static_cast<uint64_t>(s), static_cast<uint64_t>(b));
      const double w = 0.15 + 0.2 * uniform01(h), hh = 0.12 + 0.25 * uniform01(h + 1);
      const double x = -2.1 + 0.62 * b + 0.2 * uniform01(h + 2);
      const float alb = static_cast<float>(0.3 + 0.22 * uniform01(h + 3));
      o.push_back(box(id++, {x, y - 0.02 - hh / 2, 5.0 * k - 0.05}, {w / 2, hh / 2, 0.18 * k}, alb,
                      Texture::Noise, 0.2f, 0.06f));
    }
  }
  // Pillars and a cable duct.
  o.push_back(box(id++, {-1.6, -0.5, 4.2 * k}, {0.12, 2.0, 0.12}, 0.5f, Texture::Stripes, 0.2f, 0.5f));
  o.push_back(box(id++, {1.7, -0.5, 4.4 * k}, {0.12, 2.0, 0.12}, 0.48f, Texture::Stripes, 0.2f, 0.5f));
  o.push_back(box(id++, {0, -1.05 * k, 4.6 * k}, {4.0, 0.04, 0.04}, 0.3f, Texture::Uniform));
  if (k > 0.8) {
    // Conveyor rail under the panels and its legs.
    o.push_back(box(id++, {0, 0.47, 3.25}, {3.0, 0.03, 0.08}, 0.34f, Texture::Uniform));
    for (int i = 0; i < 4; ++i)
      o.push_back(box(id++, {-1.5 + 1.0 * i, 0.5 * (0.5 + kFloorY), 3.25}, {0.025, 0.5 * (kFloorY - 0.5), 0.025},
                      0.3f, Texture::Uniform));
  }
  return o;
}

double ConveyorProfile::duration() const {
  if (speed * ramp >= kTravel) return 2.0 * std::sqrt(kTravel * ramp / speed);  // never reaches full speed
  return kTravel / speed + ramp;
}

double ConveyorProfile::travelAt(double t) const {
  const double T = duration();
  t = std::clamp(t, 0.0, T);
  const double tr = std::min(ramp, T / 2);
  const double a = tr > 0 ? speed / ramp : 0;
  const double vmax = tr > 0 ? a * tr : speed;
  if (tr <= 0) return std::min(kTravel, speed * t);
  if (t < tr) return 0.5 * a * t * t;
  if (t > T - tr) return kTravel - 0.5 * a * (T - t) * (T - t);
  return 0.5 * a * tr * tr + vmax * (t - tr);
}

double ConveyorProfile::timeAt(double s) const {
  double lo = 0, hi = duration();
  for (int i = 0; i < 80; ++i) {
    const double m = 0.5 * (lo + hi);
    (travelAt(m) < s ? lo : hi) = m;
  }
  return 0.5 * (lo + hi);
}

RigidTransform initPanelPose() {
  // Slightly pitched (top edge 3 deg towards the cameras), as a panel hangs on a sled.
  return {Eigen::AngleAxisd(-3 * kDeg, Vec3::UnitX()).toRotationMatrix(), Vec3(0.0, -0.02, kLineDepth)};
}

RigidTransform panelPoseAt(const ScenarioParameters& p, double s) {
  const RigidTransform init = initPanelPose();
  const double d = s - kInitTravel;
  const double a = p.angle_deg * kDeg, c = p.curve_deg * kDeg;
  // Heading of the line at s: sled angle plus the curve's turn so far (zero at the init position).
  const double heading = a + c * d / kTravel;
  Vec3 along;
  if (std::fabs(c) < 1e-9) {
    along = d * Vec3(std::cos(a), 0, -std::sin(a));
  } else {
    const double rho = kTravel / c;  // radius of the curve
    const double p0 = a, p1 = heading;
    along = rho * Vec3(std::sin(p1) - std::sin(p0), 0, std::cos(p1) - std::cos(p0));
  }
  const Mat3 turn = Eigen::AngleAxisd(heading, Vec3::UnitY()).toRotationMatrix();
  const Mat3 arrival = Eigen::AngleAxisd(p.yaw_deg * kDeg, Vec3::UnitY()).toRotationMatrix();
  RigidTransform pose;
  pose.R = turn * init.R * arrival;  // yaw about the panel's own Y axis, then the sled heading
  pose.t = init.t + Vec3(0, 0, p.offset_z_cm / 100.0) + along;
  return pose;
}

RobotArm stationRobot() {
  RobotArm r;
  Mat3 R;
  R.col(0) = Vec3(-1, 0, 0);   // base X towards the line
  R.col(2) = Vec3(0, -1, 0);   // base Z up
  R.col(1) = R.col(2).cross(R.col(0));
  r.base_to_camR = {R, Vec3(0.95, kFloorY, 2.7)};
  return r;
}

std::vector<Object> RobotArm::objectsAt(double phase, Vec3* tcp_out) const {
  const Vec3 base = base_to_camR.t;
  const Vec3 shoulder = base + Vec3(0, -0.75, 0);
  const Vec3 park(0.85, -0.45, 2.55), a(0.40, -0.08, 2.72), b(-0.32, -0.02, 2.76);
  // Parked, reach in, sweep across the panel and back, withdraw.
  Vec3 tcp = park;
  auto lerp = [](const Vec3& x, const Vec3& y, double t) { return Vec3(x + (y - x) * t); };
  if (phase > 0.2 && phase <= 0.32) tcp = lerp(park, a, smoothstep(0.2, 0.32, phase));
  else if (phase > 0.32 && phase <= 0.55) tcp = lerp(a, b, smoothstep(0.32, 0.55, phase));
  else if (phase > 0.55 && phase <= 0.7) tcp = lerp(b, a, smoothstep(0.55, 0.7, phase));
  else if (phase > 0.7 && phase <= 0.8) tcp = lerp(a, park, smoothstep(0.7, 0.8, phase));
  if (tcp_out) *tcp_out = tcp;
  const Vec3 wrist = tcp + Vec3(0, -0.18, 0);  // the tool points down
  // Two-link inverse kinematics in the vertical plane through the shoulder and the wrist, elbow up.
  const double L1 = 0.85, L2 = 0.80;
  Vec3 horiz = wrist - shoulder;
  horiz.y() = 0;
  const double rr = horiz.norm();
  horiz /= std::max(rr, 1e-9);
  const double up = shoulder.y() - wrist.y();
  const double D = std::clamp(std::hypot(rr, up), 0.1, L1 + L2 - 1e-6);
  const double alpha = std::acos(std::clamp((L1 * L1 + D * D - L2 * L2) / (2 * L1 * D), -1.0, 1.0));
  const double phi = std::atan2(up, rr) + alpha;
  const Vec3 elbow = shoulder + L1 * (std::cos(phi) * horiz + std::sin(phi) * Vec3(0, -1, 0));
  const float paint = 0.55f;
  std::vector<Object> o;
  int id = 500;
  auto add = [&](Object x) {
    x.material.specular = 0.25f;
    x.material.shininess = 20.0f;
    x.material.texture = Texture::Uniform;
    o.push_back(x);
  };
  add(limb(id++, Shape::Box, base, shoulder, 0.14, 0.14, 0.35f, Category::Occluder));
  add(sphere(id++, shoulder, 0.13, paint, Category::Occluder));
  add(limb(id++, Shape::Box, shoulder, elbow, 0.085, 0.10, paint, Category::Occluder));
  add(sphere(id++, elbow, 0.095, paint, Category::Occluder));
  add(limb(id++, Shape::Box, elbow, wrist, 0.065, 0.07, paint, Category::Occluder));
  add(sphere(id++, wrist, 0.065, 0.3f, Category::Occluder));
  add(limb(id++, Shape::Box, wrist, tcp, 0.025, 0.025, 0.2f, Category::Occluder));
  return o;
}

std::vector<Walker> makeWalkers(int count, double duration, double fps, uint64_t seed) {
  SeededStream rng(seed, 0xBEEFull);
  std::vector<Walker> out;
  const int frames = std::max(1, static_cast<int>(std::floor(duration * fps)) + 1);
  for (int i = 0; i < count; ++i) {
    Walker w;
    w.id = 700 + 20 * i;
    w.depth = rng.uniform(1.7, 2.5);
    w.speed = rng.uniform(0.9, 1.4) * (rng.uniform() < 0.5 ? -1 : 1);
    // Cross in front of the panel exactly at a frame time, spread over the sequence, so that
    // even at 0.5 Hz somebody is caught in front of the panel.
    const int k = std::clamp(static_cast<int>(std::lround((i + 1.0) / (count + 1.0) * (frames - 1) +
                                                           rng.uniform(-0.15, 0.15) * frames)),
                             0, frames - 1);
    w.cross_time = k / fps;
    w.cross_x = rng.uniform(-0.35, 0.35);
    w.height = rng.uniform(1.6, 1.9);
    w.shirt = static_cast<float>(rng.uniform(0.15, 0.75));
    w.trousers = static_cast<float>(rng.uniform(0.1, 0.45));
    out.push_back(w);
  }
  return out;
}

std::vector<Object> walkerObjects(const Walker& w, double t) {
  const double x = w.cross_x + w.speed * (t - w.cross_time);
  if (std::fabs(x) > 4.0) return {};
  const double dir = w.speed >= 0 ? 1.0 : -1.0;
  const double s = w.height / 1.75;
  const double phase = 2 * M_PI * (x / (1.4 * s));  // one stride cycle per 1.4 m
  const Vec3 fwd(dir, 0, 0), up(0, -1, 0), side(0, 0, 1);
  const double hip_y = kFloorY - 0.92 * s;
  const Vec3 hip(x, hip_y, w.depth);
  std::vector<Object> o;
  int id = w.id;
  const Category c = Category::Occluder;
  o.push_back(limb(id++, Shape::Ellipsoid, hip + 0.05 * s * up, hip + 0.55 * s * up, 0.17 * s, 0.11 * s, w.shirt, c));
  o.push_back(sphere(id++, hip + 0.74 * s * up, 0.105 * s, 0.55f, c));
  for (int side_sign : {-1, 1}) {
    const double swing = 0.45 * std::sin(phase + (side_sign > 0 ? 0 : M_PI));
    const Vec3 h = hip + side_sign * 0.09 * s * side;
    const Vec3 knee = h + 0.46 * s * (std::cos(swing) * -up + std::sin(swing) * fwd);
    const double bend = 0.35 * std::max(0.0, -std::sin(phase + (side_sign > 0 ? 0 : M_PI) - 0.6));
    const Vec3 foot = knee + 0.46 * s * (std::cos(swing - bend) * -up + std::sin(swing - bend) * fwd);
    o.push_back(limb(id++, Shape::Ellipsoid, h, knee, 0.075 * s, 0.075 * s, w.trousers, c));
    o.push_back(limb(id++, Shape::Ellipsoid, knee, foot, 0.055 * s, 0.055 * s, w.trousers, c));
    const Vec3 sh = hip + 0.5 * s * up + side_sign * 0.2 * s * side;
    const double arm = -0.8 * swing;
    const Vec3 elbow = sh + 0.3 * s * (std::cos(arm) * -up + std::sin(arm) * fwd);
    const Vec3 hand = elbow + 0.28 * s * (std::cos(arm + 0.3) * -up + std::sin(arm + 0.3) * fwd);
    o.push_back(limb(id++, Shape::Ellipsoid, sh, elbow, 0.05 * s, 0.05 * s, w.shirt, c));
    o.push_back(limb(id++, Shape::Ellipsoid, elbow, hand, 0.04 * s, 0.04 * s, 0.5f, c));
  }
  return o;
}

}  // namespace pm::sim
