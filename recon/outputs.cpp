#include "recon/outputs.h"

#include <fmt/format.h>

#include <cmath>

#include "core/atomic_file.h"
#include "core/exr_io.h"
#include "core/figure.h"
#include "core/json_io.h"
#include "core/median.h"
#include "core/mesh_io.h"
#include "core/volume_io.h"
#include "core/wall_pictures.h"
#include "recon/marching_cubes.h"

namespace umbra::recon {

namespace {

std::string Titled(const std::string& title, const std::string& what) {
  return title.empty() ? what : title + ": " + what;
}

Status WriteAll(const std::string& dir, const Volume& volume, const SurfaceOptions& surface,
                nlohmann::json* report, const PreviewOptions& previews) {
  UMBRA_RETURN_IF_ERROR(WriteVolume(volume, dir + "/volume.h5"));
  const SurfaceProducts products = MakeSurfaceProducts(volume, surface);
  UMBRA_RETURN_IF_ERROR(WriteExr(dir + "/depth.exr", products.depth.depth));
  UMBRA_RETURN_IF_ERROR(WritePly(products.mesh, dir + "/surface.ply"));
  // Previews: depth over its robust range; the maximum over z from 0 to the volume's peak.
  const ColourScale depth_colour{Colormap::kViridis, products.depth_lo_m, products.depth_hi_m, "depth z (m)"};
  UMBRA_RETURN_IF_ERROR(WriteImageFigure(
      dir + "/depth.png",
      {Titled(previews.title, "depth of the nearest surface"),
       {WallMapPanel(products.depth.depth, volume.x, volume.y, previews.view, depth_colour)}}));
  const float peak = volume.max_value();
  const ColourScale mip_colour{Colormap::kInferno, 0.0, peak > 0 ? peak : 1.0, "maximum over z (a.u.)"};
  UMBRA_RETURN_IF_ERROR(WriteImageFigure(
      dir + "/mip.png",
      {Titled(previews.title, "maximum intensity over depth"),
       {WallMapPanel(products.depth.intensity, volume.x, volume.y, previews.view, mip_colour)}}));
  (*report)["pictures"] = {{"title", previews.title}, {"view", PictureViewName(previews.view)}};
  (*report)["surface"] = products.surface_report;
  (*report)["volume"] = products.volume_report;
  (*report)["files"] = ReconstructionFileNames();
  return WriteJsonFile(dir + "/report.json", *report);
}

}  // namespace

const std::vector<std::string>& ReconstructionFileNames() {
  static const std::vector<std::string> kNames = {"volume.h5", "surface.ply", "depth.exr",
                                                  "depth.png", "mip.png",     "report.json"};
  return kNames;
}

SurfaceProducts MakeSurfaceProducts(const Volume& volume, const SurfaceOptions& surface) {
  SurfaceProducts p;
  p.depth = ExtractDepthMap(volume, surface);
  p.mesh = surface.mesh == SurfaceMesh::kDepth
               ? MeshFromDepthMap(p.depth)
               : ExtractIsosurface(volume, IsosurfaceOptions{surface.iso_level});
  const ValueRange colours = DepthColourRange(p.depth.depth, volume.z);
  p.depth_lo_m = colours.lo, p.depth_hi_m = colours.hi;
  int valid = 0;
  double dmin = 1e30, dmax = -1e30;
  for (float z : p.depth.depth.pixels)
    if (!std::isnan(z)) ++valid, dmin = std::min<double>(dmin, z), dmax = std::max<double>(dmax, z);
  p.surface_report = {{"mesh", SurfaceMeshName(surface.mesh)},
                      {"threshold", surface.threshold},
                      {"noise_sigmas", surface.noise_sigmas},
                      {"noise_window_m", surface.noise_window_m},
                      {"columns_below_threshold", p.depth.below_threshold},
                      {"columns_below_noise_floor", p.depth.below_noise},
                      {"min_neighbours", surface.min_neighbours},
                      {"neighbour_depth_m", surface.neighbour_depth_m},
                      {"columns_isolated", p.depth.isolated},
                      {"subvoxel", surface.subvoxel},
                      {"surface_pixels", valid},
                      {"mesh_vertices", p.mesh.num_vertices()},
                      {"mesh_faces", p.mesh.num_faces()},
                      {"depth_range_m", valid ? nlohmann::json{dmin, dmax} : nlohmann::json(nullptr)}};
  if (surface.mesh == SurfaceMesh::kIsosurface) p.surface_report["iso_level"] = surface.iso_level;
  p.volume_report = {{"shape", {volume.nx, volume.ny, volume.nz}},
                     {"x_m", {volume.x.front(), volume.x.back()}},
                     {"y_m", {volume.y.front(), volume.y.back()}},
                     {"z_m", {volume.z.front(), volume.z.back()}},
                     {"max", volume.max_value()}};
  return p;
}

ValueRange DepthColourRange(const Image& depth, const std::vector<double>& volume_z) {
  std::vector<float> found;
  for (float z : depth.pixels)
    if (std::isfinite(z)) found.push_back(z);
  if (found.empty())
    return volume_z.empty() ? ValueRange{}
                            : ValueRange{std::min(volume_z.front(), volume_z.back()),
                                         std::max(volume_z.front(), volume_z.back())};
  RobustRangeOptions o;
  o.min_span = 0.1 * std::abs(Median(found));
  return RobustRange(found, o);
}

Status WriteReconstruction(const std::string& dir, const Volume& volume, const SurfaceOptions& surface,
                           nlohmann::json* report, const PreviewOptions& previews) {
  UMBRA_RETURN_IF_ERROR(volume.Validate());
  UMBRA_RETURN_IF_ERROR(surface.Validate());
  return WriteFolderAtomically(
      dir, [&](const std::string& staging) { return WriteAll(staging, volume, surface, report, previews); });
}

Result<ReconstructionFiles> ReadReconstruction(const std::string& dir) {
  ReconstructionFiles f;
  UMBRA_ASSIGN_OR_RETURN(f.volume, ReadVolume(dir + "/volume.h5"));
  UMBRA_ASSIGN_OR_RETURN(f.depth, ReadExr(dir + "/depth.exr"));
  if (f.depth.width != f.volume.nx || f.depth.height != f.volume.ny)
    return FormatError(fmt::format("{}/depth.exr: {}x{} pixels, but volume.h5 is {}x{} in x-y", dir,
                                   f.depth.width, f.depth.height, f.volume.nx, f.volume.ny));
  return f;
}

}  // namespace umbra::recon
