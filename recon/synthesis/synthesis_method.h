// `umbra reconstruct --method synthesis`: analysis-by-synthesis surface reconstruction (Iseringhausen &
// Hullin, "Non-line-of-sight reconstruction using efficient transient rendering", ACM TOG 2020).
//   1. Initialise blobs on the surface of a baseline reconstruction (lct for confocal planar grids, bp
//      otherwise): one blob per depth-map pixel, moved back so that the level set's front lies on it.
//   2. Coarse to fine: levels with summed time bins and a coarser level-set grid first; each level runs
//      Ceres' L-BFGS (GradientProblem) on SynthesisObjective until its last 20 iterations gained less than
//      one unit of deviance each on average (significance_stop.h; or the iteration cap), then prunes blobs
//      too weak to reach the level, adds blobs where the residual shows light the model lacks (at the depth
//      of the residual's peak) and grows the rim: blobs on empty lattice sites next to rim blobs, kept where
//      they lower the objective. Optionally (final_refits) the same moves after the last level and the last
//      level fitted again; by default once where the seed lattice is finer than sigma0 (fbp's on a 16 x 16
//      non-confocal scan), growing the rim then by the seed lattice's step. Then rim blobs the data do not
//      support (removing one does not raise the objective) are removed.
//   3. Output: volume.h5 is the wall-facing band of the final level set (along each column, at every front
//      crossing, 0.5 + 0.5 cos toward the wall times a Gaussian of the distance along z to the crossing, so
//      depth.exr is the fitted surface ray-cast from the wall points and mip.png shows it shaded);
//      WriteExtraOutputs adds level_set.ply (the fitted mesh), field.h5 (the blob field sampled),
//      predicted.h5 (the rendered histograms, the input's layout), streaks.png (observed | predicted |
//      residual for the middle scan row) and, with per_blob_albedo, albedo.png (the fitted albedo at the
//      surface's front, on depth.png's raster).
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "core/image.h"
#include "recon/method.h"
#include "recon/synthesis/blob_field.h"
#include "recon/synthesis/sensor_estimate.h"
#include "recon/synthesis/synthesis_objective.h"

namespace umbra::recon::synthesis {

struct SynthesisOptions {
  // 0: derived from the capture (see DefaultParameters).
  double sigma0_m = 0.0;
  double eta = -1.0;  // < 0: derived
  SynthesisLoss loss = SynthesisLoss::kPoisson;
  bool projected_area = true;    // regularise the area projected on the wall (SynthesisObjectiveOptions)
  Material material;             // BRDF the fitted surface is rendered with (SynthesisObjectiveOptions)
  bool per_blob_albedo = false;  // fit an albedo per blob (SynthesisObjectiveOptions)
  int levels = 2;                // coarse-to-fine levels (the last at full time resolution)
  // L-BFGS iterations per level at most, a safety bound: a level stops once its last 20 iterations
  // together gained less than 20 units of deviance (significance_stop.h; or by Ceres' tolerances). A cap of
  // 100 stopped the spheres' last level with thousands of units still to gain (docs/synthesis.md, Quality).
  int iterations_per_level = 500;
  int max_blobs = 400;
  // After the last level: its moves (prune, add, grow the rim, split) and a refit of the same level, at
  // most this many times, while the moves change the field. The rim growth is judged by one render per
  // trial blob; only a refit tells whether the next ring out is supported (a sphere's receding flanks).
  // -1 (the default): one round where the seed lattice is finer than sigma0, else none (on the quality
  // table's confocal spheres a round moved nothing); rounds after the last level grow the rim by the seed
  // lattice's step (a one-laser sphere's outer centimetre). On the 64x64 exit sign the round runs and is a
  // third of the iterations (docs/synthesis.md, Speed).
  int final_refits = -1;
  int rim_growth_passes = 1;     // passes of blob additions beyond the rim between levels (0: none)
  int split_renders = 30;        // renders for the residual-driven splits between levels (0: none)
  double init_threshold = 0.25;  // depth-map threshold (fraction of the baseline's peak) for the seeds
  // Baseline method for the initial blobs (empty: lct when confocal, else fbp), or "first-return": seeds
  // from the capture's first returns (first_return_seeds.h), also taken where the baseline finds nothing.
  std::string initialisation;
  // For a capture that states no sensor model: what is estimated from its counts (sensor_estimate.h; full:
  // the first level with the response fitted on the seed surface, the next ones with it fitted again on the
  // first level's surface).
  // A stated model is used as it is.
  SensorEstimateMode sensor_estimate = SensorEstimateMode::kFull;
  Status Validate() const;
};

// sigma0 = the wall's sample spacing (the lateral resolution the scan supports; the paper bounds blobs by
// the scan spacing too), or sqrt(wall area / max_blobs) where the scan has more points than blobs; eta from
// the Poisson noise share of the no-surface deviance (bins / D0, the objective's value when only noise is
// left), clamped to [1e-5, 1e-1].
struct SynthesisParameters {
  double sigma0_m = 0, eta = 0, wall_spacing_m = 0, bin_depth_m = 0;
  nlohmann::json ToJson() const;
};

class SynthesisMethod : public ReconstructionMethod {
 public:
  explicit SynthesisMethod(SynthesisOptions options = {});
  ~SynthesisMethod() override;
  std::string name() const override { return "synthesis"; }
  SynthesisOptions* mutable_options() { return &options_; }  // e.g. the command line's --sigma0, --eta
  Result<Volume> Reconstruct(const Capture& capture, const ReconOptions& options,
                             ReconSummary* summary) override;
  Status WriteExtraOutputs(const std::string& dir, const PreviewOptions& previews) const override;

  // The last reconstruction's fitted field and its final prediction (tests, benchmarks).
  const BlobField& field() const { return field_; }
  const Capture& predicted() const { return predicted_; }
  const Mesh& surface() const { return surface_; }

 private:
  SynthesisOptions options_;
  BlobField field_;
  Capture observed_, predicted_;
  Mesh surface_;
  Volume field_samples_;
  Volume albedo_grid_;  // the output raster's axes (no values) and, with per-blob albedo, its albedo map
  Image albedo_map_;
};

}  // namespace umbra::recon::synthesis
