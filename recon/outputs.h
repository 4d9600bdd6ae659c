// The files of a reconstruction (DESIGN.md section 3) in one folder: volume.h5, surface.ply, depth.exr,
// depth.png, mip.png (maximum-intensity projection along z) and report.json. Everything is written into a
// staging folder beside DIR first and moved in only when every file was written, so a failure leaves DIR as
// it was.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/figure_axes.h"
#include "core/status.h"
#include "core/volume.h"
#include "recon/method.h"
#include "recon/surface.h"

namespace umbra::recon {

// What the files hold apart from the volume: the depth map, the surface mesh (of the depth map or the
// isosurface), the depth range the depth preview's colours span (DepthColourRange), and report.json's
// "surface" and "volume" sections.
struct SurfaceProducts {
  DepthMap depth;
  Mesh mesh;
  double depth_lo_m = 0, depth_hi_m = 0;
  nlohmann::json surface_report, volume_report;
};
SurfaceProducts MakeSurfaceProducts(const Volume& volume, const SurfaceOptions& surface);

// The colour range of depth.png: the 2nd..98th percentile of the found depths padded by 5 %, at least a
// tenth of their median depth wide, so that a few stray columns do not set the scale and a centimetre of
// noise on a flat surface does not fill it. Without depths: the volume's z range.
ValueRange DepthColourRange(const Image& depth, const std::vector<double>& volume_z);

// Writes the outputs; `report` is report.json's content (method, parameters, timings_s, ...), to which the
// surface statistics and file names are added. Returns the final report through `report`. `previews` titles
// depth.png and mip.png and sets their view.
Status WriteReconstruction(const std::string& dir, const Volume& volume, const SurfaceOptions& surface,
                           nlohmann::json* report, const PreviewOptions& previews = {});

// The names of the files WriteReconstruction puts in DIR.
const std::vector<std::string>& ReconstructionFileNames();

// Reads DIR/volume.h5 and DIR/depth.exr back (what `umbra evaluate` needs).
struct ReconstructionFiles {
  Volume volume;
  Image depth;
};
Result<ReconstructionFiles> ReadReconstruction(const std::string& dir);

}  // namespace umbra::recon
