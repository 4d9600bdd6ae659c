// Fast three-bounce transient renderer (DESIGN.md section 2): laser point l on the wall -> hidden surface
// point x -> sensor point s on the wall, for every triangle of a mesh and every measurement of a
// ScanGeometry:
//   H(l, s, bin) = sum over triangles of  integral_T  f(x) cos(l) cos(x_in) cos(x_out) cos(s)
//                                                    / (|x-l|^2 |x-s|^2)  [path(x) in bin]  dA,
//   path(x) = |x - l| + |x - s|  (+ |l - laser_origin| + |s - sensor_origin| when the time axis includes
//   the wall legs), cosines clamped at zero, f the BRDF (rho/pi for Lambertian). The proportionality constant
//   of the design formula is 1: a histogram holds the geometric transport per unit laser energy, in m^-2.
//
// Each triangle is split (at each render, from its size and its distance to the wall points) into elements
// small enough that the path length is linear and the radiometric weight constant over them to the
// tolerances below; an element's energy is then spread over the bins its path-length range covers with the
// exact distribution of a linear function over a triangle (a piecewise-linear density, integrated
// analytically per bin), so coarse meshes stay accurate and energy is conserved.
//
// Derivatives: RenderWithGradient gives the vector-Jacobian product dL/dvertices and dL/dalbedo for a given
// dL/dH (the adjoint form an optimiser needs), exact for the discretised model (the double kernel): the
// element weight's gradient by hand (Lambertian) or by dual numbers (glossy), the bin fractions' by dual
// numbers in the three vertex path lengths; visibility is held fixed in the derivative.
//
// Across ranks (core/communicator.h; RenderOptions::communicator, else the process default): Render splits
// the measurements into contiguous blocks, one per rank, and gathers the histograms; RenderWithGradient
// splits the elements (each element's gradient sums over all measurements, as in one process) and gathers
// the per-element gradients, which every rank then sums into the vertices in element order. Both results are
// bit-identical to one process on every rank (docs/scaling.md).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "core/capture.h"
#include "core/communicator.h"
#include "core/mesh.h"
#include "core/sensor_model.h"
#include "core/status.h"

namespace umbra::sim {

struct RenderOptions {
  bool visibility = false;    // Embree self-occlusion of the legs l->x and x->s (off: every element sees all)
  bool convolve_irf = false;  // convolve with capture->sensor_model's IRF, or `irf` below when set
  std::optional<Irf> irf;     // overrides the capture's IRF for convolve_irf
  // Element size: split a triangle until, for every wall point, the deviation of the path length from
  // linear is below path_tolerance_bins * bin width, and its size relative to its distance to the wall
  // points is below size_tolerance (the radiometric weight is evaluated at the element centroid).
  double path_tolerance_bins = 0.25;
  double size_tolerance = 0.05;
  int max_subdivision_level = 7;  // at most 4^level elements per triangle
  double scale = 1.0;             // multiplies every histogram (e.g. photons per unit transport)
  // Lambertian surfaces use a float SIMD kernel (about 1e-6 relative rounding); false: the double kernel the
  // gradient uses (for finite-difference checks and the last digits).
  bool float_kernel = true;
  // Lambertian RenderWithGradient uses the hand-written vectorised adjoint (render_kernel.h); false: the
  // per-pair kernel with dual numbers for the bin fractions (the reference the tests compare it with).
  bool fast_adjoint = true;
  int threads = 0;                       // 0 = all
  Communicator* communicator = nullptr;  // ranks sharing the work; null: DefaultCommunicator()
  Status Validate() const;
};

struct RenderSummary {
  double seconds = 0.0;
  double contributions = 0.0;  // (element x measurement) pairs evaluated
  long triangles = 0;
  long elements = 0;  // after subdivision
  int measurements = 0;
  int threads = 1;
  int ranks = 1;
  double communication_s = 0.0;  // waiting for and exchanging the other ranks' shares
  double total_energy = 0.0;     // sum of all histogram values before scaling / IRF (a check on energy)
};

// Renders `mesh` into capture->histograms (overwritten, resized to measurements x bins). capture->geometry
// and capture->time are set by the caller.
Status RenderTransients(const Mesh& mesh, const RenderOptions& options, Capture* capture,
                        RenderSummary* summary = nullptr);

// Holds prepared data (scan points, time axis, IRF kernel, element split, Embree scene) for repeated
// renders of meshes with the same topology, as an optimiser does.
class TransientRenderer {
 public:
  explicit TransientRenderer(RenderOptions options = {});
  ~TransientRenderer();
  TransientRenderer(TransientRenderer&&) noexcept;
  TransientRenderer& operator=(TransientRenderer&&) noexcept;

  const RenderOptions& options() const { return options_; }

  // Expected (noiseless) histograms of `mesh` into capture->histograms.
  Status Render(const Mesh& mesh, Capture* capture, RenderSummary* summary = nullptr);

  // Vector-Jacobian product: given dL/dH (same layout as capture.histograms), the gradient of L with
  // respect to every vertex position (dL_dvertices, one per mesh vertex) and to the albedo: one entry per
  // face when mesh.face_albedo is set, per vertex when mesh.vertex_albedo is set, else a single entry for
  // mesh.albedo. Either output may be null. Includes scale and IRF convolution as Render does.
  Status RenderWithGradient(const Mesh& mesh, const Capture& capture, const std::vector<float>& dL_dH,
                            std::vector<Eigen::Vector3d>* dL_dvertices, std::vector<double>* dL_dalbedo,
                            RenderSummary* summary = nullptr);

  struct Impl;  // prepared data (opaque)

 private:
  RenderOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace umbra::sim
