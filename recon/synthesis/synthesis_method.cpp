#include "recon/synthesis/synthesis_method.h"

#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include "core/capture_io.h"
#include "core/figure.h"
#include "core/median.h"
#include "core/mesh_io.h"
#include "core/thread_count.h"
#include "core/volume_io.h"
#include "core/wall_pictures.h"
#include "recon/internal/timer.h"
#include "recon/surface.h"
#include "recon/synthesis/blob_region.h"
#include "recon/synthesis/blob_split.h"
#include "recon/synthesis/first_return_seeds.h"
#include "recon/synthesis/front_of_field.h"
#include "recon/synthesis/rim_pruning.h"
#include "recon/synthesis/significance_stop.h"

namespace umbra::recon::synthesis {
namespace {

// L-BFGS's memory (Ceres' default rank), also the window over which the stop judges the gains.
constexpr int kLbfgsMemory = 20;

// Median distance from each wall point to its nearest neighbour.
double WallSpacing(const ScanGeometry& g) {
  const auto& p = g.is_confocal() || g.sensor_points.size() > 1 ? g.sensor_points : g.laser_points;
  std::vector<double> nn;
  for (size_t i = 0; i < p.size(); ++i) {
    double best = INFINITY;
    for (size_t j = 0; j < p.size(); ++j)
      if (j != i) best = std::min(best, (p[i] - p[j]).norm());
    if (std::isfinite(best) && best > 0) nn.push_back(best);
  }
  if (nn.empty()) return 0.0;
  return Median(nn);
}

// The unconstrained parameters Ceres sees: centres in units of sigma0 (so every parameter is of order one
// and L-BFGS's first step is sensible), u and v as they are; with per-blob albedo the log albedos follow.
class BlobCost final : public ceres::FirstOrderFunction {
 public:
  BlobCost(SynthesisObjective* objective, int blobs, double sigma0)
      : objective_(objective),
        blobs_(blobs),
        sigma0_(sigma0),
        albedo_(objective->options().per_blob_albedo) {}
  bool Evaluate(const double* p, double* cost, double* gradient) const override {
    std::vector<double> theta(p, p + NumParameters());
    const size_t shape = static_cast<size_t>(blobs_) * kParamsPerBlob;
    for (size_t i = 0; i < shape; ++i)
      if (i % kParamsPerBlob < 3) theta[i] *= sigma0_;
    std::vector<double> g;
    const BlobField field = BlobField::FromParameters(theta.data(), blobs_, sigma0_, 1.0,
                                                      albedo_ ? theta.data() + shape : nullptr);
    if (!objective_->Evaluate(field, cost, gradient ? &g : nullptr).ok()) return false;
    if (gradient)
      for (size_t i = 0; i < g.size(); ++i)
        gradient[i] = g[i] * (i < shape && i % kParamsPerBlob < 3 ? sigma0_ : 1.0);
    return std::isfinite(*cost);
  }
  int NumParameters() const override { return blobs_ * (kParamsPerBlob + (albedo_ ? 1 : 0)); }

