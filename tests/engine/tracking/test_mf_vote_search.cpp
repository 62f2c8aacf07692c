// The per-MF vote search of re-initialization (mf_vote_search.h): its coarse-to-fine evaluation
// (every 2nd translation, then the best candidates refined) must find the alignment of the
// exhaustive search, and both must bring every MF within the per-MF local search's reach, over
// the corners and centre of the arrival range on the synthetic station of the set-up tests.

#include <algorithm>
#include <cstdio>

#include <gtest/gtest.h>

#include "engine/tracking/mf_vote_search.h"
#include "tests/engine/tracking/setup_scene.h"

namespace pm {
namespace {

double worstDistance(const Mat3& H, const std::vector<Vec2>& from, const std::vector<Vec2>& to) {
  double w = 0.0;
  for (size_t i = 0; i < from.size(); ++i)
    w = std::max(w, ((H * from[i].homogeneous()).hnormalized() - to[i]).norm());
  return w;
}

TEST(MfVoteSearch, CoarseToFineFindsTheExhaustiveAlignmentOverTheArrivalRange) {
  test::SetupScene scene;
  const auto init = scene.render(test::SetupScene::initPose());
  VoteSearchParams fine;  // the ReinitializationOptions defaults
  fine.coarse_stride = 1;
  const VoteSearchParams c2f;
  for (double theta : {-30.0, 0.0, 30.0})
    for (double dz : {-0.45, 0.0, 0.45}) {
      const auto cur = scene.render(test::SetupScene::arrivalPose(theta, dz, 0.03));
      const VoteSearchResult a = voteAlignment(init.left, cur.left, init.mf_left, c2f);
      const VoteSearchResult b = voteAlignment(init.left, cur.left, init.mf_left, fine);
      ASSERT_TRUE(a.found && b.found) << theta << " deg, " << dz << " m";
      const double ea = worstDistance(a.H, init.mf_left, cur.mf_left);
      const double eb = worstDistance(b.H, init.mf_left, cur.mf_left);
      std::vector<Vec2> pb;
      for (const auto& m : init.mf_left) pb.push_back((b.H * m.homogeneous()).hnormalized());
      const double ab = worstDistance(a.H, init.mf_left, pb);
      std::printf("vote theta %+5.1f dz %+5.2f: worst MF off by %.2f px (coarse to fine), %.2f px (exhaustive), "
                  "%.2f px apart; votes %.2f vs %.2f of %d\n", theta, dz, ea, eb, ab, a.votes, b.votes, a.voters);
      // The per-MF local search that follows covers +-12 px (local_radius_px).
      EXPECT_LE(ea, 12.0) << theta << " deg, " << dz << " m";
      // Same winner up to one lattice step of the search resolution (4 full-resolution px per
      // axis) and a neighbouring grid candidate's few-px change at the MFs' extremes.
      EXPECT_LE(ab, 8.0) << theta << " deg, " << dz << " m";
      // The refined peak is a full-lattice peak: it cannot score above the exhaustive maximum.
      EXPECT_LE(a.votes, b.votes + 1e-4) << theta << " deg, " << dz << " m";
    }
}

}  // namespace
}  // namespace pm
