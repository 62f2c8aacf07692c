// fitRigidConsensus with a prior motion (rigid_consensus.h): matches searched around a motion's
// predictions must be able to confirm that motion when they hold no stereo triple and each
// view's matches alone make an ill-posed PnP (a few MFs hidden in each view).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "engine/station/default_rigs.h"
#include "engine/tracking/rigid_consensus.h"

namespace pm {
namespace {

struct Scene {
  StereoRig rig = defaultSspmeRig();
  Points3 X;  // the set-up's MFs: a 0.9 x 0.5 m door-like layout 3.1 m in front of CamR
  RigidTransform truth;
  Scene() {
    const double xy[10][2] = {{-0.40, -0.20}, {0.40, -0.22}, {0.40, 0.20}, {-0.40, 0.22}, {-0.30, -0.12},
                              {0.30, -0.13}, {0.30, 0.12}, {-0.30, 0.13}, {-0.10, 0.24}, {0.12, 0.24}};
    X.resize(3, 10);
    for (int i = 0; i < 10; ++i) X.col(i) = Vec3(xy[i][0], xy[i][1], 3.1 + 0.02 * (i % 3));
    // theta_Y = 15 deg about the cloud's centre and a 3 cm shift: a turned arrival.
    const Vec3 c = X.rowwise().mean();
    const Mat3 R = Eigen::AngleAxisd(15.0 * 3.14159265358979 / 180.0, Vec3::UnitY()).toRotationMatrix();
    truth = {R, c - R * c + Vec3(0.03, -0.01, 0.02)};
  }
  // Matches: the truth's projection plus a fixed +-0.4 px pattern (the ZNCC match's error), valid
  // only where listed.
  StereoMfMatches matches(const std::vector<int>& left, const std::vector<int>& right) const {
    StereoMfMatches m;
    projectMotion(rig, X, truth, m.left, m.right);
    m.valid_left.assign(10, false);
    m.valid_right.assign(10, false);
    for (int i : left) { m.valid_left[i] = true; m.left[i] += Vec2(i % 2 ? 0.4 : -0.4, i % 3 ? 0.3 : -0.3); }
    for (int i : right) { m.valid_right[i] = true; m.right[i] += Vec2(i % 2 ? -0.4 : 0.4, i % 3 ? -0.3 : 0.3); }
    return m;
  }
};

double degreesBetween(const RigidTransform& a, const RigidTransform& b) {
  return rotationAngle(a.R * b.R.transpose()) * 180.0 / 3.14159265358979;
}

TEST(RigidConsensus, APriorMotionTheMatchesAgreeWithIsKeptWithoutAStereoTriple) {
  const Scene s;
  // Only MFs 8 and 9 matched in both views (no triple) and 3 in each view, fewer than PnP's
  // minimum of 4: the matches alone give no hypothesis (checked below), the prior is all there is.
  const StereoMfMatches m = s.matches({3, 8, 9}, {0, 8, 9});
  // The prior: the motion a previous search round found, 1 deg (about the moved cloud's centre)
  // and 5 mm off the truth: its predictions are up to ~3 px off, within the 6 px inlier distance.
  const Vec3 c = s.truth.applyAll(s.X).rowwise().mean();
  const Mat3 dR = Eigen::AngleAxisd(1.0 * 3.14159265358979 / 180.0, Vec3::UnitX()).toRotationMatrix();
  const RigidTransform prior{dR * s.truth.R, dR * (s.truth.t - c) + c + Vec3(0.005, 0.0, 0.0)};
  const RigidConsensusParams p{.min_inliers = 6};  // the 6 matches there are
  EXPECT_FALSE(fitRigidConsensus(s.rig, s.X, m, p).found);
  const RigidConsensus rc = fitRigidConsensus(s.rig, s.X, m, p, {prior});
  ASSERT_TRUE(rc.found);
  EXPECT_EQ(rc.inliers, 6);  // every match supports it
  // The matches err by 0.5 px; the refined motion predicts every MF, matched or not, within
  // three times that (its rotation alone is not pinned to better than ~1 deg by 10 matches on a
  // nearly flat cloud 3 m away: rotation trades with translation, the predictions do not move).
  std::vector<Vec2> l, r, tl, tr;
  projectMotion(s.rig, s.X, rc.motion, l, r);
  projectMotion(s.rig, s.X, s.truth, tl, tr);
  for (int i = 0; i < 10; ++i) {
    EXPECT_LT((l[i] - tl[i]).norm(), 1.5) << "CamL MF " << i;  // matched or not: every prediction
    EXPECT_LT((r[i] - tr[i]).norm(), 1.5) << "CamR MF " << i;
  }
}

// A prior that the matches do not support must not win over the matches' own hypotheses.
TEST(RigidConsensus, APriorTheMatchesContradictLosesToTheirOwnMotion) {
  const Scene s;
  const StereoMfMatches m = s.matches({0, 1, 2, 3, 4, 5, 6, 7, 8, 9}, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9});
  RigidTransform wrong = s.truth;
  wrong.R = Eigen::AngleAxisd(10.0 * 3.14159265358979 / 180.0, Vec3::UnitY()).toRotationMatrix() * wrong.R;
  const RigidConsensus rc = fitRigidConsensus(s.rig, s.X, m, RigidConsensusParams{}, {wrong});
  ASSERT_TRUE(rc.found);
  EXPECT_EQ(rc.inliers, 20);
  EXPECT_LT(degreesBetween(rc.motion, s.truth), 0.5);
}

}  // namespace
}  // namespace pm
