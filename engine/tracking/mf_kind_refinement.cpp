#include "engine/tracking/mf_kind_refinement.h"

#include <sstream>

namespace pm {

KindRefinement refineByKind(MfKind kind, const cv::Mat& grey, const cv::Mat& background, const Vec2& start,
                            const Vec2* corner, double window_half_px, double noise_sigma,
                            const HoleCentreOptions& hole, const SilhouetteCornerOptions& silhouette,
                            const SilhouetteCornerResult* guide) {
  KindRefinement out{false, start, {}, SilhouetteCornerResult{start}};
  std::ostringstream s;
  if (kind == MfKind::Hole) {
    const HoleCentreResult r = refineHoleCentre(grey, start, window_half_px, noise_sigma, hole);
    out.refined = r.status == HoleCentreStatus::Refined;
    if (out.refined) {
      out.point = r.centre;
      s << "round hole: centre moved " << (r.centre - start).norm() << " px, radius " << r.radius_px << " px";
    } else {
      s << "round hole fit " << holeCentreStatusName(r.status);
    }
  } else if (kind == MfKind::Silhouette) {
    if (background.empty() || background.size() != grey.size()) {
      out.detail = "silhouette fit: no background frame of the image's size";
      return out;
    }
    if (guide && guide->status != SilhouetteCornerStatus::Refined) guide = nullptr;
    const SilhouetteCornerResult r = refineSilhouetteCorner(grey, background, corner ? *corner : start, window_half_px,
                                                            noise_sigma, silhouette, corner != nullptr, guide, false);
    out.silhouette = r;
    out.refined = r.status == SilhouetteCornerStatus::Refined;
    if (out.refined) {
      out.point = r.vertex;
      s << "silhouette vertex moved " << (r.vertex - start).norm() << " px" << (guide ? " (edges seeded)" : "") << ": angle " << r.angle_deg
        << " deg, residual " << r.residual_sigma << " sigma_n, std " << r.vertex_std_px << " px";
    } else {
      s << "silhouette fit " << silhouetteCornerStatusName(r.status);
    }
  }
  out.detail = s.str();
  return out;
}

SilhouetteCornerResult movedSetupEdges(const SilhouetteEdges& edges, const Mat3& H, const Vec2& init_px) {
  SilhouetteCornerResult out;
  if (!(edges.blur_px > 0.0)) return out;
  const Eigen::Vector3d x = H * init_px.homogeneous();
  if (std::abs(x.z()) < 1e-12) return out;
  const Vec2 y = x.head<2>() / x.z();
  Eigen::Matrix2d J;
  J << H(0, 0) - y.x() * H(2, 0), H(0, 1) - y.x() * H(2, 1), H(1, 0) - y.y() * H(2, 0), H(1, 1) - y.y() * H(2, 1);
  J /= x.z();
  if (!(std::abs(J.determinant()) > 1e-12)) return out;
  const Eigen::Matrix2d Jit = J.inverse().transpose();
  for (int k = 0; k < 2; ++k) {
    const Vec2 n = Jit * Vec2(std::cos(edges.normal_rad[k]), std::sin(edges.normal_rad[k]));
    out.normal_rad[k] = std::atan2(n.y(), n.x());
  }
  out.blur_px = edges.blur_px;
  out.status = SilhouetteCornerStatus::Refined;
  return out;
}

}  // namespace pm
