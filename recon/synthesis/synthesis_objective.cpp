#include "recon/synthesis/synthesis_objective.h"
#include "core/wall_legs.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

namespace umbra::recon::synthesis {
namespace {

double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

const char* SynthesisLossName(SynthesisLoss loss) { return loss == SynthesisLoss::kL2 ? "l2" : "poisson"; }

Status SynthesisObjectiveOptions::Validate() const {
  if (!(eta >= 0)) return InvalidArgumentError("synthesis: eta must be >= 0");
  if (!(mesh_spacing > 0)) return InvalidArgumentError("synthesis: mesh spacing must be > 0");
  if (time_downsample < 1) return InvalidArgumentError("synthesis: time downsample must be >= 1");
  if (!(background_floor > 0)) return InvalidArgumentError("synthesis: background floor must be > 0");
  if (threads < 0) return InvalidArgumentError("synthesis: threads must be >= 0");
  if (!(gate_m >= 0)) return InvalidArgumentError("synthesis: gate must be >= 0 metres");
  return Status::Ok();
}

Capture DownsampleTime(const Capture& capture, int factor) {
  Capture out;
  out.geometry = capture.geometry;
  out.sensor_model = capture.sensor_model;
  out.time = capture.time;
  out.time.bins = capture.time.bins / factor;
  out.time.bin_width_s = capture.time.bin_width_s * factor;
  const int nm = capture.num_measurements();
  out.histograms.assign(static_cast<size_t>(nm) * out.time.bins, 0.0f);
  for (int m = 0; m < nm; ++m) {
    const auto in = capture.histogram(m);
    auto o = out.histogram(m);
    for (int b = 0; b < out.time.bins; ++b) {
      double sum = 0;
      for (int k = 0; k < factor; ++k) sum += in[b * factor + k];
      o[b] = static_cast<float>(sum);
    }
  }
  return out;
}

Result<std::unique_ptr<SynthesisObjective>> SynthesisObjective::Make(
    const Capture& capture, const SynthesisObjectiveOptions& options) {
  UMBRA_RETURN_IF_ERROR(options.Validate());
  UMBRA_RETURN_IF_ERROR(capture.Validate());
  const ScanGeometry& g = capture.geometry;
  // The hidden scene lies at z > 0 behind a relay wall near z = 0 facing +z (DESIGN.md 2): the blobs are
  // placed along +z from a baseline's depth map. The renderer takes any wall points, so calibrated and
  // irregular walls are fine (the galvo capture deviates by 3 cm); walls far from the plane or turned away
  // are not.
  constexpr double kWallToleranceM = 0.1, kMinNormalZ = 0.866;  // 10 cm, 30 degrees
  auto check_wall = [](const std::vector<Eigen::Vector3d>& p, const std::vector<Eigen::Vector3d>& n,
                       const char* what) -> Status {
    for (size_t i = 0; i < p.size(); ++i) {
      if (std::abs(p[i].z()) > kWallToleranceM || (i < n.size() && n[i].z() < kMinNormalZ))
        return InvalidArgumentError(
            fmt::format("synthesis needs a planar relay wall z = 0 with normal +z (within 10 cm and 30 "
                        "degrees); {} point "
                        "{} is at ({:.4f}, {:.4f}, {:.4f}) with normal ({:.3f}, {:.3f}, {:.3f})",
                        what, i, p[i].x(), p[i].y(), p[i].z(), n[i].x(), n[i].y(), n[i].z()));
    }
    return Status::Ok();
  };
  UMBRA_RETURN_IF_ERROR(check_wall(g.laser_points, g.laser_normals, "laser"));
  UMBRA_RETURN_IF_ERROR(check_wall(g.sensor_points, g.sensor_normals, "sensor"));

  std::unique_ptr<SynthesisObjective> o(new SynthesisObjective());
  o->options_ = options;
  o->observed_ = DownsampleTime(capture, options.time_downsample);
  if (!options.use_sensor_model) o->observed_.sensor_model.reset();
  const Capture& obs = o->observed_;
  const int nm = obs.num_measurements();
  o->y_.assign(obs.histograms.begin(), obs.histograms.end());
  o->used_.assign(o->y_.size(), 1);
  double total = 0;
  size_t used = 0;
  for (int m = 0; m < nm; ++m) {
    const double legs = WallLegsInTime(g, obs.time, m);
    for (int b = 0; b < obs.time.bins; ++b) {
      const size_t i = static_cast<size_t>(m) * obs.time.bins + b;
      double& v = o->y_[i];
      if (!std::isfinite(v) || v < 0) v = 0;
      if (BinEndsBeforeGate(obs.time, legs, b, options.gate_m)) {
        o->used_[i] = 0;
        v = 0;
        continue;
      }
      total += v;
      ++used;
    }
  }
  if (used == 0) return InvalidArgumentError("synthesis: the gate leaves no bins");
  if (!(total > 0))
    return InvalidArgumentError("synthesis: the capture has no signal (every histogram is zero)");

  o->gain_.assign(nm, 1.0);
  double background = 0;
  if (obs.sensor_model) {
    for (int m = 0; m < nm; ++m) o->gain_[m] = obs.sensor_model->gain_at(m);
    background = obs.sensor_model->background_counts_per_bin * options.time_downsample +
                 obs.sensor_model->DarkCountsPerBin(obs.time.bin_width_s);
  }
  o->background_ = std::max(background, options.background_floor * total / used);
  // Is there signal above the background at all? (Poisson: counts beyond b in excess of 5 sigma overall.)
  const double excess = total - o->background_ * used;
  if (!(excess > 5.0 * std::sqrt(o->background_ * used) && excess > 1e-6 * total))
    return InvalidArgumentError(fmt::format(
        "synthesis: the capture has no signal above its background ({:.4g} counts, {:.4g} expected from "
        "background and dark counts)",
        total, o->background_ * used));

  o->render_target_ = Capture::Zeros(obs.geometry, obs.time);
  o->render_target_.sensor_model = obs.sensor_model;
  sim::RenderOptions ro;
  ro.convolve_irf = obs.sensor_model.has_value();
  ro.path_tolerance_bins = options.path_tolerance_bins;
  ro.size_tolerance = options.size_tolerance;
  ro.threads = options.threads;
  ro.float_kernel = options.float_kernel;
  UMBRA_RETURN_IF_ERROR(ro.Validate());
  o->renderer_ = std::make_unique<sim::TransientRenderer>(ro);

  o->mesh_options_.spacing = options.mesh_spacing;
  o->mesh_options_.facing_points = g.laser_points;
  o->mesh_options_.facing_points.insert(o->mesh_options_.facing_points.end(), g.sensor_points.begin(),
                                        g.sensor_points.end());
  Eigen::Vector3d lo = o->mesh_options_.facing_points[0], hi = lo;
  for (const auto& p : o->mesh_options_.facing_points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  o->wall_area_ = std::max((hi.x() - lo.x()) * (hi.y() - lo.y()), 1e-4);
  o->d0_ = 1.0;
  std::vector<double> zero(o->y_.size(), 0.0);
  o->d0_ = o->Deviance(zero, 0.0, nullptr);
  if (!(o->d0_ > 0)) return InvalidArgumentError("synthesis: the capture has no signal above its background");
  return o;
}

double SynthesisObjective::SolveScale(const std::vector<double>& a) const {
  const double b = background_;
  double saa = 0, say = 0, sa = 0, sy = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!used_[i]) continue;
    saa += a[i] * a[i], say += a[i] * (y_[i] - b), sa += a[i], sy += y_[i];
  }
  if (!(sa > 0)) return 0.0;
  if (options_.loss == SynthesisLoss::kL2) return std::max(0.0, say / saa);
  // Poisson: F(s) = sum a (1 - y / (s a + b)) is increasing and concave in s; its root minimises D.
  auto F = [&](double s, double* dF) {
    double f = 0, d = 0;
    for (size_t i = 0; i < a.size(); ++i) {
      if (a[i] == 0 || !used_[i]) continue;
      const double mu = s * a[i] + b;
      f += a[i] * (1.0 - y_[i] / mu);
      d += a[i] * a[i] * y_[i] / (mu * mu);
    }
    *dF = d;
    return f;
  };
  double d;
  if (F(0.0, &d) >= 0) return 0.0;
  double lo = 0, hi = std::max(sy / sa, 1e-300);
  while (F(hi, &d) < 0) lo = hi, hi *= 2;
  double s = std::max(0.0, say / sa);  // the zero-background solution shifted by b, a starting guess
  if (!(s > lo && s < hi)) s = 0.5 * (lo + hi);
  for (int it = 0; it < 60; ++it) {
    const double f = F(s, &d);
    if (f < 0)
      lo = s;
    else
      hi = s;
    double next = d > 0 ? s - f / d : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - s) <= 1e-12 * s) return next;
    s = next;
  }
  return s;
}

