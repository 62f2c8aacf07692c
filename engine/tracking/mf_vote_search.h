#pragma once
// Occlusion-robust coarse alignment of re-initialization (issue 5, our addition to thesis 4.2.2):
// the init frame is warped by candidate affinities (scale for dz, x-foreshortening for theta_Y,
// about the MFs' centroid); for each candidate every MF's own patch votes, by its zero-mean
// normalized cross-correlation map over the searched translations, clamped at 0, and the
// translation with the largest SUM of votes wins. An occluded MF (a robot arm over the panel)
// only adds a low, unstructured vote, where one correlation of the whole MF region (the
// previous search) is pulled to wherever the occluder's edges match.

#include <vector>

#include <opencv2/core.hpp>

#include "engine/geometry/types.h"

namespace pm {

// The centroid affinities both registration searches try (the vote here and the whole-region
// search of reinitialization_controller.cpp): x' = diag(s k, s) (x - c) + c for scale_steps
// scales s in [scale_min, scale_max] (outer) times foreshortening_steps horizontal
// foreshortenings k in [foreshortening_min, 1] (inner), in full-resolution pixels.
std::vector<Mat3> centroidAffinityGrid(const Vec2& c, double scale_min, double scale_max, int scale_steps,
                                       double foreshortening_min, int foreshortening_steps);

struct VoteSearchParams {
  double resolution = 0.25;       // image scale of the search
  double radius_px = 96.0;        // translation searched (full-resolution px)
  double scale_min = 0.82, scale_max = 1.22;
  int scale_steps = 6;
  double foreshortening_min = 0.84;
  int foreshortening_steps = 3;
  int patch_px = 41;              // full-resolution side of each MF's voting patch
  double min_contrast = 2.0;      // flatter patches (grey-level std. dev.) do not vote
  // Coarse to fine over the translations: every candidate is scored at every coarse_stride-th
  // offset, then the fine_candidates best at every offset within +-coarse_stride of their
  // coarse peak (an MF's ZNCC peak at the search resolution is a few px wide, so the coarse
  // lattice lands on its flank; refining several candidates covers a near tie between
  // neighbouring scales). 1 = every offset of every candidate.
  int coarse_stride = 2;
  int fine_candidates = 3;
};

struct VoteSearchResult {
  bool found = false;   // at least one MF patch could vote
  Mat3 H = Mat3::Identity();  // init -> current (full-resolution pixels)
  double votes = 0.0;   // the winner's summed ZNCC
  int voters = 0;
};

VoteSearchResult voteAlignment(const cv::Mat& init, const cv::Mat& cur, const std::vector<Vec2>& mfs,
                               const VoteSearchParams& params);

}  // namespace pm
