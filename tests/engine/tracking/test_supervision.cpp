// Coarse and fine supervision and VNC on controlled inputs (thesis 5.4.1, 5.4.2.2).
#include <algorithm>

#include <gtest/gtest.h>

#include "engine/geometry/epipolar.h"
#include "engine/tracking/coarse_supervisor.h"
#include "engine/tracking/fine_supervisor.h"
#include "engine/tracking/stereo_measurement.h"
#include "engine/tracking/vnc_matcher.h"
#include "synthetic_scene.h"

namespace pm {
namespace {

std::vector<Vec2> grid() {
  return {{100, 100}, {220, 105}, {330, 98}, {110, 230}, {240, 240}, {350, 220}, {160, 330}};
}

std::vector<Vec2> moved(const std::vector<Vec2>& p, const Vec2& d) {
  std::vector<Vec2> out = p;
  for (auto& v : out) v += d;
  return out;
}

CoarseViewInput input(const std::vector<Vec2>& prev, const std::vector<Vec2>& tracked,
                      const TopologyBuffers& t) {
  CoarseViewInput in;
  in.previous = prev;
  in.tracked = tracked;
  in.ok.assign(prev.size(), true);
  in.topology = &t;
  return in;
}

TEST(CoarseSupervision, CorrectsWrongFlowsAndReplenishesLostMfs) {
  const auto prev = grid();
  const TopologyBuffers T = buildTopologyBuffers(prev);
  const Vec2 flow(6.3, -1.2);
  auto tracked = moved(prev, flow);
  tracked[2] += Vec2(9, 4);   // dragged by an occluder
  tracked[5] += Vec2(-3, 0);  // beyond the 2 px flow tolerance
  CoarseViewInput L = input(prev, tracked, T), R = input(prev, moved(prev, flow), T);
  L.ok[4] = false;            // lost by LK (residual gate)
  const CoarseOutcome out = superviseCoarse(L, R, CoarseSupervisionOptions{});
  const CoarseViewOutcome& l = out.view[0];
  ASSERT_TRUE(l.has_winner);
  EXPECT_EQ(l.corrected, 2);
  EXPECT_EQ(l.replenished, 1);
  for (size_t i = 0; i < prev.size(); ++i)
    EXPECT_LT((l.positions[i] - (prev[i] + flow)).norm(), 1e-9) << "MF " << i;
  EXPECT_FALSE(l.measured[2]);
  EXPECT_FALSE(l.measured[4]);
  EXPECT_TRUE(l.measured[0]);
  int corrected_events = 0;
  for (const auto& e : out.events)
    if (e.kind == "coarse_corrected" && e.view == View::Left) ++corrected_events;
  EXPECT_EQ(corrected_events, 2);
}

TEST(CoarseSupervision, KeepsSmallDisagreementsWithinTwoPixels) {
  const auto prev = grid();
  const TopologyBuffers T = buildTopologyBuffers(prev);
  auto tracked = moved(prev, Vec2(4, 0));
  tracked[3] += Vec2(1.5, -1.5);  // inside +-2 px: LK's result stands
  CoarseViewInput L = input(prev, tracked, T), R = input(prev, moved(prev, Vec2(4, 0)), T);
  const CoarseOutcome out = superviseCoarse(L, R, {});
  EXPECT_EQ(out.view[0].corrected, 0);
  EXPECT_EQ(out.view[0].positions[3], tracked[3]);
}

TEST(CoarseSupervision, CarriesTheWinnersFlowToTheOtherView) {
  const auto prev = grid();
  const TopologyBuffers T = buildTopologyBuffers(prev);
  const Vec2 flow(5, 1);
  // Left: every flow disagrees with every other (no pair passes test 3).
  std::vector<Vec2> chaos = prev;
  for (size_t i = 0; i < chaos.size(); ++i) chaos[i] += Vec2(10.0 * double(i), -7.0 * double(i % 3));
  CoarseViewInput L = input(prev, chaos, T), R = input(prev, moved(prev, flow), T);
  const CoarseOutcome out = superviseCoarse(L, R, {});
  EXPECT_FALSE(out.view[0].has_winner);
  EXPECT_TRUE(out.view[0].cross_view);
  EXPECT_TRUE(out.view[1].has_winner);
  for (size_t i = 1; i < prev.size(); ++i)
    EXPECT_LT((out.view[0].positions[i] - (prev[i] + flow)).norm(), 1e-9) << "MF " << i;
}

TEST(CoarseSupervision, FallsBackToThePreviousMotionWithoutAnyWinner) {
  const auto prev = grid();
  const TopologyBuffers T = buildTopologyBuffers(prev);
  CoarseViewInput L = input(prev, prev, T), R = input(prev, prev, T);
  L.ok.assign(prev.size(), false);
  R.ok.assign(prev.size(), false);
  L.predicted = moved(prev, Vec2(3, 0));
  R.predicted = moved(prev, Vec2(2.5, 0));
  const CoarseOutcome out = superviseCoarse(L, R, {});
  EXPECT_TRUE(out.view[0].previous_motion);
  EXPECT_TRUE(out.view[1].previous_motion);
  EXPECT_EQ(out.view[0].positions, L.predicted);
  EXPECT_EQ(out.view[1].positions, R.predicted);
}

// The thesis's first-found rule against most-support: a pair dragged together by an occluder
// passes the three tests; with most_support the majority's pair wins.
TEST(CoarseSupervision, MostSupportPrefersTheMajorityOverAnOccludedPair) {
  const auto prev = grid();
  const TopologyBuffers T = buildTopologyBuffers(prev);
  auto tracked = moved(prev, Vec2(4, 0));
  tracked[0] += Vec2(20, 0);  // MFs 0 and 1 ride on the occluder together
  tracked[1] += Vec2(20, 0);
  CoarseViewInput L = input(prev, tracked, T), R = input(prev, moved(prev, Vec2(4, 0)), T);
  CoarseSupervisionOptions first;
  first.most_support = false;
  EXPECT_EQ(superviseCoarse(L, R, first).view[0].winner_i, 0);  // the thesis's rule is fooled
  const CoarseOutcome out = superviseCoarse(L, R, {});
  EXPECT_NE(out.view[0].winner_i, 0);
  EXPECT_LT((out.view[0].positions[0] - (prev[0] + Vec2(4, 0))).norm(), 1e-9);
}

Points3 cloud() {
  Points3 p(3, 8);
  p << -0.3, 0.1, 0.35, -0.25, 0.05, 0.3, -0.1, 0.2,  //
      -0.2, -0.22, -0.15, 0.1, 0.12, 0.15, 0.25, -0.05,  //
      3.1, 3.12, 3.08, 3.15, 3.1, 3.05, 3.11, 3.09;
  return p;
}

FineReference reference(const Points3& c) {
  auto r = makeFineReference(c, cv::Mat(), cv::Mat(), {}, {});
  EXPECT_TRUE(r.ok());
  return *r;
}

TEST(FineSupervision, ResidualsVanishUnderRigidMotionAndFlagADisplacedMf) {
  const Points3 ref = cloud();
  const FineReference R = reference(ref);
  RigidTransform m;
  m.R = Eigen::AngleAxisd(0.2, Vec3(0.1, 1, 0.05).normalized()).toRotationMatrix();
  m.t = Vec3(0.25, -0.02, 0.1);
  Points3 cur = m.applyAll(ref);
  auto r0 = displacementResiduals(R, cur);
  ASSERT_TRUE(r0.ok());
  for (double v : *r0) EXPECT_LT(v, 1e-9);
  cur(2, 3) += 0.015;  // 15 mm in depth (0.8 px of disparity): ~0.07 in S_N (scale ~ sqrt2/0.28 m)
  auto r1 = displacementResiduals(R, cur);
  ASSERT_TRUE(r1.ok());
  EXPECT_GT((*r1)[3], 0.02);
  // The normalization couples the MFs (centroid, scale, rotation all move a little), so a
  // neighbour may cross T_delta too, but the displaced MF stands out and >= 3 stay good.
  int drifted = 0;
  for (double v : *r1) drifted += v > 0.02;
  EXPECT_EQ(std::max_element(r1->begin(), r1->end()) - r1->begin(), 3);
  EXPECT_LE(drifted, int(r1->size()) - 3);
}

TEST(FineSupervision, CardinalityAndCollinearityTest) {
  Points3 ref = cloud();
  const FineReference R = reference(ref);
  FineSupervisionOptions o;
  EXPECT_TRUE(passesCardinalityAndCollinearity(R, {0, 2, 6}, o));
  EXPECT_FALSE(passesCardinalityAndCollinearity(R, {0, 2}, o));
  // Three nearly collinear MFs have less area than 1.5 A_min of a set that contains them.
  Points3 line = ref;
  line.col(1) = 0.5 * (ref.col(0) + ref.col(2)) + Vec3(0, 1e-4, 0);
  const FineReference L = reference(line);
  EXPECT_FALSE(passesCardinalityAndCollinearity(L, {0, 1, 2}, o));
}

// Two rendered frames of the synthetic scene, the reference from the first, and the second's
// MFs with MF 6 pushed off in CamL by `push`, supervised with `o`.
struct DriftedMfCase {
  test::SyntheticScene scene{5};
  test::SceneFrame f0 = scene.render(test::SyntheticScene::poseAt(0));
  test::SceneFrame f1 = scene.render(test::SyntheticScene::poseAt(3), 3);
  MfSet set;
  std::vector<SupervisionEvent> events;
  FineOutcome run(const Vec2& push, const TrackingOptions& o) {
    const StereoRig& rig = scene.rig();
    const Mat3 F = rig.fundamental();
    StereoMeasurement m0 = measureStereo(rig, F, f0.mf_left, f0.mf_right, 2, TriangulationMethod::Linear);
    auto ref = makeFineReference(m0.mf_3d, f0.left, f0.right, m0.mf_left, m0.mf_right);
    EXPECT_TRUE(ref.ok());
    auto left = f1.mf_left;
    left[6] += push;
    StereoMeasurement m1 = measureStereo(rig, F, left, f1.mf_right, 2, TriangulationMethod::Linear);
    set = MfSet{m1.mf_left, m1.mf_right, m1.mf_3d, {}, {}};
    return superviseFine(rig, F, *ref, buildTopologyBuffers(f0.mf_left), buildTopologyBuffers(f0.mf_right),
                         f1.left, f1.right, o, set, events);
  }
};

// End to end on a rendered frame: one MF pushed 1 px off in CamL is re-projected back onto the
// rigid model by the fit on the others.
TEST(FineSupervision, ReprojectsADriftedMfOntoTheFittedModel) {
  DriftedMfCase c;
  TrackingOptions o;
  o.fine.reproject_all = false;  // the thesis rule: only the drifted MF moves
  o.fine.image_space_fit = false;  // and eq. 5.7 in S_N decides which
  const FineOutcome out = c.run(Vec2(1.0, 0), o);  // 1 px of disparity: ~19 mm of depth
  EXPECT_EQ(out.path, "fit") << out.residual[6];
  EXPECT_TRUE(out.drifted[6]);
  EXPECT_LT((c.set.mf_left[6] - c.f1.mf_left[6]).norm(), 0.3);
  EXPECT_LT((c.set.mf_right[6] - c.f1.mf_right[6]).norm(), 0.3);
  bool reprojected = false;
  for (const auto& e : c.events) reprojected |= e.kind == "fine_reprojected" && e.mf == 6;
  EXPECT_TRUE(reprojected);
}

// The image-space drift test (our default): an MF tracked 2.5 px off in CamL is the only one the
// fitted model misses by more than image_drift_px; the model puts it back, and the pose
// refined on the re-projection error puts the others within LK's noise of where they are.
TEST(FineSupervision, ImageSpaceFitFlagsOnlyTheDriftedMfAndReprojectsIt) {
  DriftedMfCase c;
  TrackingOptions o;
  ASSERT_TRUE(o.fine.image_space_fit);
  const FineOutcome out = c.run(Vec2(2.0, -1.5), o);
  EXPECT_EQ(out.path, "fit");
  for (size_t k = 0; k < out.drifted.size(); ++k) {
    EXPECT_EQ(out.drifted[k], k == 6) << "MF " << k << " residual " << out.residual[k] << " px";
    EXPECT_LT((c.set.mf_left[k] - c.f1.mf_left[k]).norm(), 0.3) << "MF " << k;
    EXPECT_LT((c.set.mf_right[k] - c.f1.mf_right[k]).norm(), 0.3) << "MF " << k;
  }
}

// Six of ten MFs wrong at once, four by 13-17 px in CamL and two by ~9 px in CamR (as after a
// re-initialization under a moving robot arm): the fit of all MFs is pulled so far that no 3 MFs
// agree with it; the consensus of MF triples finds the rigid pose of the four good ones and
// re-projects the others onto it.
TEST(FineSupervision, ConsensusFitRecoversFourMfsWrongAtOnce) {
  test::SyntheticScene scene(5);
  const StereoRig& rig = scene.rig();
  const Mat3 F = rig.fundamental();
  test::SceneFrame f0 = scene.render(test::SyntheticScene::poseAt(0));
  test::SceneFrame f1 = scene.render(test::SyntheticScene::poseAt(3), 3);
  StereoMeasurement m0 = measureStereo(rig, F, f0.mf_left, f0.mf_right, 2, TriangulationMethod::Linear);
  // The model is the set-up's cloud, measured with a click-refinement error of a few tenths of a
  // pixel (docs/estimator.md): its depth errors make every MF miss it slightly.
  {
    auto l0 = f0.mf_left, r0 = f0.mf_right;
    for (size_t k = 0; k < l0.size(); ++k) {
      l0[k] += Vec2(0.15 * std::sin(3.0 * k), 0.15 * std::cos(5.0 * k));
      r0[k] += Vec2(0.15 * std::cos(2.0 * k), 0.15 * std::sin(7.0 * k));
    }
    m0 = measureStereo(rig, F, l0, r0, 2, TriangulationMethod::Linear);
  }
  auto ref = makeFineReference(m0.mf_3d, f0.left, f0.right, m0.mf_left, m0.mf_right);
  ASSERT_TRUE(ref.ok());
  auto left = f1.mf_left;
  ASSERT_GE(left.size(), 10u);
  const std::vector<std::pair<int, Vec2>> wrong = {{0, Vec2(-45, 6)}, {3, Vec2(39, 0)}, {4, Vec2(-48, -9)}, {7, Vec2(51, 3)}};
  for (const auto& [k, d] : wrong) left[size_t(k)] += d;
  // and two more in CamR (replenished where the arm hid them), 9 px off: 4 good MFs remain.
  auto right = f1.mf_right;
  right[1] += Vec2(27, -6);
  right[5] += Vec2(-24, 12);
  auto run = [&](bool consensus, std::vector<Vec2>& out_left, std::vector<Vec2>& out_right) {
    StereoMeasurement m1 = measureStereo(rig, F, left, right, 2, TriangulationMethod::Linear);
    MfSet set{m1.mf_left, m1.mf_right, m1.mf_3d, std::vector<bool>(left.size(), true),
              std::vector<bool>(left.size(), true)};
    std::vector<SupervisionEvent> events;
    TrackingOptions o;
    o.fine.consensus_fit = consensus;
    const FineOutcome out = superviseFine(rig, F, *ref, buildTopologyBuffers(f0.mf_left),
                                          buildTopologyBuffers(f0.mf_right), f1.left, f1.right, o, set, events);
    out_left = set.mf_left;
    out_right = set.mf_right;
    return out;
  };
  std::vector<Vec2> l, r;
  const FineOutcome with = run(true, l, r);
  EXPECT_EQ(with.path, "fit");
  // Every MF ends on the fitted model: within the model's own error (its +-0.15 px set-up error
  // becomes up to ~0.9 px at the frame-3 pose through the depth of the triangulated cloud).
  for (size_t k = 0; k < l.size(); ++k) {
    EXPECT_LT((l[k] - f1.mf_left[k]).norm(), 1.0) << "MF " << k;
    EXPECT_LT((r[k] - f1.mf_right[k]).norm(), 1.0) << "MF " << k;
  }
  // Without the consensus the thesis path does not recover them.
  const FineOutcome without = run(false, l, r);
  double worst = 0.0;
  for (size_t k = 0; k < l.size(); ++k) worst = std::max({worst, (l[k] - f1.mf_left[k]).norm(), (r[k] - f1.mf_right[k]).norm()});
  // Printed, not asserted: on this synthetic scene the robust (Huber) refinement of the all-MF fit
  // also recovers; on door-robot seed 1 it did not (2D RMSE 7.5 px without, 1.5 px with).
  std::printf("without the consensus: path %s, worst MF %.2f px\n", without.path.c_str(), worst);
}

// Under an occluder only 2 MFs are measured in both views (fewer than the 3 the cardinality test
// needs) and 6 in one view; every other position is coarse supervision's extrapolation, the
// measured view's flow carried to the other view, which misses the disparity change of a panel
// that came 60 mm closer. Fitted on the measured views (fit_one_view_mfs), the pose keeps its
// depth; with both-view MFs only, the fit falls back to every MF, extrapolations included.
TEST(FineSupervision, OneViewMfsHoldTheDepthWhenFewAreMeasuredInBothViews) {
  test::SyntheticScene scene(5);
  const StereoRig& rig = scene.rig();
  const Mat3 F = rig.fundamental();
  const RigidTransform p0 = test::SyntheticScene::poseAt(0);
  RigidTransform p1 = test::SyntheticScene::poseAt(3);
  p1.t.z() -= 0.06;
  test::SceneFrame f0 = scene.render(p0), f1 = scene.render(p1, 3);
  StereoMeasurement m0 = measureStereo(rig, F, f0.mf_left, f0.mf_right, 2, TriangulationMethod::Linear);
  auto ref = makeFineReference(m0.mf_3d, f0.left, f0.right, m0.mf_left, m0.mf_right);
  ASSERT_TRUE(ref.ok());
  const size_t n = f1.mf_left.size();
  ASSERT_EQ(n, 10u);
  // Per MF: 3 = both views measured, 1 = CamL only, 2 = CamR only, 0 = neither.
  const int views[10] = {3, 1, 2, 0, 2, 1, 2, 0, 3, 1};
  std::vector<bool> ml(n), mr(n);
  std::vector<Vec2> left(n), right(n);
  const Vec2 winner_flow[2] = {f1.mf_left[0] - f0.mf_left[0], f1.mf_right[0] - f0.mf_right[0]};
  for (size_t k = 0; k < n; ++k) {
    ml[k] = views[k] & 1;
    mr[k] = views[k] & 2;
    // LK's error on a measured position: a deterministic +-0.1 px pattern.
    const Vec2 e(0.1 * std::sin(3.0 * double(k)), 0.1 * std::cos(5.0 * double(k)));
    const Vec2 flow_l = f1.mf_left[k] - f0.mf_left[k], flow_r = f1.mf_right[k] - f0.mf_right[k];
    left[k] = ml[k] ? Vec2(f1.mf_left[k] + e) : Vec2(f0.mf_left[k] + (mr[k] ? flow_r : winner_flow[1]));
    right[k] = mr[k] ? Vec2(f1.mf_right[k] - e) : Vec2(f0.mf_right[k] + (ml[k] ? flow_l : winner_flow[0]));
  }
  const RigidTransform truth = p1 * p0.inverse();  // reference (frame 0) -> current
  const Vec3 centre = m0.mf_3d.rowwise().mean();
  auto depthError = [&](bool one_view) {
    StereoMeasurement m1 = measureStereo(rig, F, left, right, 2, TriangulationMethod::Linear);
    MfSet set{m1.mf_left, m1.mf_right, m1.mf_3d, ml, mr};
    TrackingOptions o;
    o.fine.fit_one_view_mfs = one_view;
    std::vector<SupervisionEvent> events;
    const FineOutcome out = superviseFine(rig, F, *ref, buildTopologyBuffers(f0.mf_left),
                                          buildTopologyBuffers(f0.mf_right), f1.left, f1.right, o, set, events);
    EXPECT_TRUE(out.reference_to_current.has_value()) << out.path;
    if (!out.reference_to_current) return 1.0;
    return std::abs(out.reference_to_current->apply(centre).z() - truth.apply(centre).z());
  };
  // The depth rests on the disparities of MFs 0 and 8: +-0.1 px per view is at most 0.2 px of
  // disparity, ~3.8 mm at 3.1 m (Z^2 / (f B) = 18.8 mm per pixel); the one-view MFs pin the
  // rest of the pose.
  const double with = depthError(true);
  EXPECT_LT(with, 3.8e-3);
  // Without them the extrapolated disparities, ~3 px short of the 60 mm approach, pull it off.
  const double without = depthError(false);
  EXPECT_GT(without, 3.0 * with);
  std::printf("centroid depth error: %.2f mm with the one-view MFs, %.2f mm without\n", with * 1e3, without * 1e3);
}

TEST(Vnc, FindsTheMfWindowInTheSearchNeighbourhood) {
  test::SyntheticScene scene(6);
  test::SceneFrame f = scene.render(test::SyntheticScene::poseAt(0));
  // The same frame: an MF estimate 2 px off is pulled back to within a fraction of a pixel.
  const Vec2 truth = f.mf_left[0];
  const VncMatch m = matchVnc(f.left, truth, f.left, truth + Vec2(2, -1), VncOptions{});
  EXPECT_TRUE(m.found);
  EXPECT_GT(m.score, 0.95);
  EXPECT_LT((m.position - truth).norm(), 0.35);
  EXPECT_LE(m.hamming_after, m.hamming_before);
  // Against a flat patch nothing correlates: not found.
  cv::Mat flat(f.left.size(), CV_8U, cv::Scalar(100));
  EXPECT_FALSE(matchVnc(f.left, truth, flat, truth, VncOptions{}).found);
}

}  // namespace
}  // namespace pm
