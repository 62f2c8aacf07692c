// The arrival rule's closest-approach prediction (ArrivalTrajectory) on synthetic MF offsets that
// have what the simulator's door-all arrival has: a steady conveyor velocity, an MF pattern
// foreshortened differently in the two views (so the worst MF's minimum is where the two views'
// worst MFs cross), integer ZNCC peaks with noise, look-alike matches 23 px off, and an occluder
// hiding most MFs around the closest approach. Acceptance (issue 5): detection within one frame of
// the closest approach, at any frame rate from 0.5 to 30 Hz.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "engine/station/default_rigs.h"
#include "engine/tracking/arrival_trajectory.h"
#include "engine/tracking/mf_pattern_pose.h"

namespace pm {
namespace {

struct Scene {
  std::vector<Vec2> init[2];  // MF init positions per view
  Vec2 start[2];              // panel offset at t = 0, px
  Vec2 velocity[2];           // px/s
  Eigen::Matrix2d A[2];       // affine change of the MF pattern
  Vec2 offset(int v, size_t i, double t) const {
    Vec2 mean = Vec2::Zero();
    for (const Vec2& x : init[v]) mean += x;
    mean /= double(init[v].size());
    return start[v] + velocity[v] * t + A[v] * (init[v][i] - mean);
  }
  double worst(double t) const {
    double w = 0.0;
    for (int v = 0; v < 2; ++v)
      for (size_t i = 0; i < init[v].size(); ++i) w = std::max(w, offset(v, i, t).norm());
    return w;
  }
};

// door-all-like: 0.55 px per 0.1 s, CamL 10 px ahead of CamR, 4% foreshortening in x.
Scene doorAllLike() {
  Scene s;
  const double xs[10] = {180, 260, 330, 420, 480, 200, 300, 390, 450, 350};
  const double ys[10] = {120, 110, 150, 130, 160, 300, 320, 280, 310, 220};
  for (int v = 0; v < 2; ++v)
    for (int i = 0; i < 10; ++i) s.init[v].emplace_back(xs[i] + (v ? -40 : 0), ys[i]);
  s.start[0] = Vec2(-100.0, -2.7);
  s.start[1] = Vec2(-110.0, -2.6);
  s.velocity[0] = s.velocity[1] = Vec2(5.5, 0.05);
  s.A[0] << -0.045, 0.0, 0.0, 0.01;
  s.A[1] << -0.035, 0.0, 0.0, 0.01;
  return s;
}

struct Firing {
  int fired = -1, closest = -1;
};

Firing run(const Scene& s, double fps, unsigned seed) {
  ArrivalTrajectory traj(s.init[0], s.init[1]);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double period = 1.0 / fps, t_end = 40.0;
  const int frames = int(t_end * fps);
  Firing r;
  double best = 1e9;
  for (int k = 0; k < frames; ++k) {
    const double t = k * period;
    if (s.worst(t) < best) best = s.worst(t), r.closest = k;
  }
  for (int k = 0; k < frames && r.fired < 0; ++k) {
    const double t = k * period;
    // Occluder over most MFs for 0.6 s just before the closest approach (door-all: frames 184-188).
    const double t_min = r.closest * period;
    const bool occluded = t > t_min - 0.7 && t < t_min - 0.1;
    std::vector<Vec2> off[2];
    std::vector<char> matched[2];
    bool present = !occluded;
    for (int v = 0; v < 2; ++v) {
      int inside = 0;
      for (size_t i = 0; i < s.init[v].size(); ++i) {
        Vec2 d = s.offset(v, i, t);
        const bool in_window = std::abs(d.x()) < 32 && std::abs(d.y()) < 32;
        // A look-alike 23 px off diagonally for one MF in five frames, and whenever the true place
        // is outside the window.
        if (!in_window || u01(rng) < 0.2 * (i % 3 == 0)) d += Vec2(23.0, (i % 2 ? 23.0 : -23.0));
        d += Vec2(noise(rng), noise(rng));
        off[v].emplace_back(std::round(d.x()), std::round(d.y()));
        const bool m = std::abs(off[v].back().x()) < 32 && std::abs(off[v].back().y()) < 32;
        matched[v].push_back(m);
        inside += in_window;
      }
      present = present && inside >= 5;
    }
    if (present) traj.add(t, off[0], matched[0], off[1], matched[1]);
    const ClosestApproach a = traj.predict(t);
    // ArrivalDetector's rule: the frame nearest the predicted minimum (or past it), seen by most MFs.
    if (present && k > 0 && atClosestApproach(a, t, period, ArrivalTrajectoryOptions{})) r.fired = k;
  }
  return r;
}

TEST(ArrivalTrajectory, FiresWithinOneFrameOfTheClosestApproachAtAnyFrameRate) {
  const Scene s = doorAllLike();
  for (double fps : {0.5, 1.0, 2.0, 5.0, 10.0, 15.0, 30.0})
    for (unsigned seed : {1u, 2u, 3u}) {
      const Firing r = run(s, fps, seed);
      ASSERT_GE(r.fired, 0) << fps << " Hz, seed " << seed;
      // At the closest approach itself the occluder has just left; the first frame after it
      // where most MFs are seen is the one the rule may fire in.
      EXPECT_LE(std::abs(r.fired - r.closest), 1) << fps << " Hz, seed " << seed << ": fired at frame " << r.fired
                                                  << ", closest approach at frame " << r.closest;
    }
}

TEST(ArrivalTrajectory, PredictsTheWorstMfAtTheClosestApproach) {
  const Scene s = doorAllLike();
  ArrivalTrajectory traj(s.init[0], s.init[1]);
  // Exact offsets over the approach (10 Hz, 6 s before the minimum).
  double t_min = 0.0, best = 1e9;
  for (double t = 0.0; t < 40.0; t += 0.001)
    if (s.worst(t) < best) best = s.worst(t), t_min = t;
  for (double t = t_min - 8.0; t < t_min - 2.0; t += 0.1) {
    std::vector<Vec2> off[2];
    std::vector<char> m[2];
    for (int v = 0; v < 2; ++v)
      for (size_t i = 0; i < 10; ++i) off[v].push_back(s.offset(v, i, t)), m[v].push_back(1);
    traj.add(t, off[0], m[0], off[1], m[1]);
  }
  const ClosestApproach a = traj.predict(t_min - 2.0);
  ASSERT_TRUE(a.valid);
  // Exact data: the model is the generator, so only the search tolerance remains.
  EXPECT_NEAR(a.t, t_min, 0.01);
  EXPECT_NEAR(a.worst_px, best, 0.01);
  EXPECT_NEAR(a.now_px, s.worst(t_min - 2.0), 0.01);
}

TEST(ArrivalTrajectory, NoPredictionWithoutMeasuredMotion) {
  const Scene s = doorAllLike();
  ArrivalTrajectory traj(s.init[0], s.init[1]);
  // A standing panel: integer offsets jitter by a pixel, the velocity is noise.
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> jitter(-1, 1);
  for (int k = 0; k < 30; ++k) {
    std::vector<Vec2> off[2];
    std::vector<char> m[2];
    for (int v = 0; v < 2; ++v)
      for (size_t i = 0; i < 10; ++i) off[v].emplace_back(-20 + jitter(rng), jitter(rng)), m[v].push_back(1);
    traj.add(k * 0.1, off[0], m[0], off[1], m[1]);
    EXPECT_FALSE(traj.predict(k * 0.1).valid) << "frame " << k;
  }
}

// A curved panel (a fender-like MF set whose depth grows quadratically across it) seen by the
// station's rig, arriving turned by yaw_deg about its centroid and shifted dz towards the
// cameras, on a conveyor along CamR's X at 1.5 cm/s that passes the init position at t = 20 s.
struct TurnedCurvedArrival {
  StereoRig rig = defaultSspmeRig();
  std::vector<Vec3> mf;  // init, CamR, metres
  Vec3 centroid = Vec3::Zero();
  Mat3 turn = Mat3::Identity();
  double dz = 0.0;
  explicit TurnedCurvedArrival(double yaw_deg, double dz_m) : dz(dz_m) {
    const double xs[10] = {-0.30, -0.12, 0.05, 0.22, 0.30, -0.25, -0.05, 0.12, 0.26, 0.0};
    const double ys[10] = {-0.12, -0.14, -0.10, -0.13, 0.05, 0.12, 0.14, 0.11, 0.13, 0.0};
    for (int i = 0; i < 10; ++i) mf.emplace_back(xs[i], ys[i], 3.1 + 0.9 * xs[i] * xs[i]);  // 8 cm deep at the ends
    for (const Vec3& x : mf) centroid += x;
    centroid /= 10.0;
    turn = Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Vec3::UnitY()).toRotationMatrix();
  }
  Vec3 at(size_t i, double t) const {
    return turn * (mf[i] - centroid) + centroid + Vec3(0.015 * (t - 20.0), 0.0, -dz);
  }
  Vec2 project(int v, const Vec3& x) const {
    return v == 0 ? rig.left.project(rig.right_to_left.apply(x)) : rig.right.project(x);
  }
  std::vector<Vec2> init(int v) const {
    std::vector<Vec2> out;
    for (const Vec3& x : mf) out.push_back(project(v, x));
    return out;
  }
  Vec2 offset(int v, size_t i, double t) const { return project(v, at(i, t)) - project(v, mf[i]); }
  PatternView pattern(int v) const {
    std::vector<Vec3> pts;
    for (const Vec3& x : mf) pts.push_back(v == 0 ? rig.right_to_left.apply(x) : x);
    return makePatternView(v == 0 ? rig.left : rig.right, pts);
  }
  double worst(double t) const {
    double w = 0.0;
    for (int v = 0; v < 2; ++v)
      for (size_t i = 0; i < mf.size(); ++i) w = std::max(w, offset(v, i, t).norm());
    return w;
  }
};

// The rigid motion of the 3D MFs reproduces the projected offsets of a 30 deg, 40 cm nearer arrival
// from the init pose as the start (the corner of the thesis' re-initialization range, 4.2.2).
TEST(MfPatternPose, FitsATurnedAndNearerCurvedPanel) {
  const TurnedCurvedArrival s(30.0, 0.40);
  for (int v = 0; v < 2; ++v) {
    std::vector<Vec2> d;
    for (size_t i = 0; i < s.mf.size(); ++i) d.push_back(s.offset(v, i, 18.0));
    Vec2 mean = Vec2::Zero();
    for (const Vec2& x : d) mean += x;
    const PatternPose p = fitPatternPose(s.pattern(v), d, std::vector<char>(d.size(), 1), mean / double(d.size()));
    ASSERT_TRUE(p.ok) << "view " << v;
    double worst = 0.0;
    for (size_t i = 0; i < d.size(); ++i) worst = std::max(worst, (p.offsets[i] - d[i]).norm());
    EXPECT_LT(worst, 0.01) << "view " << v;  // exact data: only the solver's tolerance remains
    EXPECT_NEAR(p.rotationDeg(), 30.0, 0.1) << "view " << v;
    EXPECT_NEAR(p.translation.z(), -0.40, 0.005) << "view " << v;
  }
}

// Integer ZNCC peaks of that kind of arrival (15 deg, 20 cm nearer: the simulator's turned fender)
// at 0.5 Hz. An affine image motion is not the curved, turned pattern's: few MFs agree within
// 2 px and the closest approach is mispredicted; the rigid consensus keeps (nearly) every MF and
// predicts the closest approach to a fraction of the 2 s frame period.
TEST(ArrivalTrajectory, RigidConsensusKeepsTheMfsOfATurnedCurvedPanel) {
  const TurnedCurvedArrival s(15.0, 0.20);
  double t_min = 0.0, best = 1e9;
  for (double t = 10.0; t < 30.0; t += 0.001)
    if (s.worst(t) < best) best = s.worst(t), t_min = t;
  ArrivalTrajectory rigid(s.init(0), s.init(1), {}, s.pattern(0), s.pattern(1));
  ArrivalTrajectory affine(s.init(0), s.init(1));
  int rigid_inliers = 10, affine_inliers = 0;
  for (double t = t_min - 6.0; t <= t_min + 0.01; t += 2.0) {
    std::vector<Vec2> off[2];
    std::vector<char> m[2];
    for (int v = 0; v < 2; ++v)
      for (size_t i = 0; i < s.mf.size(); ++i) {
        const Vec2 o = s.offset(v, i, t);
        off[v].emplace_back(std::round(o.x()), std::round(o.y()));
        m[v].push_back(1);
      }
    const FrameConsensus r = rigid.add(t, off[0], m[0], off[1], m[1]);
    const FrameConsensus a = affine.add(t, off[0], m[0], off[1], m[1]);
    rigid_inliers = std::min({rigid_inliers, r.inliers[0], r.inliers[1]});
    affine_inliers = std::max({affine_inliers, a.inliers[0], a.inliers[1]});
    EXPECT_TRUE(r.rigid[0] && r.rigid[1]) << "t " << t;
  }
  EXPECT_GE(rigid_inliers, 9);
  EXPECT_LE(affine_inliers, 6) << "the affine consensus holds this pattern: the test no longer shows the rigid one";
  const ClosestApproach a = rigid.predict(t_min);
  ASSERT_TRUE(a.valid);
  EXPECT_NEAR(a.t, t_min, 0.25);  // an eighth of the frame period
  EXPECT_NEAR(a.worst_px, best, 1.0);
  std::printf("turned curved panel: closest approach %.2f s (%.1f px); rigid %.2f s (%.1f px), inliers >= %d; affine "
              "inliers <= %d\n", t_min, best, a.t, a.worst_px, rigid_inliers, affine_inliers);
}

}  // namespace
}  // namespace pm