 private:
  SynthesisObjective* objective_;
  int blobs_;
  double sigma0_;
  bool albedo_;
};

// The significance stop (significance_stop.h) as Ceres' callback.
class StopWhenInsignificant final : public ceres::IterationCallback {
 public:
  explicit StopWhenInsignificant(SignificanceStop* stop) : stop_(stop) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (s.iteration == 0) return ceres::SOLVER_CONTINUE;
    return stop_->Converged(s.cost_change) ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  SignificanceStop* stop_;
};

// Moves each blob along z so that the level set's front above it lies at its target depth (two passes:
// neighbours move too).
void PlaceFronts(std::vector<Blob>* blobs, const std::vector<double>& target, double sigma0) {
  for (int pass = 0; pass < 3; ++pass) {
    const BlobField field(*blobs, sigma0);
    std::vector<double> shift(blobs->size(), 0.0);
    for (size_t i = 0; i < blobs->size(); ++i) {
      const Blob& b = (*blobs)[i];
      const double zf = FrontDepth(field, b.centre.x(), b.centre.y(), b.centre.z() - 4 * sigma0, b.centre.z(),
                                   0.05 * sigma0);
      if (std::isfinite(zf)) shift[i] = target[i] - zf;
    }
    for (size_t i = 0; i < blobs->size(); ++i) (*blobs)[i].centre.z() += shift[i];
  }
}

struct LevelReport {
  int level = 0, time_downsample = 1, blobs_in = 0, blobs_pruned = 0, blobs_added = 0, blobs_grown = 0;
  int blobs_split = 0;
  int iterations = 0;
  bool refit = false;  // the last level fitted again after its moves
  double mesh_spacing_m = 0, cost_initial = 0, cost_final = 0, seconds = 0;
  double window_gain = 0;  // deviance units gained over the last kLbfgsMemory iterations (the stop's test)
  std::string termination;
  nlohmann::json ToJson() const {
    return {{"level", level},
            {"refit", refit},
            {"time_downsample", time_downsample},
            {"mesh_spacing_m", mesh_spacing_m},
            {"blobs", blobs_in},
            {"pruned", blobs_pruned},
            {"added", blobs_added},
            {"grown", blobs_grown},
            {"split", blobs_split},
            {"iterations", iterations},
            {"cost_initial", cost_initial},
            {"cost_final", cost_final},
            {"window_gain", window_gain},
            {"seconds", seconds},
            {"termination", termination}};
  }
};

// Blobs whose centre lies outside the surface (the field there below half the level) only dent the
// surface; they are removed.
std::vector<Blob> Prune(const BlobField& field) {
  std::vector<Blob> kept;
  for (const Blob& b : field.blobs())
    if (field.Value(b.centre) >= 0.5 * field.level()) kept.push_back(b);
  return kept;
}

// Blobs where the residual shows light the model lacks: the positive residual max(0, y - mu) is
// reconstructed with the baseline method and a blob is put (its front at the surface found) wherever that
// surface has no blob within one seed spacing. Only when the positive residual is significant: above twice
// what Poisson noise alone leaves, sum_b sqrt(mu_b / (2 pi)) (the mean positive part of a N(0, mu) draw).
Result<std::vector<Blob>> AddFromResidual(const BlobField& field, const Capture& observed,
                                          const std::vector<float>& predicted, ReconstructionMethod* baseline,
                                          const ReconOptions& options, double spacing, double front_offset,
                                          double weight, int max_new) {
  std::vector<Blob> added;
  Capture residual = observed;
  residual.sensor_model.reset();
  residual.raw_counts.clear();
  double excess = 0, noise = 0;
  for (size_t i = 0; i < residual.histograms.size(); ++i) {
    const double r = observed.histograms[i] - predicted[i];
    residual.histograms[i] = static_cast<float>(std::max(0.0, r));
    excess += std::max(0.0, r);
    noise += std::sqrt(std::max(0.0f, predicted[i]) / (2 * M_PI));
  }
  if (excess < 2 * noise || max_new <= 0) return added;
  ReconOptions ro = options;
  ro.use_sensor_model = false;
  auto vol = baseline->Reconstruct(residual, ro, nullptr);
  if (!vol.ok()) return vol.status().WithContext("synthesis: residual reconstruction");
  SurfaceOptions so;
  so.threshold = 0.5;
  const DepthMap d = ExtractDepthMap(*vol, so);
  struct Candidate {
    float strength;
    Eigen::Vector3d centre;
  };
  std::vector<Candidate> cand;
  for (int ix = 0; ix < vol->nx; ++ix)
    for (int iy = 0; iy < vol->ny; ++iy) {
      const int col = ImageCol(ix, vol->nx), row = ImageRow(iy, vol->ny);
      const float z = d.depth.at(col, row);
      if (std::isfinite(z))
        cand.push_back({d.intensity.at(col, row), Eigen::Vector3d(vol->x[ix], vol->y[iy], z + front_offset)});
    }
  std::sort(cand.begin(), cand.end(),
            [](const Candidate& a, const Candidate& b) { return a.strength > b.strength; });
  const double sigma = 0.6 * field.sigma0();
  double albedo = 0;  // the blobs' mean (1 without per-blob albedo)
  for (const Blob& b : field.blobs()) albedo += b.albedo / field.num_blobs();
  for (const Candidate& c : cand) {
    if (static_cast<int>(added.size()) >= max_new) break;
    bool near = false;
    for (const Blob& b : field.blobs()) near = near || (b.centre - c.centre).norm() < spacing;
    for (const Blob& b : added) near = near || (b.centre - c.centre).norm() < spacing;
    if (!near) added.push_back({c.centre, sigma, weight, albedo > 0 ? albedo : 1.0});
  }
  return added;
}

// Median of centre z minus front depth over the blobs (how far behind the surface the centres sit).
double MedianFrontOffset(const BlobField& field) {
  std::vector<double> off;
  for (const Blob& b : field.blobs()) {
    const double zf = FrontDepth(field, b.centre.x(), b.centre.y(), b.centre.z() - 4 * field.sigma0(),
                                 b.centre.z(), 0.05 * field.sigma0());
    if (std::isfinite(zf)) off.push_back(b.centre.z() - zf);
  }
  if (off.empty()) return 0.5 * field.sigma0();
  return Median(off);
}

// The wall-facing band of the level set on `grid`'s voxels: along each column (x, y), wherever the column
// enters the surface (f rises through the level going away from the wall: a front face), cos(angle of
// grad f to +z) times a Gaussian of the distance along z to that crossing, in units of the voxel depth.
// The distance is taken along the column, not to the nearest surface point, so that a column passing
// beside the surface's rim gets nothing (the depth map then holds surface exactly where the ray from the
// wall point meets the fitted surface, as ray casting its mesh does).
Volume FrontBand(const BlobField& field, const Volume& grid) {
  Volume v = grid;
  std::fill(v.values.begin(), v.values.end(), 0.0f);
  const double dz = std::max(v.voxel_size_z(), 1e-4);
  const Bounds sb = field.SupportBounds();
  const double z0 = std::max(sb.zmin, v.z.front() - 4 * dz), z1 = std::min(sb.zmax, v.z.back() + 4 * dz);
  const double step = 0.25 * dz;
#pragma omp parallel for schedule(dynamic, 1)
  for (int ix = 0; ix < v.nx; ++ix)
    for (int iy = 0; iy < v.ny; ++iy) {
      const double x = v.x[ix], y = v.y[iy];
      if (x < sb.xmin || x > sb.xmax || y < sb.ymin || y > sb.ymax || !(z1 > z0)) continue;
      double prev_z = z0, prev_f = field.Value(Eigen::Vector3d(x, y, z0));
      for (double z = z0 + step; z <= z1 + 0.5 * step; z += step) {
        const double f = field.Value(Eigen::Vector3d(x, y, z));
        if (prev_f <= field.level() && f > field.level()) {
          double lo = prev_z, hi = z;
          for (int it = 0; it < 30; ++it) {
            const double mid = 0.5 * (lo + hi);
            (field.Value(Eigen::Vector3d(x, y, mid)) > field.level() ? hi : lo) = mid;
          }
          const double zc = 0.5 * (lo + hi);
          Eigen::Vector3d g;
          field.ValueAndGradient(Eigen::Vector3d(x, y, zc), &g);
          const double cosine = g.norm() > 0 ? std::max(0.0, g.z() / g.norm()) : 0.0;
          for (int iz = 0; iz < v.nz; ++iz) {
            const double d = (v.z[iz] - zc) / dz;
            if (std::abs(d) > 4) continue;
            float& out = v.at(ix, iy, iz);
            out = std::max(out, static_cast<float>((0.5 + 0.5 * cosine) * std::exp(-0.5 * d * d)));
          }
        }
        prev_z = z, prev_f = f;
      }
    }
  return v;
}

// Blobs added beyond the rim where the data ask for them (the "add" of the coarse to fine, tested by the
// objective itself): the residual seen through a baseline misses weak rim light (a sphere's flanks, at 60
// degrees to the wall, reflect a quarter of a facing patch's light), and seeds exist only where the baseline
// had surface. Each empty site of the seed lattice next to a rim blob (fewer than 8 neighbours) is tried
// with a copy of that blob moved there, at its depth, at the depth the line through the opposite neighbour
// extrapolates and at the depth the parabola through the two opposite neighbours extrapolates (curved
// surfaces recede at the rim, a sphere's ever faster); the best is kept when it lowers the objective. One
// render per distinct depth, within `max_renders`. Returns the renders made.
Result<int> GrowRim(SynthesisObjective* objective, double spacing, int max_passes, int max_renders,
                    BlobField* field) {
  int renders = 0;
  double value = 0;
  UMBRA_RETURN_IF_ERROR(objective->Evaluate(*field, &value, nullptr));
  ++renders;
  auto lateral = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return (a - b).head<2>().norm(); };
  for (int pass = 0; pass < max_passes; ++pass) {
    std::vector<Blob> blobs = field->blobs();
    const size_t before = blobs.size();
    auto occupied = [&](const Eigen::Vector3d& p) {
      for (const Blob& b : blobs)
        if (lateral(b.centre, p) < 0.75 * spacing) return true;
      return false;
    };
    std::vector<Blob> sites;                  // rim blobs' copies at the empty sites next to them
    std::vector<std::vector<double>> depths;  // the depths tried per site
    for (size_t i = 0; i < before; ++i) {
      int neighbours = 0;
      for (size_t j = 0; j < before; ++j)
        neighbours += j != i && lateral(blobs[i].centre, blobs[j].centre) < 1.5 * spacing;
      if (neighbours >= 8) continue;
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy) {
          if (dx == 0 && dy == 0) continue;
          const Eigen::Vector3d step(dx * spacing, dy * spacing, 0);
          Blob site = blobs[i];
          site.centre += step;
          bool taken = occupied(site.centre);
          for (const Blob& o : sites) taken = taken || lateral(o.centre, site.centre) < 0.75 * spacing;
          if (taken) continue;
          // The depths of the blobs one and two steps back along the line (NaN where there is none).
          double back[2] = {NAN, NAN};
          for (int k = 0; k < 2; ++k)
            for (size_t j = 0; j < before; ++j)
              if (lateral(blobs[j].centre, blobs[i].centre - (k + 1) * step) < 0.25 * spacing)
                back[k] = blobs[j].centre.z();
          const double z0 = site.centre.z();
          std::vector<double> tried = {z0};
          auto add = [&](double z) {  // unless within a tenth of the spacing of one already tried
            bool near = !std::isfinite(z);
            for (double t : tried) near = near || std::abs(z - t) < 0.1 * spacing;
            if (!near) tried.push_back(z);
          };
          add(2 * z0 - back[0]);                // the line through the blob and its neighbour
          add(3 * z0 - 3 * back[0] + back[1]);  // the parabola through three: a receding curved rim
          sites.push_back(site);
          depths.push_back(tried);
        }
    }
    for (size_t k = 0; k < sites.size() && renders + static_cast<int>(depths[k].size()) <= max_renders; ++k) {
      if (occupied(sites[k].centre)) continue;
      double best = value;
      Blob chosen;
      for (const double z : depths[k]) {
        Blob trial_blob = sites[k];
        trial_blob.centre.z() = z;
        std::vector<Blob> trial = blobs;
        trial.push_back(trial_blob);
        double v = 0;
        UMBRA_RETURN_IF_ERROR(objective->Evaluate(BlobField(trial, field->sigma0()), &v, nullptr));
        ++renders;
        if (v < best) best = v, chosen = trial_blob;
      }
      if (best < value) blobs.push_back(chosen), value = best;
    }
    if (blobs.size() == before) break;
    *field = BlobField(blobs, field->sigma0());
  }
  return renders;
}

