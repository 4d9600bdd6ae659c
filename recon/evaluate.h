// Evaluation against a ground-truth mesh (the metrics of the analysis-by-synthesis seed paper): on the wall
// grid of the reconstruction's depth map, the true depth is the nearest intersection of the ray from the
// wall point along +z with the mesh. Coverage: fraction of true-surface pixels where the reconstruction has
// a surface; depth error where both exist; excess: reconstructed surface where there is none.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/figure_axes.h"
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

// The two pictures of the error map, in the depth maps' raster: the absolute depth error (m) where both
// have a surface (NaN elsewhere), and the silhouette: -1 missing (truth only), 0 both, +1 excess
// (reconstruction only), NaN where neither.
struct ErrorMaps {
  Image abs_error_m, silhouette;
};
ErrorMaps MakeErrorMaps(const Image& recon_depth, const Image& truth_depth);

// The error map figure: the two maps side by side over the wall grid (x, y the cell centres), the depth
// error from 0 to `max_error_m`, titled `title`, drawn in `view`.
Status WriteErrorMap(const std::string& path, const ErrorMaps& maps, const std::vector<double>& x,
                     const std::vector<double>& y, double max_error_m, const std::string& title,
                     PictureView view);

}  // namespace umbra::recon
