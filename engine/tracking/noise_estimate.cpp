#include "engine/tracking/noise_estimate.h"

#include <cstdlib>
#include <vector>

namespace pm {

double estimateNoiseSigma(const cv::Mat& grey) {
  if (grey.type() != CV_8UC1 || grey.cols < 3 || grey.rows < 3) return 0.0;
  // |I * M| is an integer in [0, 16 * 255]: a histogram gives its median, interpolated within the
  // median's integer bin (the median of grouped data). The plain integer median moves in steps
  // of 1.4826 / 6 = 0.25 grey levels at sigma 2 (8 -> 1.98, 9 -> 2.22), a 12 % step.
  std::vector<int> hist(16 * 255 + 1, 0);
  for (int y = 1; y + 1 < grey.rows; ++y) {
    const uchar* a = grey.ptr<uchar>(y - 1);
    const uchar* b = grey.ptr<uchar>(y);
    const uchar* c = grey.ptr<uchar>(y + 1);
    for (int x = 1; x + 1 < grey.cols; ++x) {
      const int l = a[x - 1] - 2 * a[x] + a[x + 1] - 2 * b[x - 1] + 4 * b[x] - 2 * b[x + 1] + c[x - 1] -
                    2 * c[x] + c[x + 1];
      ++hist[static_cast<size_t>(std::abs(l))];
    }
  }
  const double half = 0.5 * static_cast<double>(grey.cols - 2) * static_cast<double>(grey.rows - 2);
  double below = 0.0;
  for (size_t k = 0; k < hist.size(); ++k) {
    if (below + hist[k] >= half) {
      // Bin k covers [k - 0.5, k + 0.5) (bin 0: [0, 0.5), |l| >= 0).
      const double lo = k == 0 ? 0.0 : static_cast<double>(k) - 0.5, width = k == 0 ? 0.5 : 1.0;
      const double median = lo + width * (half - below) / static_cast<double>(hist[k]);
      return 1.4826 * median / 6.0;
    }
    below += hist[k];
  }
  return 0.0;
}

}  // namespace pm
