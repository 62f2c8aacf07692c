#pragma once
// Fusion of a re-initialized MF's triangulation with the set-up's 3D MF carried by the
// re-initialization's rigid motion (our addition beyond thesis 4.2.2 / 5.4.3.2; why and the
// parameters: ReinitializationOptions::setup_depth_fusion in setup_options.h).
// Each 3D point's information matrix is that of its two image observations (the projection
// Jacobians of both views, isotropic pixel noise sigma); the set-up point's is rotated by the
// motion. The fused point minimizes the sum of both Mahalanobis distances, so along a turned
// panel's viewing rays each estimate contributes where it is well determined.

#include "engine/geometry/stereo_rig.h"
#include "engine/geometry/types.h"

namespace pm {

// Fisher information of a CamR-frame point from its projections into both views of `rig`
// (ideal pixels) with isotropic pixel noise `sigma_px`.
Mat3 stereoPointInformation(const StereoRig& rig, const Vec3& x, double sigma_px);

// `measured`: the point triangulated now (CamR frame) with per-view noise `measured_sigma_px`;
// `setup`: the set-up's point (set-up CamR frame) with `setup_sigma_px`, moved by `motion`
// (set-up -> now). Returns the fused CamR-frame point (the measured one if either is not finite).
Vec3 fuseWithSetupPoint(const StereoRig& rig, const Vec3& measured, double measured_sigma_px, const Vec3& setup,
                        double setup_sigma_px, const RigidTransform& motion);

}  // namespace pm
