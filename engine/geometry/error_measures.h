#pragma once
// Error measures of thesis Table 5.1: maximum absolute error and RMSE per axis.

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace pm {

template <int D>
struct AxisErrors {
  Eigen::Matrix<double, D, 1> max_abs = Eigen::Matrix<double, D, 1>::Zero();
  Eigen::Matrix<double, D, 1> rmse = Eigen::Matrix<double, D, 1>::Zero();
  double rmse_norm = 0.0;  // RMS of the Euclidean error
  double max_norm = 0.0;   // largest Euclidean error
  long count = 0;
};

// Columns of `estimate` and `truth` are matched points; columns with a NaN in either are skipped.
template <int D>
AxisErrors<D> axisErrors(const Eigen::Matrix<double, D, Eigen::Dynamic>& estimate,
                         const Eigen::Matrix<double, D, Eigen::Dynamic>& truth) {
  AxisErrors<D> e;
  Eigen::Matrix<double, D, 1> sum_sq = Eigen::Matrix<double, D, 1>::Zero();
  double sum_norm_sq = 0.0;
  const long n = std::min<long>(estimate.cols(), truth.cols());
  for (long i = 0; i < n; ++i) {
    const Eigen::Matrix<double, D, 1> d = estimate.col(i) - truth.col(i);
    if (!d.allFinite()) continue;
    e.max_abs = e.max_abs.cwiseMax(d.cwiseAbs());
    sum_sq += d.cwiseAbs2();
    sum_norm_sq += d.squaredNorm();
    e.max_norm = std::max(e.max_norm, d.norm());
    ++e.count;
  }
  if (e.count > 0) {
    e.rmse = (sum_sq / double(e.count)).cwiseSqrt();
    e.rmse_norm = std::sqrt(sum_norm_sq / double(e.count));
  }
  return e;
}

}  // namespace pm
