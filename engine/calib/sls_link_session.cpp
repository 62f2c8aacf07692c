#include "engine/calib/sls_link_session.h"

#include <cmath>

namespace pm::calib {
namespace {

Points3 columns(const Points3& m, const std::vector<int>& idx) {
  Points3 out(3, long(idx.size()));
  for (size_t k = 0; k < idx.size(); ++k) out.col(long(k)) = m.col(idx[k]);
  return out;
}

// points_used of a fit on the subset -> MF indices.
SlsLinkResult toMfIndices(SlsLinkResult r, const std::vector<int>& idx) {
  for (int& u : r.points_used) u = idx[size_t(u)];
  return r;
}

}  // namespace

Expected<SlsLinkReport> runSlsLink(const cv::Mat& sls_left, const cv::Mat& sls_right,
                                   const std::vector<Vec2>& sls_clicks, const StereoRig& sls,
                                   const Points3& mf_camR,
                                   const SlsLinkSessionOptions& o) {
  const long n = long(sls_clicks.size());
  if (mf_camR.cols() != n)
    return makeError("SLS link: " + std::to_string(n) + " SLS MF clicks but " + std::to_string(mf_camR.cols()) +
                     " SSPME MFs");
  auto m = matchSlsMfs(sls_left, sls_right, sls_clicks, sls, o.matching);
  if (!m) return m.error();
  SlsLinkReport rep;
  rep.matches = *m;
  rep.mf_sls_left = Points3::Constant(3, n, std::nan(""));
  Points2 pl(2, n), pr(2, n);
  for (long i = 0; i < n; ++i) {
    pl.col(i) = m->left[size_t(i)];
    pr.col(i) = m->right[size_t(i)];
    if (m->matched[size_t(i)] && mf_camR.col(i).allFinite()) rep.mfs.push_back(int(i));
  }
  if (rep.mfs.size() < 3) {
    std::string why;
    for (long i = 0; i < n; ++i)
      if (!m->matched[size_t(i)]) why += "; MF " + std::to_string(i) + ": " + m->why_not[size_t(i)];
    return makeError("SLS link: only " + std::to_string(rep.mfs.size()) + " of " + std::to_string(n) +
                     " MFs matched in the SLS pair (3 needed)" + why);
  }
  Points2 sl(2, long(rep.mfs.size())), sr(2, long(rep.mfs.size()));
  for (size_t k = 0; k < rep.mfs.size(); ++k) {
    sl.col(long(k)) = pl.col(rep.mfs[k]);
    sr.col(long(k)) = pr.col(rep.mfs[k]);
  }
  auto cloud = triangulateSlsMfs(sls, sl, sr, o.link);
  if (!cloud) return cloud.error();
  for (size_t k = 0; k < rep.mfs.size(); ++k) rep.mf_sls_left.col(rep.mfs[k]) = cloud->col(long(k));
  const Points3 c = columns(mf_camR, rep.mfs);
  auto arun = estimateSlsLink(*cloud, c);
  if (!arun) return arun.error();
  auto three = estimateSlsLinkThreePoint(*cloud, c, o.link);
  if (!three) return three.error();
  rep.arun = toMfIndices(*arun, rep.mfs);
  rep.three_point = toMfIndices(*three, rep.mfs);
  return rep;
}

}  // namespace pm::calib
