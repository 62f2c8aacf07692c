// The tabulated standard normal CDF and density (normal_table.h) against std::erfc / std::exp
// over the range the silhouette fit uses: z = d / s with |d| up to the fit disk's radius plus the
// window (~20 px) and s >= SilhouetteCornerOptions::min_blur_px = 0.3 px, so |z| <= ~70.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <gtest/gtest.h>

#include "engine/tracking/normal_table.h"

namespace {

double exactCdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }
double exactPdf(double z) { return std::exp(-0.5 * z * z) / std::sqrt(2.0 * M_PI); }

TEST(NormalTable, ErrorBelowTheStatedBoundOverTheFitsRange) {
  const pm::NormalTable& t = pm::NormalTable::instance();
  double max_cdf = 0.0, max_pdf = 0.0, max_cdf_alone = 0.0;
  // Steps of 1/4099 (prime): every table interval is hit at many fractions, never only at nodes.
  const double step = 1.0 / 4099.0;
  for (double z = -80.0; z <= 80.0; z += step) {
    const pm::NormalCdfPdf v = t.cdfPdf(z);
    max_cdf = std::max(max_cdf, std::abs(v.cdf - exactCdf(z)));
    max_pdf = std::max(max_pdf, std::abs(v.pdf - exactPdf(z)));
    max_cdf_alone = std::max(max_cdf_alone, std::abs(t.cdf(z) - exactCdf(z)));
  }
  EXPECT_LE(max_cdf, pm::kNormalTableMaxError);
  EXPECT_LE(max_pdf, pm::kNormalTableMaxError);
  EXPECT_LE(max_cdf_alone, pm::kNormalTableMaxError);
  // The Hermite remainder (normal_table.h) predicts ~9e-11 and ~2e-10: an error far above it means
  // a wrong basis or wrong node slopes even if the bound above still held.
  EXPECT_LE(max_cdf, 2e-10);
  EXPECT_LE(max_pdf, 4e-10);
  std::printf("max |error|: cdf %.3g, pdf %.3g\n", max_cdf, max_pdf);
}

TEST(NormalTable, NodesAreExactAndTheCdfIsMonotone) {
  const pm::NormalTable& t = pm::NormalTable::instance();
  double prev = -1.0;
  // Every node inside the table (the last one, z = 8, is already the tail: Phi 1, phi 0).
  for (int k = 0; k + 1 < pm::NormalTable::kNodes; ++k) {
    const double z = static_cast<double>(k) / pm::NormalTable::kPerUnit - pm::NormalTable::kRange;
    EXPECT_NEAR(t.cdf(z), exactCdf(z), 1e-15) << z;
    EXPECT_NEAR(t.cdfPdf(z).pdf, exactPdf(z), 1e-15) << z;
  }
  for (double z = -9.0; z <= 9.0; z += 1.0 / 1000.0) {
    const double c = t.cdf(z);
    EXPECT_GE(c, prev - 1e-15) << z;  // rounding near Phi = 1 only
    prev = c;
  }
}

TEST(NormalTable, TailsInfinitiesAndNaN) {
  const pm::NormalTable& t = pm::NormalTable::instance();
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(t.cdf(-inf), 0.0);
  EXPECT_EQ(t.cdf(inf), 1.0);
  EXPECT_EQ(t.cdfPdf(inf).pdf, 0.0);
  EXPECT_EQ(t.cdf(1e300), 1.0);
  EXPECT_EQ(t.cdf(-1e300), 0.0);
  // NaN propagates, so the fit's finiteness checks still see a broken parameter.
  EXPECT_TRUE(std::isnan(t.cdf(nan)));
  EXPECT_TRUE(std::isnan(t.cdfPdf(nan).cdf));
  EXPECT_TRUE(std::isnan(t.cdfPdf(nan).pdf));
}

}  // namespace