double SynthesisObjective::Deviance(const std::vector<double>& a, double s,
                                    std::vector<double>* dD_da) const {
  const double b = background_;
  if (dD_da) dD_da->assign(a.size(), 0.0);
  double dev = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!used_[i]) continue;
    const double mu = s * a[i] + b, y = y_[i];
    dev += BinDeviance(i, mu);
    if (dD_da)
      (*dD_da)[i] = options_.loss == SynthesisLoss::kL2 ? -2.0 * s * (y - mu) : 2.0 * s * (1.0 - y / mu);
  }
  return dev / d0_;
}

double SynthesisObjective::ExpectedBinDeviance(size_t i, double mu) const {
  if (!used_[i]) return 0.0;
  if (options_.loss == SynthesisLoss::kL2) return mu;
  if (mu > 30) return 1.0 + 1.0 / (6.0 * mu);  // the deviance's Bartlett correction
  // sum_y P(y | mu) 2 [y ln(y / mu) - (y - mu)] over the y that carry the probability.
  double p = std::exp(-mu), e = 0;
  const int last = static_cast<int>(std::ceil(mu + 12.0 * std::sqrt(mu) + 12.0));
  for (int y = 0; y <= last; ++y) {
    e += p * 2.0 * ((y > 0 ? y * std::log(y / mu) : 0.0) - (y - mu));
    p *= mu / (y + 1);
  }
  return e;
}

