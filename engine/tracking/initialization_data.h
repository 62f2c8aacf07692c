#pragma once
// What a panel type's set-up produces (thesis 4.2.1, 4.2.3, 4.2.4, 5.4.3.1) and what detection,
// re-initialization and tracking read: the content of the *initialization folder*.
//
// Pixel convention for every MF position in the tracking code: *image* pixels (distorted, as
// seen in the PNGs, OpenCV's pixel centres). Sampson correction and triangulation work on
// ideal pixels (PinholeCamera::undistort); a corrected point is mapped back to image pixels
// (PinholeCamera::project of its ray) before it is stored.
//
// Owner: the set-up / re-initialization work (engine/tracking/setup_*). Tracking reads it.

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/geometry/types.h"

namespace pm {

enum class View { Left = 0, Right = 1 };
inline const char* viewName(View v) { return v == View::Left ? "left" : "right"; }

// Pairwise MF geometry of one view (thesis 4.2.3): entry (i, j) for MFs i and j.
struct TopologyBuffers {
  Eigen::MatrixXd distance;  // |x_j - x_i| in pixels
  Eigen::MatrixXd dx;        // x_j - x_i
  Eigen::MatrixXd dy;        // y_j - y_i
};

// Re-initialization at the set-up pose against the set-up's own MFs (start_noise_estimate.h):
// how far re-initialization's refinement of these MFs is from the set-up's. The set-up measures
// it once; tracking adds it to the start-fusion noise.
struct SetupReinitOffset {
  double view_px = 0.0;       // RMS per image axis and view of re-init minus set-up MF
  double disparity_px = 0.0;  // RMS per image axis of that difference, left minus right
  int mfs = 0;                // MFs re-initialized from a match in both views
  std::string failure;        // non-empty: re-initialization failed there (why); offsets unused
};

// How the set-up refined an MF (4.2.1 and our additions): a Shi-Tomasi corner, a round hole's
// fitted centre (hole_centre_refinement.h), or a silhouette vertex fitted against the background
// (silhouette_corner_refinement.h). Re-initialization refines each MF the same way (4.2.2).
enum class MfKind { Corner = 0, Hole = 1, Silhouette = 2 };
inline const char* mfKindName(MfKind k) {
  return k == MfKind::Hole ? "hole" : k == MfKind::Silhouette ? "silhouette" : "corner";
}

// A silhouette MF's two edges in one view as the set-up fitted them (silhouette_corner_refinement.h):
// inward normals (image angles, radians) and the edge blur (px). Re-initialization seeds its fit
// with them, moved by the rigid motion, instead of searching 16 directions. blur_px 0 = not fitted.
struct SilhouetteEdges {
  double normal_rad[2] = {0.0, 0.0};
  double blur_px = 0.0;
};

struct InitializationData {
  std::string panel_type;
  // Grey 8-bit frames of the panel at its initialization pose, and of the empty scene.
  cv::Mat init_left, init_right;
  cv::Mat background_left, background_right;
  // Refined, stereo-matched, Sampson-corrected MFs in image pixels, in click order.
  std::vector<Vec2> mf_left, mf_right;
  Points3 mf_3d;  // triangulated, CamR, metres
  // 21x21 binary signature patches from background subtraction (thesis 4.2.4), CV_8U 0/1.
  std::vector<cv::Mat> patches_left, patches_right;
  // Where each patch was cut from the init frame (image pixels): 21x21 centred on the rounded
  // MF, clipped to the image (4.2.4), so a patch may be smaller near a border.
  std::vector<cv::Rect> patch_rects_left, patch_rects_right;
  TopologyBuffers topology_left, topology_right;
  // Empty in a folder written before the set-up measured it (tracking then measures it itself).
  std::optional<SetupReinitOffset> setup_reinit_offset;
  // Per MF, click order; empty (a folder written before kinds were stored) = every MF a corner.
  std::vector<MfKind> mf_kind;
  // Per MF, click order (entries of non-silhouette MFs unset); empty = none stored.
  std::vector<SilhouetteEdges> silhouette_edges_left, silhouette_edges_right;
  // The optics' blur the set-up's corner-model fits measured (optics_blur.h): median fitted
  // sigma (px) of both views' MFs. Empty: no fit passed the wedge tests, or a folder written
  // before it was stored (re-initialization then keeps its refinement options as they are).
  std::optional<double> setup_blur_sigma_px;

  MfKind kind(int i) const { return i >= 0 && size_t(i) < mf_kind.size() ? mf_kind[size_t(i)] : MfKind::Corner; }
  int mfCount() const { return static_cast<int>(mf_left.size()); }
};

}  // namespace pm
