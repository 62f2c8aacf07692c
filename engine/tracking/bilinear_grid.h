#pragma once
// A square grid of bilinear samples of a grey image at unit spacing: every sample has the same
// sub-pixel fraction, so the four weights are computed once (the per-iteration window of the
// brightness-change refit and of the reference registration).

#include <cmath>

#include <opencv2/core.hpp>

namespace pm {

// out[j * side + i] = image(x + i, y + j), bilinear, for 0 <= i, j < side; CV_8UC1 image.
// False (out untouched) when the grid and its interpolation neighbours do not lie inside the
// image with a one-pixel margin on the far side.
inline bool sampleBilinearGrid(const cv::Mat& image, double x, double y, int side, double* out) {
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + side >= image.cols || y0 + side >= image.rows) return false;
  const double ax = x - x0, ay = y - y0;
  const double w00 = (1 - ax) * (1 - ay), w01 = ax * (1 - ay), w10 = (1 - ax) * ay, w11 = ax * ay;
  constexpr int kMaxSide = 63;
  if (side > kMaxSide) {
    for (int j = 0; j < side; ++j) {
      const uchar* r0 = image.ptr<uchar>(y0 + j) + x0;
      const uchar* r1 = image.ptr<uchar>(y0 + j + 1) + x0;
      double* row = out + j * side;
      for (int i = 0; i < side; ++i) row[i] = w00 * r0[i] + w01 * r0[i + 1] + w10 * r1[i] + w11 * r1[i + 1];
    }
    return true;
  }
  // Each source pixel converted to double once (it enters four samples), rows in turn: the same
  // products and sums as above, so the same values; half the time of the window fits.
  double rows[2][kMaxSide + 1];
  auto load = [&](int j, double* dst) {
    const uchar* r = image.ptr<uchar>(y0 + j) + x0;
    for (int i = 0; i <= side; ++i) dst[i] = r[i];
  };
  load(0, rows[0]);
  for (int j = 0; j < side; ++j) {
    const double* r0 = rows[j & 1];
    double* r1 = rows[(j + 1) & 1];
    load(j + 1, r1);
    double* row = out + j * side;
    for (int i = 0; i < side; ++i) row[i] = w00 * r0[i] + w01 * r0[i + 1] + w10 * r1[i] + w11 * r1[i + 1];
  }
  return true;
}

}  // namespace pm
