// The files of a reconstruction (DESIGN.md section 3) in one folder: volume.h5, surface.ply, depth.exr,
// depth.png, mip.png (maximum-intensity projection along z) and report.json. Everything is written into a
// staging folder beside DIR first and moved in only when every file was written, so a failure leaves DIR as
// it was.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/status.h"
#include "core/volume.h"
#include "recon/method.h"
#include "recon/surface.h"

namespace umbra::recon {

// What the files hold apart from the volume: the depth map, the surface mesh (of the depth map or the
// isosurface), the depth range the depth preview spans, and report.json's "surface" and "volume" sections.
struct SurfaceProducts {
  DepthMap depth;
  Mesh mesh;
  double depth_lo_m = 0, depth_hi_m = 0;
  nlohmann::json surface_report, volume_report;
};
SurfaceProducts MakeSurfaceProducts(const Volume& volume, const SurfaceOptions& surface);

// Writes the outputs; `report` is report.json's content (method, parameters, timings_s, ...), to which the
// surface statistics and file names are added. Returns the final report through `report`.
Status WriteReconstruction(const std::string& dir, const Volume& volume, const SurfaceOptions& surface,
                           nlohmann::json* report);

// The names of the files WriteReconstruction puts in DIR.
const std::vector<std::string>& ReconstructionFileNames();

// Reads DIR/volume.h5 and DIR/depth.exr back (what `umbra evaluate` needs).
struct ReconstructionFiles {
  Volume volume;
  Image depth;
};
Result<ReconstructionFiles> ReadReconstruction(const std::string& dir);

}  // namespace umbra::recon
