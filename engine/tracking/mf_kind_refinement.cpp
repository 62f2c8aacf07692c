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
      s << "silhouette vertex moved " << (r.vertex - start).norm() << " px" << (guide ? " (seeded by the other view's edges)" : "") << ": angle " << r.angle_deg
        << " deg, residual " << r.residual_sigma << " sigma_n, std " << r.vertex_std_px << " px";
    } else {
      s << "silhouette fit " << silhouetteCornerStatusName(r.status);
    }
  }
  out.detail = s.str();
  return out;
}

}  // namespace pm
