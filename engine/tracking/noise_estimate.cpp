#include "engine/tracking/noise_estimate.h"

#include <algorithm>
#include <cstdlib>
#include <vector>

namespace pm {

double estimateNoiseSigma(const cv::Mat& grey) {
  if (grey.type() != CV_8UC1 || grey.cols < 3 || grey.rows < 3) return 0.0;
  std::vector<float> v;
  v.reserve(static_cast<size_t>(grey.cols - 2) * static_cast<size_t>(grey.rows - 2));
  for (int y = 1; y + 1 < grey.rows; ++y) {
    const uchar* a = grey.ptr<uchar>(y - 1);
    const uchar* b = grey.ptr<uchar>(y);
    const uchar* c = grey.ptr<uchar>(y + 1);
    for (int x = 1; x + 1 < grey.cols; ++x) {
      const int l = a[x - 1] - 2 * a[x] + a[x + 1] - 2 * b[x - 1] + 4 * b[x] - 2 * b[x + 1] + c[x - 1] -
                    2 * c[x] + c[x + 1];
      v.push_back(static_cast<float>(std::abs(l)));
    }
  }
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return 1.4826 * static_cast<double>(*mid) / 6.0;
}

}  // namespace pm