// The per-blob albedos' start: a few multiplicative (Richardson-Lucy-like) updates a_i <- a_i sum y / sum mu
// over the blob's region of the data (blob_region.h), normalised to a median of 1, so that the fit does not
// first bend the shape of a darker part to explain its weaker light. One render per update.
Status StartAlbedos(SynthesisObjective* objective, BlobField* field) {
  const std::vector<float>& y = objective->observed().histograms;
  for (int update = 0; update < 3; ++update) {
    double value = 0;
    ObjectiveEvaluation ev;
    UMBRA_RETURN_IF_ERROR(objective->Evaluate(*field, &value, nullptr, &ev));
    std::vector<Blob> blobs = field->blobs();
    std::vector<double> ratio(blobs.size(), 1.0);
    for (size_t i = 0; i < blobs.size(); ++i) {
      double observed = 0, predicted = 0;
      ForEachBinOfBlob(objective->observed(), blobs[i], [&](size_t k) {
        observed += y[k];
        predicted += ev.predicted[k];
      });
      if (observed > 0 && predicted > 0) ratio[i] = observed / predicted;
    }
    for (size_t i = 0; i < blobs.size(); ++i) blobs[i].albedo *= ratio[i];
    std::vector<double> sorted;
    for (const Blob& b : blobs) sorted.push_back(b.albedo);
    const double median = Median(sorted);
    for (Blob& b : blobs) b.albedo /= median;
    *field = BlobField(blobs, field->sigma0(), field->level());
  }
  return Status::Ok();
}

}  // namespace

