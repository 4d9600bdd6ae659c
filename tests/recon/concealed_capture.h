// Recordings with a concealed effect for the diagnosis tests and benchmark: a tilted plate (or another
// built-in) rendered on a finer mesh (and with the renderer's default element tolerances) than the
// diagnosis uses, or by the path tracer (to more than three bounces for interreflections), then sampled
// photon by photon (sim::SampleHistogram: IRF, background, dark counts, afterpulses, dead time) with a
// sensor model that holds the effect, while the capture's file carries the nominal model and wall points
// and the scene a Lambertian mesh: nothing in the file reveals the effect.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/capture.h"
#include "core/mesh.h"
#include "core/status.h"

namespace umbra::testing {

struct ConcealedCase {
  std::string scene = "builtin:plate";
  double tilt_deg = 25.0;
  int sphere_subdivisions = 2;
  // 0: the fast three-bounce renderer; else sim's path tracer up to this many bounces (3: the same light).
  int path_traced_bounces = 0;
  int grid = 8;
  int bins = 256;
  double bin_width_ps = 16.0;
  double photons_per_point = 2e4;  // expected signal photons per point (mean over points)
  std::uint64_t seed = 1;
  // The concealed effects (0: absent).
  double extra_sigma_ps = 0.0;
  double extra_tail_ps = 0.0;  // an exponential tail on the IRF (an exponentially modified Gaussian)
  double box_ps = 0.0;         // the IRF convolved with a centred box of this width
  double time_offset_ps = 0.0;
  double row_alternation_ps = 0.0;     // odd grid rows (y) late by half of it, even rows early by half
  std::vector<double> row_offsets_ps;  // a delay per grid row (y), empty: none
  double extra_background = 0.0;       // counts per bin
  double afterpulsing_probability = 0.0;
  double afterpulsing_tau_ns = 1.0;
  double dead_time_ns = 0.0;
  double gain_drift = 0.0;  // relative change from the first to the last point of the scan
  // The file's acquisition order: a serpentine over the grid rows (row y scanned along x, the direction
  // flipping every row), which the gain drift follows; false: the file holds none (drift in index order).
  bool serpentine_order = true;
  // Rendered at wall points shifted by this (metres) from the ones the file holds.
  double wall_shift_x_m = 0.0, wall_shift_y_m = 0.0;
  // A glossy plate (Blinn-Phong weight and exponent; 0: Lambertian).
  double specular = 0.0;
  double shininess = 50.0;
  // Hooks (empty: none): change the truth sensor model of point m (after the fields above), the wall points
  // the data are rendered at.
  std::function<void(int, SensorModel*)> point_truth;
  std::function<void(ScanGeometry*)> render_geometry;
};

struct ConcealedCapture {
  Capture capture;  // counts from the effect's model, sensor_model = the nominal one
  Mesh scene;       // the coarse mesh the diagnosis is given
};

Result<ConcealedCapture> MakeConcealedCapture(const ConcealedCase& c);

}  // namespace umbra::testing
