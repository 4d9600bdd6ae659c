#include "recon/evaluate.h"

#include "core/figure.h"
#include "core/wall_pictures.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace umbra::recon {

Image TruthDepthMap(const Mesh& mesh, const std::vector<double>& xs, const std::vector<double>& ys) {
  const int w = static_cast<int>(xs.size()), h = static_cast<int>(ys.size());
  Image out = Image::Zeros(w, h);
  std::vector<float> best(static_cast<size_t>(w) * h, std::numeric_limits<float>::infinity());
  const double x0 = xs.front(), dx = w > 1 ? xs[1] - xs[0] : 1.0;
  const double y0 = ys.front(), dy = h > 1 ? ys[1] - ys[0] : 1.0;
  // Each triangle tests only the grid points inside its x-y bounding box.
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d& a = mesh.vertices[mesh.faces[f][0]];
    const Eigen::Vector3d& b = mesh.vertices[mesh.faces[f][1]];
    const Eigen::Vector3d& c = mesh.vertices[mesh.faces[f][2]];
    const double lo_x = std::min({a.x(), b.x(), c.x()}), hi_x = std::max({a.x(), b.x(), c.x()});
    const double lo_y = std::min({a.y(), b.y(), c.y()}), hi_y = std::max({a.y(), b.y(), c.y()});
    const int i0 = std::max(0, static_cast<int>(std::ceil((std::min(lo_x, hi_x) - x0) / dx - 1e-9)));
    const int i1 = std::min(w - 1, static_cast<int>(std::floor((std::max(lo_x, hi_x) - x0) / dx + 1e-9)));
    const int j0 = std::max(0, static_cast<int>(std::ceil((lo_y - y0) / dy - 1e-9)));
    const int j1 = std::min(h - 1, static_cast<int>(std::floor((hi_y - y0) / dy + 1e-9)));
    // Barycentric coordinates in the x-y projection.
    const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    if (std::abs(det) < 1e-18) continue;  // edge-on to the wall
    for (int ix = i0; ix <= i1; ++ix)
      for (int iy = j0; iy <= j1; ++iy) {
        const double px = xs[ix] - a.x(), py = ys[iy] - a.y();
        const double u = (px * (c.y() - a.y()) - (c.x() - a.x()) * py) / det;
        const double v = ((b.x() - a.x()) * py - px * (b.y() - a.y())) / det;
        if (u < -1e-9 || v < -1e-9 || u + v > 1 + 1e-9) continue;
        const double z = a.z() + u * (b.z() - a.z()) + v * (c.z() - a.z());
        if (z <= 0) continue;
        float& cur = best[static_cast<size_t>(ix) * h + iy];
        cur = std::min(cur, static_cast<float>(z));
      }
  }
  for (int ix = 0; ix < w; ++ix)
    for (int iy = 0; iy < h; ++iy) {
      const float z = best[static_cast<size_t>(ix) * h + iy];
      out.at(ImageCol(ix, w), ImageRow(iy, h)) = std::isinf(z) ? std::numeric_limits<float>::quiet_NaN() : z;
    }
  return out;
}

Evaluation EvaluateDepth(const Image& recon, const Image& truth, double pixel_area) {
  Evaluation e;
  e.pixel_area_m2 = pixel_area;
  std::vector<double> abs_err;
  double sum = 0;
  for (size_t i = 0; i < truth.pixels.size(); ++i) {
    const bool t = !std::isnan(truth.pixels[i]), r = !std::isnan(recon.pixels[i]);
    e.truth_pixels += t;
    e.recon_pixels += r;
    if (t && r) {
      const double d = recon.pixels[i] - truth.pixels[i];
      abs_err.push_back(std::abs(d));
      sum += d;
    }
    if (t && !r) ++e.missing_pixels;
    if (!t && r) ++e.excess_pixels;
  }
  e.both_pixels = static_cast<int>(abs_err.size());
  e.coverage = e.truth_pixels ? static_cast<double>(e.both_pixels) / e.truth_pixels : 0.0;
  if (!abs_err.empty()) {
    std::vector<double> s = abs_err;
    std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
    double med = s[s.size() / 2];
    if (s.size() % 2 == 0) med = 0.5 * (med + *std::max_element(s.begin(), s.begin() + s.size() / 2));
    e.median_abs_depth_error_m = med;
    double a = 0;
    for (double v : abs_err) a += v;
    e.mean_abs_depth_error_m = a / abs_err.size();
    e.mean_depth_error_m = sum / abs_err.size();
  } else {
    e.median_abs_depth_error_m = e.mean_abs_depth_error_m = e.mean_depth_error_m =
        std::numeric_limits<double>::quiet_NaN();
  }
  e.excess_area_m2 = e.excess_pixels * pixel_area;
  e.excess_fraction = e.truth_pixels ? static_cast<double>(e.excess_pixels) / e.truth_pixels : 0.0;
  return e;
}

nlohmann::json Evaluation::ToJson() const {
  auto num = [](double v) { return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v); };
  return {{"coverage", coverage},
          {"median_abs_depth_error_m", num(median_abs_depth_error_m)},
          {"mean_abs_depth_error_m", num(mean_abs_depth_error_m)},
          {"mean_depth_error_m", num(mean_depth_error_m)},
          {"excess_area_m2", excess_area_m2},
          {"excess_fraction", excess_fraction},
          {"truth_area_m2", truth_pixels * pixel_area_m2},
          {"reconstructed_area_m2", recon_pixels * pixel_area_m2},
          {"truth_pixels", truth_pixels},
          {"reconstructed_pixels", recon_pixels},
          {"both_pixels", both_pixels},
          {"missing_pixels", missing_pixels},
          {"excess_pixels", excess_pixels}};
}

ErrorMaps MakeErrorMaps(const Image& recon, const Image& truth) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  ErrorMaps m{truth, truth};
  for (size_t i = 0; i < truth.pixels.size(); ++i) {
    const bool t = !std::isnan(truth.pixels[i]), r = !std::isnan(recon.pixels[i]);
    m.abs_error_m.pixels[i] = t && r ? std::abs(recon.pixels[i] - truth.pixels[i]) : nan;
    m.silhouette.pixels[i] = t && r ? 0.0f : t ? -1.0f : r ? 1.0f : nan;
  }
  return m;
}

Status WriteErrorMap(const std::string& path, const ErrorMaps& maps, const std::vector<double>& x,
                     const std::vector<double>& y, double max_error_m, const std::string& title,
                     PictureView view) {
  ImageFigure f{title, {}};
  f.panels.push_back(WallMapPanel(maps.abs_error_m, x, y, view,
                                  {Colormap::kInferno, 0.0, max_error_m, "|depth error| (m)"}));
  f.panels.back().title = "depth error where both have a surface";
  f.panels.push_back(WallMapPanel(maps.silhouette, x, y, view,
                                  {Colormap::kCoolWarm, -1.0, 1.0, "missing (-1) .. excess (+1)"}));
  f.panels.back().title = "silhouette: missing (blue), found (grey), excess (red)";
  return WriteImageFigure(path, f);
}

}  // namespace umbra::recon