Status SynthesisOptions::Validate() const {
  if (sigma0_m < 0) return InvalidArgumentError("synthesis: sigma0 must be > 0 (or 0 for the default)");
  if (levels < 1 || levels > 4) return InvalidArgumentError("synthesis: levels must be in 1..4");
  if (iterations_per_level < 0) return InvalidArgumentError("synthesis: iterations must be >= 0");
  if (split_renders < 0) return InvalidArgumentError("synthesis: split renders must be >= 0");
  if (final_refits < -1)
    return InvalidArgumentError("synthesis: final refits must be >= 0 (or -1 for the default)");
  if (rim_growth_passes < 0) return InvalidArgumentError("synthesis: rim growth passes must be >= 0");
  if (max_blobs < 1) return InvalidArgumentError("synthesis: max_blobs must be >= 1");
  return Status::Ok();
}

nlohmann::json SynthesisParameters::ToJson() const {
  return {
      {"sigma0_m", sigma0_m}, {"eta", eta}, {"wall_spacing_m", wall_spacing_m}, {"bin_depth_m", bin_depth_m}};
}

namespace {
// Reports the optimiser's iterations over all levels as the "fit" stage.
class FitProgress : public ceres::IterationCallback {
 public:
  explicit FitProgress(ProgressCounter* counter) : counter_(counter) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (s.iteration > 0) counter_->Add();
    return ceres::SOLVER_CONTINUE;
  }

 private:
  ProgressCounter* counter_;
};
}  // namespace

SynthesisMethod::SynthesisMethod(SynthesisOptions options) : options_(std::move(options)) {}
SynthesisMethod::~SynthesisMethod() = default;

