#pragma once
// The embedded default station (../shared/SPEC.md, "The station we simulate"): the rigs the
// simulator renders with and the demo runs on when no calibration is given.

#include "engine/geometry/stereo_rig.h"

namespace pm {

// SSPME: two 640x480 cameras, 8.5 mm lenses on 7.4 um pixels (f = 1149 px), baseline 44.5 cm,
// CamL upstream (at -X of CamR), both verged on a point about 3.1 m away.
StereoRig defaultSspmeRig();

// SLS: a 1392x1040 stereo pair (12 mm lenses, 6.45 um pixels), 30 cm baseline, verged at 1.4 m.
StereoRig defaultSlsRig();

// A rig whose cameras sit `baseline_m` apart along X, CamL at -X, verged on a point at
// `convergence_m` straight ahead of CamR.
StereoRig makeVergedRig(const PinholeCamera& left, const PinholeCamera& right, double baseline_m,
                        double convergence_m);

}  // namespace pm
