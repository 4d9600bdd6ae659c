// Evaluation against a ground-truth mesh (the metrics of the analysis-by-synthesis seed paper): on the wall
// grid of the reconstruction's depth map, the true depth is the nearest intersection of the ray from the
// wall point along +z with the mesh. Coverage: fraction of true-surface pixels where the reconstruction has
// a surface; depth error where both exist; excess: reconstructed surface where there is none.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/image.h"
#include "core/mesh.h"
#include "recon/surface.h"

namespace umbra::recon {

// Depth of `mesh` seen from each wall-grid point (x[ix], y[iy], 0) along +z, NaN where the ray misses;
// same raster as DepthMap (seen from the wall: column 0 at the largest x, row 0 at the largest y).
Image TruthDepthMap(const Mesh& mesh, const std::vector<double>& x, const std::vector<double>& y);

struct Evaluation {
  int truth_pixels = 0, recon_pixels = 0, both_pixels = 0, missing_pixels = 0, excess_pixels = 0;
  double pixel_area_m2 = 0;
  double coverage = 0;                  // both / truth
  double median_abs_depth_error_m = 0;  // over pixels where both exist (NaN when none)
  double mean_abs_depth_error_m = 0;
  double mean_depth_error_m = 0;  // signed, reconstruction minus truth
  double excess_area_m2 = 0;      // reconstruction outside the true silhouette
  double excess_fraction = 0;     // excess pixels / truth pixels
  nlohmann::json ToJson() const;
};

Evaluation EvaluateDepth(const Image& recon_depth, const Image& truth_depth, double pixel_area_m2);

// RGB error map: inside the silhouette, missing surface red and found surface grey (darker = larger depth
// error, black at `max_error_m`); excess surface outside blue; empty background white.
std::vector<std::uint8_t> ErrorMapRgb(const Image& recon_depth, const Image& truth_depth, double max_error_m);

}  // namespace umbra::recon
