// Monte Carlo transient path tracer (Embree): the multi-bounce reference for the fast renderer. Light leaves
// the laser point l on the wall (radiant intensity cos(l), the fast model's normalisation), bounces up to
// `max_bounces - 2` times in the hidden scene (3 bounces = wall, scene, wall: the fast renderer's model),
// with Lambertian, Blinn-Phong or GGX reflection per the mesh's Material, and is connected to every sensor
// point s of that laser by next-event estimation (a shadow ray to the known wall point, cos(s)/r^2), binned
// by its total path length. Hidden-scene vertices after the first are found by BRDF sampling; the first is
// sampled on the mesh by area (stratified), so a few seconds suffice at test sizes. Seeded, multithreaded,
// deterministic: the work is split into fixed blocks with their own random streams, summed in block order.
#pragma once

#include <cstdint>

#include "core/capture.h"
#include "core/mesh.h"
#include "core/progress_callback.h"
#include "core/status.h"

namespace umbra::sim {

struct PathTracerOptions {
  int max_bounces = 3;  // counting the two wall bounces: 3 = one bounce in the scene
  // Paths of fewer bounces are traced but not recorded (4: only the interreflections the three-bounce
  // renderer leaves out).
  int min_bounces = 3;
  std::int64_t samples_per_laser_point = 1 << 20;  // subpaths started at each laser point
  std::uint64_t seed = 0;
  int threads = 0;              // 0 = all
  ProgressCallback progress{};  // blocks of subpaths traced, as the stage "path tracing"
  Status Validate() const;
};

struct PathTracerSummary {
  double seconds = 0.0;
  std::int64_t paths = 0;
  std::int64_t shadow_rays = 0;
};

// Overwrites capture->histograms with the path-traced estimate (same units as RenderTransients).
Status PathTraceTransients(const Mesh& mesh, const PathTracerOptions& options, Capture* capture,
                           PathTracerSummary* summary = nullptr);

}  // namespace umbra::sim