double SynthesisObjective::BinDeviance(size_t i, double mu) const {
  if (!used_[i]) return 0.0;
  const double y = y_[i];
  if (options_.loss == SynthesisLoss::kL2) return (y - mu) * (y - mu);
  return 2.0 * ((y > 0 ? y * std::log(y / mu) : 0.0) - (y - mu));
}

Result<LevelSetMesh> SynthesisObjective::MeshOf(const BlobField& field,
                                                std::vector<Eigen::Vector3d>* albedo_gradient) {
  const auto t0 = std::chrono::steady_clock::now();
  LevelSetMesh lsm = MeshLevelSet(field, mesh_options_);
  counters_.meshing_s += Since(t0);
  if (lsm.mesh.faces.empty())
    return InvalidArgumentError("synthesis: the blob field's level set is empty (no surface)");
  lsm.mesh.material = options_.material;
  if (options_.per_blob_albedo) {
    lsm.mesh.vertex_albedo.resize(lsm.mesh.vertices.size());
    std::vector<Eigen::Vector3d> grad(lsm.mesh.vertices.size());
    for (size_t v = 0; v < lsm.mesh.vertices.size(); ++v)
      lsm.mesh.vertex_albedo[v] = field.Albedo(lsm.mesh.vertices[v], &grad[v]);
    if (albedo_gradient) *albedo_gradient = std::move(grad);
  }
  return lsm;
}

Status SynthesisObjective::Transport(const Mesh& mesh, std::vector<double>* a) {
  const auto t0 = std::chrono::steady_clock::now();
  sim::RenderSummary rs;
  UMBRA_RETURN_IF_ERROR(renderer_->Render(mesh, &render_target_, &rs));
  ++counters_.renders;
  counters_.render_s += Since(t0);
  counters_.contributions += rs.contributions;
  const int nm = render_target_.num_measurements(), bins = render_target_.time.bins;
  a->resize(y_.size());
  for (int m = 0; m < nm; ++m)
    for (int t = 0; t < bins; ++t) {
      const size_t i = static_cast<size_t>(m) * bins + t;
      (*a)[i] = gain_[m] * std::max(0.0f, render_target_.histograms[i]);
    }
  return Status::Ok();
}

