#include "engine/calib/sls_link_accuracy.h"

#include <cmath>
#include <string>

namespace pm::calib {

Expected<SlsLinkAccuracy> slsLinkAccuracy(const RigidTransform& Q, const Points3& sls, const Points3& camR,
                                          const SlsLinkTruth& truth) {
  const long n = truth.mf_sls_left.cols();
  if (truth.mf_camR.cols() != n)
    return makeError("SLS link truth: " + std::to_string(n) + " SLS MFs but " + std::to_string(truth.mf_camR.cols()) +
                     " CamR MFs");
  if (!truth.mf_sls_left.allFinite() || !truth.mf_camR.allFinite())
    return makeError("SLS link truth: an MF is not finite");
  if (sls.cols() != n || camR.cols() != n)
    return makeError("SLS link accuracy: " + std::to_string(sls.cols()) + " measured SLS MFs and " +
                     std::to_string(camR.cols()) + " SSPME MFs for " + std::to_string(n) + " true MFs");
  // An MF left out of the link (NaN in either measured cloud) is left out of every measure.
  Points3 s = sls, c = camR, ts = truth.mf_sls_left;
  for (long i = 0; i < n; ++i)
    if (!s.col(i).allFinite() || !c.col(i).allFinite()) {
      s.col(i).setConstant(std::nan(""));
      c.col(i).setConstant(std::nan(""));
      ts.col(i).setConstant(std::nan(""));
    }
  const RigidTransform& Qt = truth.sls_left_to_camR;
  SlsLinkAccuracy a;
  a.transferred = axisErrors<3>(Q.applyAll(s), truth.mf_camR);
  a.link_at_mfs = axisErrors<3>(Q.applyAll(ts), truth.mf_camR);
  a.sls_mfs = axisErrors<3>(Qt.applyAll(s), Qt.applyAll(ts));
  a.sspme_mfs = axisErrors<3>(c, truth.mf_camR);
  a.fit_residual = axisErrors<3>(Q.applyAll(s), c);
  return a;
}

}  // namespace pm::calib
