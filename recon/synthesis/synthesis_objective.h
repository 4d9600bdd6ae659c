// The analysis-by-synthesis objective (Iseringhausen & Hullin 2020, section 4): render the blob field's
// level-set mesh with the shared transient renderer (sim/transient_renderer.h; IRF of the capture's sensor
// model), apply the rest of the capture's sensor model (per-measurement gain, background and dark counts
// per bin), fit a free global scale s in closed form, and compare with the measured counts:
//   mu_mb = s g_m H_mb(mesh) + b,
//   J = D(y, mu) / D0 + eta * A / A_wall,
// D the Poisson deviance 2 sum [y ln(y / mu) - (y - mu)] (or the sum of squares), D0 that of the model with
// no surface (so J starts near 1 and reads as the unexplained fraction), A the area of the wall-facing
// surface and A_wall the area the wall points span. The scale minimises D (Poisson: sum_mb a (1 - y/mu) = 0,
// which is s = sum y / sum a when b = 0; Newton otherwise), so by the envelope theorem the gradient holds s
// fixed. A small floor on b (background_floor times the mean count) keeps the Poisson deviance finite where
// the data has counts and the model none (noiseless simulations).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "core/capture.h"
#include "core/status.h"
#include "recon/synthesis/blob_field.h"
#include "recon/synthesis/level_set_mesh.h"
#include "sim/transient_renderer.h"

namespace umbra::recon::synthesis {

// True where bin `bin` of a measurement whose wall legs are `legs_m` (core/wall_legs.h) ends before the
// gate: direct light, whose counts the objective does not model.
inline bool BinEndsBeforeGate(const TimeAxis& time, double legs_m, int bin, double gate_m) {
  return time.path_start_m() + (bin + 1) * time.bin_width_m() - legs_m < gate_m;
}

enum class SynthesisLoss { kPoisson, kL2 };
const char* SynthesisLossName(SynthesisLoss loss);

struct SynthesisObjectiveOptions {
  SynthesisLoss loss = SynthesisLoss::kPoisson;
  double eta = 1e-3;  // weight of the area regulariser
  // Regularise the area projected on the wall plane (sum |n_z| dA) rather than the true area: a patch's
  // three-bounce light scales with its cosine toward the wall, so a grazing patch (a sphere's rim) is
  // nearly free, as the data can barely tell it; the footprint and folds are still penalised.
  bool projected_area = true;
  Material
      material;  // BRDF the fitted surface is rendered with (Lambertian unless the scene is known glossy)
  // Albedo per blob (BlobField::Albedo, rendered per vertex): the gradient then has N more entries, d/dbeta
  // (log albedo) of every blob after the kParamsPerBlob N shape entries. Off: one albedo (the scale).
  bool per_blob_albedo = false;
  double mesh_spacing = 0.01;  // level-set grid spacing (metres)
  int time_downsample = 1;     // sum this many bins of the capture (coarse-to-fine levels)
  double gate_m = 0.0;         // bins whose optical path (wall legs removed) ends below this are left out
  double background_floor = 1e-3;
  bool use_sensor_model = true;       // IRF, gain and background of capture.sensor_model
  double path_tolerance_bins = 0.25;  // renderer element size (sim::RenderOptions)
  double size_tolerance = 0.05;
  bool float_kernel = true;  // false: the renderer's double kernel (finite-difference checks)
  int threads = 0;
  Status Validate() const;
};

// Where the time went and how often the renderer ran.
struct ObjectiveCounters {
  long evaluations = 0, renders = 0, gradients = 0;
  double render_s = 0, gradient_s = 0, meshing_s = 0, loss_s = 0;
  double contributions = 0;  // element x measurement pairs rendered (forward and adjoint)
};

struct ObjectiveEvaluation {
  double value = 0, data_term = 0, regulariser = 0, scale = 0;
  LevelSetMesh mesh;
  std::vector<float> predicted;  // mu (counts), the capture's layout on the objective's time axis
};

class SynthesisObjective {
 public:
  // `capture` holds the measured histograms (counts). Errors: no signal, or a geometry the renderer
  // cannot use.
  static Result<std::unique_ptr<SynthesisObjective>> Make(const Capture& capture,
                                                          const SynthesisObjectiveOptions& options);

  // J of `field`, its gradient (kParamsPerBlob per blob, then one per blob with per_blob_albedo) when
  // `gradient` is non-null, and the mesh and
  // prediction when `details` is non-null. InvalidArgument when the level set is empty.
  Status Evaluate(const BlobField& field, double* value, std::vector<double>* gradient,
                  ObjectiveEvaluation* details = nullptr);

  // Evaluate's steps, for callers that update a rendering by parts (rim_pruning.h): with visibility held
  // fixed H sums over the mesh's faces, so the transport of a changed mesh is that of the old one plus the
  // transport of the faces gained minus that of the faces lost. The mesh Evaluate renders (material and
  // per-vertex albedo set, with grad A per vertex in `albedo_gradient` when non-null; InvalidArgument
  // when the level set is empty):
  Result<LevelSetMesh> MeshOf(const BlobField& field,
                              std::vector<Eigen::Vector3d>* albedo_gradient = nullptr);
  // a_mb = g_m H_mb(mesh), the gain-weighted transport of any mesh (one render, counted):
  Status Transport(const Mesh& mesh, std::vector<double>* a);
  // J of a transport and the mesh it came from (the regulariser's area); with `derivatives` dD/da (not
  // normalised by D0) and the area's vertex gradient as well.
  struct TransportValue {
    double value = 0, data_term = 0, regulariser = 0, scale = 0;
    std::vector<double> dD_da;
    std::vector<Eigen::Vector3d> dA;
  };
  TransportValue ValueOf(const std::vector<double>& a, const Mesh& mesh, bool derivatives);

  const Capture& observed() const { return observed_; }  // on the objective's (downsampled) time axis
  // The deviance of bin i (the capture's layout on the objective's time axis) under the prediction mu, not
  // normalised (0 for gated bins): about 1 per counted bin where the model is right (Poisson).
  double BinDeviance(size_t i, double mu) const;
  // Its expectation when the counts are Poisson(mu) (the model exact): 1 + 1/(6 mu) for large mu, much
  // less where mu is a fraction of a count; mu for the sum of squares.
  double ExpectedBinDeviance(size_t i, double mu) const;
  double no_surface_deviance() const { return d0_; }
  double wall_area() const { return wall_area_; }
  const SynthesisObjectiveOptions& options() const { return options_; }
  const ObjectiveCounters& counters() const { return counters_; }
  const LevelSetMeshOptions& mesh_options() const { return mesh_options_; }

 private:
  SynthesisObjective() = default;
  double Deviance(const std::vector<double>& a, double s, std::vector<double>* dD_da) const;
  double SolveScale(const std::vector<double>& a) const;

  SynthesisObjectiveOptions options_;
  Capture observed_;              // measured counts; histograms hold y
  Capture render_target_;         // geometry, time axis and sensor model the renderer renders into
  std::vector<double> y_, gain_;  // counts (double) and gain per measurement
  std::vector<char> used_;        // per bin: 1 inside the gate (counted in the objective)
  double background_ = 0;         // b per bin (with the floor)
  double d0_ = 1, wall_area_ = 1;
  LevelSetMeshOptions mesh_options_;
  std::unique_ptr<sim::TransientRenderer> renderer_;
  ObjectiveCounters counters_;
};

// The capture with `factor` consecutive bins summed (the last partial group dropped).
Capture DownsampleTime(const Capture& capture, int factor);

}  // namespace umbra::recon::synthesis