SynthesisObjective::TransportValue SynthesisObjective::ValueOf(const std::vector<double>& a, const Mesh& mesh,
                                                               bool derivatives) {
  const auto t0 = std::chrono::steady_clock::now();
  TransportValue out;
  out.scale = SolveScale(a);
  out.data_term = Deviance(a, out.scale, derivatives ? &out.dD_da : nullptr);
  const Eigen::Vector3d wall_normal = Eigen::Vector3d::UnitZ();
  const double area =
      MeshArea(mesh, derivatives ? &out.dA : nullptr, options_.projected_area ? &wall_normal : nullptr);
  out.regulariser = options_.eta * area / wall_area_;
  out.value = out.data_term + out.regulariser;
  counters_.loss_s += Since(t0);
  return out;
}

Status SynthesisObjective::Evaluate(const BlobField& field, double* value, std::vector<double>* gradient,
                                    ObjectiveEvaluation* details) {
  ++counters_.evaluations;
  std::vector<Eigen::Vector3d> albedo_gradient;  // grad A at each vertex (per-blob albedo)
  UMBRA_ASSIGN_OR_RETURN(LevelSetMesh lsm, MeshOf(field, &albedo_gradient));
  std::vector<double> a;
  UMBRA_RETURN_IF_ERROR(Transport(lsm.mesh, &a));
  TransportValue tv = ValueOf(a, lsm.mesh, gradient != nullptr);
  const double s = tv.scale;
  const std::vector<double>& dD_da = tv.dD_da;
  std::vector<Eigen::Vector3d>& dA = tv.dA;
  *value = tv.value;

  if (gradient) {
    const auto t0 = std::chrono::steady_clock::now();
    const int nm = render_target_.num_measurements(), bins = render_target_.time.bins;
    std::vector<float> dL_dH(a.size());
    for (int m = 0; m < nm; ++m)
      for (int t = 0; t < bins; ++t) {
        const size_t i = static_cast<size_t>(m) * bins + t;
        dL_dH[i] = static_cast<float>(gain_[m] * dD_da[i] / d0_);
      }
    std::vector<Eigen::Vector3d> dL_dx;
    std::vector<double> dL_dalbedo;
    sim::RenderSummary rs;
    UMBRA_RETURN_IF_ERROR(renderer_->RenderWithGradient(
        lsm.mesh, render_target_, dL_dH, &dL_dx, options_.per_blob_albedo ? &dL_dalbedo : nullptr, &rs));
    ++counters_.gradients;
    counters_.gradient_s += Since(t0);
    counters_.contributions += rs.contributions;
    for (size_t v = 0; v < dL_dx.size(); ++v) dL_dx[v] += (options_.eta / wall_area_) * dA[v];
    const size_t shape = static_cast<size_t>(field.num_blobs()) * kParamsPerBlob;
    gradient->assign(shape + (options_.per_blob_albedo ? field.num_blobs() : 0), 0.0);
    if (options_.per_blob_albedo)
      // A vertex's albedo A(x_v(theta), theta): directly through the blobs, and through the vertex moving
      // (the chain below, which takes grad A dL/dA as part of dL/dx).
      for (size_t v = 0; v < dL_dx.size(); ++v) {
        dL_dx[v] += dL_dalbedo[v] * albedo_gradient[v];
        field.AccumulateAlbedoGradient(lsm.mesh.vertices[v], dL_dalbedo[v], gradient->data(),
                                       gradient->data() + shape);
      }
    ChainVertexGradient(field, lsm, dL_dx, gradient->data());
  }
  if (details) {
    details->value = *value;
    details->data_term = tv.data_term;
    details->regulariser = tv.regulariser;
    details->scale = s;
    details->predicted.resize(a.size());
    for (size_t i = 0; i < a.size(); ++i) details->predicted[i] = static_cast<float>(s * a[i] + background_);
    details->mesh = std::move(lsm);
  }
  return Status::Ok();
}

}  // namespace umbra::recon::synthesis
