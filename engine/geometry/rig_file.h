#pragma once
// Reading and writing a stereo rig as an OpenCV FileStorage YAML file (docs/formats.md).
// Doubles are written with 17 significant digits, so a file round-trips bit-exactly.

#include <string>

#include "engine/core/expected.h"
#include "engine/geometry/stereo_rig.h"

namespace pm {

inline constexpr const char* kRigFormat = "panelmark-stereo-rig";
inline constexpr int kRigFormatVersion = 1;

Expected<StereoRig> readRigFile(const std::string& path);
Status writeRigFile(const StereoRig& rig, const std::string& path);

// Checks that a rig is usable: positive focal lengths, principal point inside the image,
// a proper rotation, a non-zero baseline, finite numbers. `source` names the input in errors.
Status validateRig(const StereoRig& rig, const std::string& source);

}  // namespace pm
