#pragma once
// The optics' blur as the set-up measures it (our addition): the corner model (corner_model_fit.h)
// fits a Gaussian blur sigma at every MF it runs on, so the set-up's fits are a measurement of the
// station's optical blur at the panel's depth, free of cost. The median over the MFs of both views
// is robust to the odd fit on a rounded corner or a junction (door, blur 2: fitted 1.8-2.3 px with
// one junction at 2.9; the sharp default optics 0.7 px fit 0.6-1.0 px, with the pixel box).
// Re-initialization reads it from the initialization folder to decide whether it needs the model
// (ReinitializationOptions::corner_model_min_setup_blur_px): the same cameras, the same focus.

#include <optional>
#include <vector>

namespace pm {

// Median of the finite entries of both vectors (RefinedMfs::model_sigma_px: NaN where no fit passed
// the wedge tests); empty when there is none.
std::optional<double> medianFittedBlur(const std::vector<double>& left_sigma_px,
                                       const std::vector<double>& right_sigma_px);

}  // namespace pm