Result<Volume> SynthesisMethod::Reconstruct(const Capture& input, const ReconOptions& options,
                                            ReconSummary* summary_out) {
  ReconSummary local_summary;
  ReconSummary* summary = summary_out ? summary_out : &local_summary;
  UMBRA_RETURN_IF_ERROR(options.Validate());
  UMBRA_RETURN_IF_ERROR(options_.Validate());
  StageTimer timer;
  const int threads = ResolveThreadCount(options.threads);
  // A capture that states no sensor response gets one estimated from its counts (sensor_estimate.h).
  std::optional<Capture> estimated;
  SensorEstimate estimate;
  if (!input.sensor_model && options.use_sensor_model &&
      options_.sensor_estimate != SensorEstimateMode::kNone) {
    UMBRA_ASSIGN_OR_RETURN(estimate, EstimateBackground(input));
    estimated = input;
    estimated->sensor_model = estimate.model;
  }
  const Capture& capture = estimated ? *estimated : input;
  const ResponseFitOptions fit_options{options.gate_m, options.downsample, threads};
  // The response (full) becomes the capture's model twice: fitted on the seed surface (the baseline's
  // blobs, before any fit has bought part of the tail with surface) for the first level, and on the first
  // level's surface for the next ones (the seed's alone leaves the width and the share high, the first
  // level's alone the share low: docs/synthesis.md, Real data). Returns the fit's report.
  const bool estimate_response = estimated && options_.sensor_estimate == SensorEstimateMode::kFull;
  const auto response_on = [&](SynthesisObjective& o) -> Result<nlohmann::json> {
    UMBRA_ASSIGN_OR_RETURN(const LevelSetMesh mesh, o.MeshOf(field_));
    UMBRA_ASSIGN_OR_RETURN(const SensorEstimate response,
                           FitResponse(capture, mesh.mesh, estimate, fit_options));
    estimated->sensor_model = response.model;
    return response.report;
  };

  // Parameters from the capture.
  SynthesisParameters par;
  par.wall_spacing_m = WallSpacing(capture.geometry);
  par.bin_depth_m = 0.5 * capture.time.bin_width_m();
  // Fine scans have more points than blobs (max_blobs): the blobs' spacing then bounds the size instead.
  Eigen::Vector3d wlo =
      capture.geometry.sensor_points.empty() ? Eigen::Vector3d::Zero() : capture.geometry.sensor_points[0];
  Eigen::Vector3d whi = wlo;
  for (const auto& p : capture.geometry.sensor_points) wlo = wlo.cwiseMin(p), whi = whi.cwiseMax(p);
  const double blob_spacing = std::sqrt((whi.x() - wlo.x()) * (whi.y() - wlo.y()) / options_.max_blobs);
  par.sigma0_m = options_.sigma0_m > 0 ? options_.sigma0_m : std::max(par.wall_spacing_m, blob_spacing);
  if (!(par.sigma0_m > 0))
    return InvalidArgumentError("synthesis: cannot derive sigma0 (the wall points have no spacing)");

  SynthesisObjectiveOptions oo;
  oo.loss = options_.loss;
  oo.projected_area = options_.projected_area;
  oo.material = options_.material;
  oo.per_blob_albedo = options_.per_blob_albedo;
  oo.threads = threads;
  oo.use_sensor_model = options.use_sensor_model;
  oo.gate_m = options.gate_m;
  oo.time_downsample = options.downsample;
  oo.eta = 0;  // set below once D0 is known
  UMBRA_ASSIGN_OR_RETURN(auto probe, SynthesisObjective::Make(capture, oo));
  {
    // Noise share of the no-surface deviance: an exact model leaves about one unit of deviance per bin
    // with counts (Poisson), i.e. bins / D0 of the normalised objective.
    long counted = 0;
    for (float v : capture.histograms) counted += v > 0;
    par.eta = options_.eta >= 0
                  ? options_.eta
                  : std::clamp(static_cast<double>(counted) / probe->no_surface_deviance(), 1e-5, 1e-1);
  }
  probe.reset();

  // Initialisation from a baseline's depth map.
  // The baseline also reconstructs the residual (blob additions) and gives the output raster.
  const bool own_seeds = options_.initialisation == "first-return";
  const std::string init = !options_.initialisation.empty() && !own_seeds ? options_.initialisation
                           : capture.geometry.is_confocal()               ? "lct"
                                                                          : "fbp";
  UMBRA_ASSIGN_OR_RETURN(auto baseline, MakeMethod(init));
  ReconOptions bo = options;
  // The baseline sees the bins the objective fits: all after --gate. Its automatic gate would take the
  // brightest light within the pair distance + 0.3 m of path for the wall's direct return (which the
  // model has no term for, so real captures need --gate anyway): with one laser and a 16 x 16 sensor grid
  // that is the front of an object nearer than about 0.37 m (the 0.42 m sphere's), which then has no seed.
  bo.auto_gate = false;
  ReconSummary bsum;
  auto bvol = baseline->Reconstruct(capture, bo, &bsum);
  if (!bvol.ok()) return bvol.status().WithContext("synthesis: initial baseline");
  SurfaceOptions seed_surface;
  seed_surface.threshold = options_.init_threshold;
  const DepthMap depth = ExtractDepthMap(*bvol, seed_surface);
  // Seeds: the baseline's surface points on a lattice of at most max_blobs sites, or, where the baseline
  // found no surface (coarse scans or bins; or when asked for), the capture's own first returns.
  std::vector<Eigen::Vector3d> seeds;
  double seed_spacing = 0;
  std::string seeded_from = init;
  if (!own_seeds) {
    int found = 0;
    for (float z : depth.depth.pixels) found += std::isfinite(z);
    const int stride =
        static_cast<int>(std::ceil(std::sqrt(static_cast<double>(found) / options_.max_blobs)));
    seed_spacing = std::max(bvol->voxel_size_x(), bvol->voxel_size_y()) * std::max(1, stride);
    for (int ix = 0; found > 0 && ix < bvol->nx; ix += stride)
      for (int iy = 0; iy < bvol->ny; iy += stride) {
        const float z = depth.depth.at(ImageCol(ix, bvol->nx), ImageRow(iy, bvol->ny));
        if (std::isfinite(z)) seeds.emplace_back(bvol->x[ix], bvol->y[iy], z);
      }
  }
  if (seeds.empty()) {
    std::vector<FirstReturnSeed> first = FirstReturnSeeds(capture);
    std::stable_sort(first.begin(), first.end(),
                     [](const FirstReturnSeed& a, const FirstReturnSeed& b) { return a.signal > b.signal; });
    if (static_cast<int>(first.size()) > options_.max_blobs) first.resize(options_.max_blobs);
    for (const FirstReturnSeed& f : first) seeds.push_back(f.point);
    seed_spacing = par.sigma0_m;
    seeded_from = "first-return";
  }
  if (seeds.empty())
    return InvalidArgumentError(
        "synthesis: neither the baseline reconstruction nor the capture's first returns show a surface");
  std::vector<Blob> blobs;
  std::vector<double> target;
  const double sigma = 0.6 * par.sigma0_m;
  // Alone, a blob's level set is a sphere of half the seed spacing.
  const double weight = std::exp(0.125 * seed_spacing * seed_spacing / (sigma * sigma));
  for (const Eigen::Vector3d& p : seeds) {
    blobs.push_back({p + Eigen::Vector3d(0, 0, 0.5 * seed_spacing), sigma, weight});
    target.push_back(p.z());
  }
  PlaceFronts(&blobs, target, par.sigma0_m);
  field_ = BlobField(blobs, par.sigma0_m);
  summary->AddTiming("baseline", timer.Lap());

  // Coarse to fine.
  double render_s = 0, gradient_s = 0, meshing_s = 0, loss_s = 0, solver_s = 0, contributions = 0;
  long renders = 0, gradients = 0, iterations = 0;
  std::vector<LevelReport> reports;
  // By default a seed lattice finer than sigma0 (fbp's 1 cm raster on a 16 x 16 scan) gets one round of
  // moves after the last level, whose rim growth steps by that lattice (below), and the refit that judges it.
  const bool fine_lattice = seed_spacing < 0.99 * par.sigma0_m;
  const int final_refits = options_.final_refits >= 0 ? options_.final_refits : fine_lattice ? 1 : 0;
  ProgressCounter fit_progress(
      options.progress, "fit",
      static_cast<long>(options_.levels + final_refits) * options_.iterations_per_level);
  FitProgress fit_callback(&fit_progress);
  std::unique_ptr<SynthesisObjective> objective;
  ObjectiveEvaluation final_eval;
  // Fits: one per level, then the last level again after each round of moves that changed the field, at
  // most final_refits times (the moves at the finest level need a refit to be judged against the others).
  const int last_level = options_.levels - 1;
  for (int fit = 0; fit <= last_level + final_refits; ++fit) {
    const int level = std::min(fit, last_level);
    LevelReport rep;
    rep.level = level;
    rep.refit = fit > level;
    int ds = 1 << (2 * (options_.levels - 1 - level));
    while (ds > 1 && capture.time.bins / (ds * options.downsample) < 32) ds /= 2;
    ds *= options.downsample;
    rep.time_downsample = ds;
    rep.mesh_spacing_m = par.sigma0_m * (level == options_.levels - 1 ? 0.35 : 0.5);
    oo.eta = par.eta;
    oo.time_downsample = ds;
    oo.mesh_spacing = rep.mesh_spacing_m;
    oo.path_tolerance_bins = level == options_.levels - 1 ? 0.25 : 0.5;
    UMBRA_ASSIGN_OR_RETURN(objective, SynthesisObjective::Make(capture, oo));
    if (estimate_response && fit == 0) {  // on the seed surface, for the first level
      UMBRA_ASSIGN_OR_RETURN(const nlohmann::json seed, response_on(*objective));
      estimate.report.update(seed);  // the top level's values: the response the last level used
      estimate.report["on_the_seed"] = seed;
      UMBRA_ASSIGN_OR_RETURN(objective, SynthesisObjective::Make(capture, oo));
    }
    if (level == 0 && options_.per_blob_albedo) UMBRA_RETURN_IF_ERROR(StartAlbedos(objective.get(), &field_));
    rep.blobs_in = field_.num_blobs();
    std::vector<double> p = field_.Parameters();
    const size_t shape = p.size();
    for (size_t i = 0; i < shape; ++i)
      if (i % kParamsPerBlob < 3) p[i] /= par.sigma0_m;
    if (options_.per_blob_albedo) {
      const std::vector<double> beta = field_.LogAlbedos();
      p.insert(p.end(), beta.begin(), beta.end());
    }
    ceres::GradientProblem problem(new BlobCost(objective.get(), field_.num_blobs(), par.sigma0_m));
    ceres::GradientProblemSolver::Options so;
    so.line_search_direction_type = ceres::LBFGS;
    so.max_num_iterations = options_.iterations_per_level;
    // The stop is the significance rule's (significance_stop.h): Ceres' relative function tolerance fires
    // on one stalled iteration (|dJ|/J < 1e-5 is a fraction of one unit of deviance on these captures)
    // while the next ones still gain thousands of units; it stopped the spheres' levels early.
    so.function_tolerance = 0;
    so.max_lbfgs_rank = kLbfgsMemory;
    so.gradient_tolerance = 1e-9;
    so.parameter_tolerance = 1e-7;
    so.logging_type = ceres::SILENT;
    SignificanceStop stop(1.0 / objective->no_surface_deviance(), kLbfgsMemory);
    StopWhenInsignificant converged(&stop);
    so.callbacks.push_back(&converged);
    so.callbacks.push_back(&fit_callback);
    ceres::GradientProblemSolver::Summary ss;
    const double t_level = timer.Total();
    ceres::Solve(so, problem, p.data(), &ss);
    if (ss.termination_type == ceres::FAILURE)
      return InternalError(fmt::format("synthesis: the optimiser failed at level {}: {}", level, ss.message));
    for (size_t i = 0; i < shape; ++i)
      if (i % kParamsPerBlob < 3) p[i] *= par.sigma0_m;
    field_ = BlobField::FromParameters(p.data(), field_.num_blobs(), par.sigma0_m, 1.0,
                                       options_.per_blob_albedo ? p.data() + shape : nullptr);
    rep.iterations = static_cast<int>(ss.iterations.size()) - 1;
    rep.cost_initial = ss.initial_cost;
    rep.cost_final = ss.final_cost;
    rep.termination = ss.message;
    rep.window_gain = stop.WindowGainUnits();
    iterations += rep.iterations;

    // Prune, add, grow and split, except after the last fit (the result is the optimum just found).
    bool changed = false;
    if (fit < last_level + final_refits) {
      double value = 0;
      ObjectiveEvaluation ev;
      UMBRA_RETURN_IF_ERROR(objective->Evaluate(field_, &value, nullptr, &ev));
      std::vector<Blob> kept = Prune(field_);
      rep.blobs_pruned = field_.num_blobs() - static_cast<int>(kept.size());
      const BlobField pruned(kept, par.sigma0_m);
      const int room = std::max(0, options_.max_blobs - static_cast<int>(kept.size()));
      UMBRA_ASSIGN_OR_RETURN(std::vector<Blob> added,
                             AddFromResidual(pruned, objective->observed(), ev.predicted, baseline.get(), bo,
                                             seed_spacing, MedianFrontOffset(pruned), weight, room));
      rep.blobs_added = static_cast<int>(added.size());
      kept.insert(kept.end(), added.begin(), added.end());
      if (kept.empty()) return InvalidArgumentError("synthesis: every blob was pruned (no surface fits)");
      field_ = BlobField(kept, par.sigma0_m);
      // Beyond the rim, within the level's own cost in renders (a gradient costs about 5.5). Between levels
      // by steps of at least sigma0 (the lateral resolution of the scan): the coarse levels end far from
      // their optimum (the one-laser plate's level 0 still gained 250,000 deviance units in its last 20
      // iterations), so that any blob past the rim buys a share of that and a step of fbp's 1.9 cm lattice
      // grew a ring of excess there. After the last level the fit is converged and its mesh (0.35 sigma0,
      // 1.3 cm) resolves the seed lattice's step: a sphere's flanks, steeper than 67 degrees in the outer
      // centimetre, are grown by it where the data ask for more surface.
      const ObjectiveCounters& c = objective->counters();
      const int before = field_.num_blobs();
      const double step = fit >= last_level ? seed_spacing : std::max(seed_spacing, par.sigma0_m);
      UMBRA_RETURN_IF_ERROR(GrowRim(objective.get(), step, options_.rim_growth_passes,
                                    static_cast<int>(c.renders + 5 * c.gradients), &field_)
                                .status());
      rep.blobs_grown = field_.num_blobs() - before;
      if (options_.split_renders > 0) {
        BlobSplitOptions split;
        split.max_renders = options_.split_renders;
        split.max_blobs = options_.max_blobs;
        UMBRA_ASSIGN_OR_RETURN(const BlobSplitReport sr,
                               SplitWhereResidualIsLarge(objective.get(), split, &field_));
        rep.blobs_split = sr.split;
      }
      changed = rep.blobs_pruned + rep.blobs_added + rep.blobs_grown + rep.blobs_split > 0;
    }
    const ObjectiveCounters& c = objective->counters();
    render_s += c.render_s, gradient_s += c.gradient_s, meshing_s += c.meshing_s, loss_s += c.loss_s;
    renders += c.renders, gradients += c.gradients, contributions += c.contributions;
    rep.seconds = timer.Total() - t_level;
    solver_s += rep.seconds - c.render_s - c.gradient_s - c.meshing_s - c.loss_s;
    reports.push_back(rep);
    if (estimate_response && fit == 0 && level < last_level) {  // on the first level's surface, for the next
      UMBRA_ASSIGN_OR_RETURN(const nlohmann::json report, response_on(*objective));
      estimate.report.update(report);
    }
    if (level == last_level && !changed) break;  // nothing moved: refitting would find the same optimum
  }
  timer.Lap();
  // Rim blobs the data do not support (two passes: the outer rim, then the one it uncovers), within the
  // loop's own cost in renders (a gradient costs about 5.5): at most about doubling the fit's time.
  const int blobs_before_rim = field_.num_blobs();
  RimPruningOptions rim_options;
  rim_options.spacing = seed_spacing;
  rim_options.max_trials = static_cast<int>(renders + 5 * gradients);
  UMBRA_ASSIGN_OR_RETURN(const RimPruningReport rim,
                         PruneUnsupportedRim(objective.get(), rim_options, &field_));
  const int rim_renders = rim.full_renders + rim.partial_renders;
  renders += rim_renders;
  const double rim_s = timer.Lap();
  double value = 0;
  UMBRA_RETURN_IF_ERROR(objective->Evaluate(field_, &value, nullptr, &final_eval));
  ++renders;
  timer.Lap();

  // Outputs.
  surface_ = final_eval.mesh.mesh;
  field_samples_ = final_eval.mesh.samples;
  observed_ = objective->observed();
  predicted_ = objective->observed();
  predicted_.histograms = final_eval.predicted;
  predicted_.raw_counts.clear();
  predicted_.provenance = {{"method", "synthesis"}, {"what", "rendered histograms of the fitted surface"}};
  Volume grid = *bvol;
  if (options.volume) grid = Volume::Zeros(*options.volume, bvol->nx, bvol->ny, bvol->nz);
  Volume out = FrontBand(field_, grid);
  if (options_.per_blob_albedo) {
    albedo_map_ = FrontAlbedoMap(field_, grid);
    albedo_grid_ = grid;
    albedo_grid_.values.clear();
  }
  const double fit_s = render_s + gradient_s;

  summary->method = "synthesis";
  summary->noise_free_volume = true;
  summary->threads = threads;
  summary->AddTiming("render", render_s);
  summary->AddTiming("gradient", gradient_s);
  summary->AddTiming("meshing", meshing_s);
  summary->AddTiming("loss", loss_s);
  summary->AddTiming("solver", solver_s);
  summary->AddTiming("rim_prune", rim_s);
  summary->AddTiming("output", timer.Lap());
  summary->AddTiming("total", timer.Total());
  summary->parameters = par.ToJson();
  summary->parameters["loss"] = SynthesisLossName(options_.loss);
  summary->parameters["levels"] = options_.levels;
  summary->parameters["final_refits"] = final_refits;
  summary->parameters["iterations_per_level"] = options_.iterations_per_level;
  summary->parameters["initialisation"] = seeded_from;
  nlohmann::json levels = nlohmann::json::array();
  for (const auto& r : reports) levels.push_back(r.ToJson());
  summary->fit = {
      {"residual", final_eval.data_term},
      {"objective", final_eval.value},
      {"scale", final_eval.scale},
      {"iterations", iterations},
      {"renders", renders},
      {"gradients", gradients},
      {"blobs", field_.num_blobs()},
      {"rim_pruned", blobs_before_rim - field_.num_blobs()},
      {"rim_renders", rim_renders},
      {"rim_full_renders", rim.full_renders},
      {"rim_rendered_faces", rim.rendered_faces},
      {"triangles", surface_.num_faces()},
      {"renders_per_s", fit_s > 0 ? (renders - rim_renders + gradients) / fit_s : 0.0},  // in the loop
      {"contributions_per_s", fit_s > 0 ? contributions / fit_s : 0.0},
      {"levels", levels}};
  if (options_.per_blob_albedo && field_.num_blobs() > 0) {  // the albedos' spread (relative: see Blob)
    std::vector<double> a;
    for (const Blob& b : field_.blobs()) a.push_back(b.albedo);
    std::sort(a.begin(), a.end());
    const auto quantile = [&a](double q) { return a[static_cast<size_t>(q * (a.size() - 1) + 0.5)]; };
    summary->fit["blob_albedo"] = {{"min", a.front()},
                                   {"p05", quantile(0.05)},
                                   {"median", quantile(0.5)},
                                   {"p95", quantile(0.95)},
                                   {"max", a.back()}};
  }
  summary->used = bsum.used;
  if (estimated) {  // the baseline saw the estimate as the capture's model
    if (options_.sensor_estimate == SensorEstimateMode::kFull && options_.levels > 1) {
      // Would a second round change the response? Fitted again on the final surface, reported only.
      UMBRA_ASSIGN_OR_RETURN(const SensorEstimate again,
                             FitResponse(capture, surface_, estimate, fit_options));
      estimate.report["on_the_final_surface"] = again.report;
    }
    summary->parameters["sensor_estimate"] = estimate.report;
    summary->parameters["sensor_estimate"]["mode"] = SensorEstimateModeName(options_.sensor_estimate);
    summary->used["sensor_model"]["present"] = false;
    summary->used["sensor_model"]["estimated"] = true;
  }
  return out;
}

