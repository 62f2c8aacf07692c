#pragma once
// The standard normal CDF Phi(z) and density phi(z) from a table (OUR ADDITION, for speed): the
// silhouette fit's blurred-edge model (silhouette_corner_refinement.h) evaluates both at every
// pixel of every Levenberg-Marquardt step, and std::erfc + std::exp were ~40 % of a fender
// re-initialization (perf, bench_setup BM_ReinitializationFender).
//
// Nodes every 1/64 over [-8, 8] hold Phi and phi; between nodes both are cubic Hermite
// interpolants (Phi' = phi, phi' = -z phi, so the nodes' slopes are exact). Hermite's remainder
// h^4 / 384 max|f''''| with h = 1/64 bounds the error by 0.55 * 1.6e-10 for Phi (Phi'''' =
// (3z - z^3) phi) and 1.2 * 1.6e-10 for phi (phi'''' = (z^4 - 6z^2 + 3) phi); outside [-8, 8]
// Phi is 0 or 1 and phi 0 (Phi(-8) = 6.2e-16, phi(8) = 5.1e-15). kNormalTableMaxError states the
// bound the unit test checks against std::erfc / std::exp: a fit's grey level is contrast x Phi,
// so 1e-9 is ~1e-7 grey levels at 100 levels of contrast, a million times below the pixel noise.

#include <array>
#include <cmath>

namespace pm {

inline constexpr double kNormalTableMaxError = 1e-9;

struct NormalCdfPdf {
  double cdf;  // Phi(z)
  double pdf;  // phi(z)
};

class NormalTable {
 public:
  static constexpr double kRange = 8.0;  // |z| beyond: Phi 0 or 1, phi 0
  static constexpr int kPerUnit = 64;    // nodes per unit of z (h = 1/64)
  static constexpr int kNodes = static_cast<int>(2 * kRange * kPerUnit) + 1;

  static const NormalTable& instance();

  // Phi(z); NaN stays NaN.
  double cdf(double z) const {
    double t;
    const int k = locate(z, &t);
    if (k < 0) return z != z ? z : (z > 0.0 ? 1.0 : 0.0);
    const Node* a = &nodes_[static_cast<size_t>(k)];
    const double h = 1.0 / kPerUnit, u = 1.0 - t;
    const double h00 = (1.0 + 2.0 * t) * u * u, h01 = t * t * (3.0 - 2.0 * t);
    const double h10 = t * u * u * h, h11 = -t * t * u * h;
    return h00 * a[0].cdf + h01 * a[1].cdf + h10 * a[0].pdf + h11 * a[1].pdf;
  }

  // Phi(z) and phi(z) from one lookup; NaN stays NaN.
  NormalCdfPdf cdfPdf(double z) const {
    double t;
    const int k = locate(z, &t);
    if (k < 0) return {z != z ? z : (z > 0.0 ? 1.0 : 0.0), z != z ? z : 0.0};
    const Node* a = &nodes_[static_cast<size_t>(k)];
    const double z0 = nodeZ(k), z1 = nodeZ(k + 1);
    const double h = 1.0 / kPerUnit, u = 1.0 - t;
    const double h00 = (1.0 + 2.0 * t) * u * u, h01 = t * t * (3.0 - 2.0 * t);
    const double h10 = t * u * u * h, h11 = -t * t * u * h;
    return {h00 * a[0].cdf + h01 * a[1].cdf + h10 * a[0].pdf + h11 * a[1].pdf,
            h00 * a[0].pdf + h01 * a[1].pdf - h10 * z0 * a[0].pdf - h11 * z1 * a[1].pdf};
  }

 private:
  struct Node {
    double cdf, pdf;  // 16 bytes a node: the table (16 kB) stays in the L1 cache
  };
  NormalTable();
  static double nodeZ(int k) { return static_cast<double>(k) / kPerUnit - kRange; }
  // The node left of z and z's fraction t of the way to the next; -1 outside the table (or NaN).
  static int locate(double z, double* t) {
    const double x = (z + kRange) * kPerUnit;
    if (!(x >= 0.0 && x < kNodes - 1)) return -1;
    const int k = static_cast<int>(x);
    *t = x - k;
    return k;
  }
  std::array<Node, kNodes> nodes_;
};

}  // namespace pm