Status SynthesisMethod::WriteExtraOutputs(const std::string& dir, const PreviewOptions& previews) const {
  namespace fs = std::filesystem;
  if (predicted_.histograms.empty()) return InvalidArgumentError("synthesis: nothing reconstructed yet");
  UMBRA_RETURN_IF_ERROR(WritePly(surface_, (fs::path(dir) / "level_set.ply").string()));
  UMBRA_RETURN_IF_ERROR(WriteVolume(field_samples_, (fs::path(dir) / "field.h5").string()));
  UMBRA_RETURN_IF_ERROR(WriteCapture(predicted_, (fs::path(dir) / "predicted.h5").string()));

  // Streaks of one scan row (the middle row of the grid, x ascending): observed | predicted | residual
  // (blue below, red above the model). Without a grid: the first 64 measurements in order.
  const ScanGeometry& g = predicted_.geometry;
  std::vector<int> row;
  std::vector<double> x;
  const bool sensor_row = g.sensor_grid.count() > 1;
  const GridSize grid = sensor_row ? g.sensor_grid : g.laser_grid;
  const bool grid_row = grid.count() > 1 && grid.count() <= g.num_measurements();
  if (grid_row)
    for (int ix = 0; ix < grid.nx; ++ix) {
      const int m = ix * grid.ny + grid.ny / 2;
      row.push_back(m);
      x.push_back(sensor_row ? g.sensor_points[g.pair(m).sensor].x() : g.laser_points[g.pair(m).laser].x());
    }
  else
    for (int m = 0; m < std::min(64, g.num_measurements()); ++m) row.push_back(m), x.push_back(m);
  // The bins that hold signal (with a margin), so that the streaks fill the picture.
  const int bins = predicted_.time.bins, w = static_cast<int>(row.size());
  int first = bins, last = -1;
  for (int m : row)
    for (int b = 0; b < bins; ++b)
      if (predicted_.histograms[static_cast<size_t>(m) * bins + b] >
          1.5 * predicted_.histograms[static_cast<size_t>(m) * bins])  // above the background level
        first = std::min(first, b), last = std::max(last, b);
  if (last < first) first = 0, last = bins - 1;
  const int margin = std::max(8, (last - first) / 4);
  first = std::max(0, first - margin), last = std::min(bins - 1, last + margin);
  const int height = last - first + 1;
  Image observed = Image::Zeros(w, height), predicted = observed, residual = observed;
  for (int k = 0; k < w; ++k)
    for (int b = first; b <= last; ++b) {
      const size_t i = static_cast<size_t>(row[k]) * bins + b;
      observed.at(k, b - first) = observed_.histograms[i];
      predicted.at(k, b - first) = predicted_.histograms[i];
      residual.at(k, b - first) = observed_.histograms[i] - predicted_.histograms[i];
    }
  // Robust ranges (99.5th percentiles) so that a few hot bins do not darken the picture.
  RobustRangeOptions robust;
  robust.lo_quantile = 0, robust.hi_quantile = 0.995, robust.pad = 0;
  std::vector<float> both = observed.pixels, size_of_residual = residual.pixels;
  both.insert(both.end(), predicted.pixels.begin(), predicted.pixels.end());
  for (float& r : size_of_residual) r = std::abs(r);
  const double vmax = std::max(RobustRange(both, robust).hi, 1e-30);
  const double rmax = std::max(RobustRange(size_of_residual, robust).hi, 1e-30);
  const ColourScale counts{Colormap::kInferno, 0.0, vmax, "counts per bin"};
  const PictureView view = grid_row ? previews.view : PictureView::kBehind;  // measurements in their order
  ImageFigure f{previews.title.empty() ? "synthesis: one scan row" : previews.title + ": one scan row", {}};
  for (auto [image, name] : {std::pair{&observed, "observed"}, std::pair{&predicted, "predicted"}}) {
    f.panels.push_back(StreakPanel(*image, x, predicted_.time, first, view, counts));
    f.panels.back().title = name;
  }
  f.panels.push_back(StreakPanel(residual, x, predicted_.time, first, view,
                                 {Colormap::kCoolWarm, -rmax, rmax, "observed - predicted (counts)"}));
  f.panels.back().title = "residual";
  if (!grid_row)
    for (ImagePanel& p : f.panels) p.x = {"measurement", -0.5, w - 0.5};
  UMBRA_RETURN_IF_ERROR(WriteImageFigure((fs::path(dir) / "streaks.png").string(), f));
  if (albedo_map_.pixels.empty()) return Status::Ok();
  // The fitted albedo (relative: the objective's global scale holds the absolute level) over its robust
  // range (1st to 99th percentile).
  robust.lo_quantile = 0.01, robust.hi_quantile = 0.99;
  const ValueRange range = RobustRange(albedo_map_.pixels, robust);
  const ColourScale albedo{Colormap::kInferno, range.lo, std::max(range.hi, range.lo + 1e-6),
                           "albedo (relative)"};
  return WriteImageFigure(
      (fs::path(dir) / "albedo.png").string(),
      {previews.title.empty() ? "synthesis: albedo at the surface"
                              : previews.title + ": albedo at the surface",
       {WallMapPanel(albedo_map_, albedo_grid_.x, albedo_grid_.y, previews.view, albedo)}});
}

}  // namespace umbra::recon::synthesis
