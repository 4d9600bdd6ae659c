#include "recon/diagnose/effect_fit.h"

#include <ceres/ceres.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <mutex>

namespace umbra::recon::diagnose {

Status FitOptions::Validate() const {
  if (max_iterations < 1) return InvalidArgumentError("diagnose: max_iterations must be >= 1");
  if (threads < 0) return InvalidArgumentError("diagnose: threads must be >= 0");
  return Status::Ok();
}

namespace {

using Transport = std::shared_ptr<const std::vector<double>>;

std::span<const double> Span(const Transport& t) {
  return t ? std::span<const double>(*t) : std::span<const double>();
}

// Re-rendered transports by the parameters of the transport effects: the residual blocks of one Ceres
// evaluation share a parameter vector, so each vector is rendered once. An effect linear in a weight
// (Effect::linear_weight) is combined from its two ends, each rendered once: the transport without it and
// the one at weight 1.
class TransportCache {
 public:
  Result<Transport> Get(const ForwardData& data, std::span<const Effect* const> effects,
                        std::span<const std::vector<double>> params) {
    std::vector<double> key;
    for (size_t i = 0; i < effects.size(); ++i)
      if (effects[i]->changes_transport()) {
        key.push_back(static_cast<double>(i));  // which effect: keys of fewer effects stay apart
        key.insert(key.end(), params[i].begin(), params[i].end());
      }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (auto it = cache_.find(key); it != cache_.end()) return it->second;
    }
    UMBRA_ASSIGN_OR_RETURN(Transport t, Linear(data, effects, params));
    if (!t) {
      std::lock_guard<std::mutex> lock(mutex_);  // held while rendering: other blocks wait for it
      if (auto it = cache_.find(key); it != cache_.end()) return it->second;
      UMBRA_ASSIGN_OR_RETURN(std::vector<double> rendered, TransportWith(data, effects, params));
      t = std::make_shared<const std::vector<double>>(std::move(rendered));
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (cache_.size() >= kMaxEntries) cache_.clear();
    return cache_[key] = t;
  }

 private:
  // (1 - w) T(without the effect) + w T(w = 1) for the first effect linear in a weight w below 1 (the
  // renderer's rounding apart, what rendering at w gives); null where there is none.
  Result<Transport> Linear(const ForwardData& data, std::span<const Effect* const> effects,
                           std::span<const std::vector<double>> params) {
    for (size_t i = 0; i < effects.size(); ++i) {
      const int j = effects[i]->linear_weight();
      if (j < 0 || params[i][j] >= 1.0) continue;
      std::vector<const Effect*> others(effects.begin(), effects.end());
      std::vector<std::vector<double>> others_params(params.begin(), params.end());
      others.erase(others.begin() + i);
      others_params.erase(others_params.begin() + i);
      UMBRA_ASSIGN_OR_RETURN(const Transport without, Get(data, others, others_params));
      const double w = std::max(params[i][j], 0.0);
      if (w == 0.0) return without;
      std::vector<std::vector<double>> at_one(params.begin(), params.end());
      at_one[i][j] = 1.0;
      UMBRA_ASSIGN_OR_RETURN(const Transport one, Get(data, effects, at_one));
      std::vector<double> t(one->size());
      for (size_t b = 0; b < t.size(); ++b) t[b] = (1.0 - w) * (*without)[b] + w * (*one)[b];
      return std::make_shared<const std::vector<double>>(std::move(t));
    }
    return Transport{};
  }

  static constexpr size_t kMaxEntries = 32;
  std::mutex mutex_;
  std::map<std::vector<double>, Transport> cache_;
};

// The packed parameter vector: x[0] = log(scale), then every effect's parameters in order.
struct Packing {
  std::span<const Effect* const> effects;
  std::vector<int> offset;  // of each effect in x
  int size = 1;
  bool renders = false;  // some effect changes the transport
  TransportCache* cache = nullptr;
  const AlbedoNuisance* albedo = nullptr;
  std::vector<double> albedo_coefficients;  // where the whole-capture evaluations (Model) take them

  // The transport at x (empty: data.transport).
  Result<Transport> TransportAt(const ForwardData& data, const double* x) const {
    if (!renders) return Transport{};
    return cache->Get(data, effects, Unpack(x));
  }

  // The effects' model at x without the albedo nuisance (the residual blocks add its log gain to the
  // log scale), and with it at albedo_coefficients.
  SensorModel EffectsModel(const ForwardData& data, const double* x) const {
    return ApplyEffects(data, effects, Unpack(x));
  }
  SensorModel Model(const ForwardData& data, const double* x) const {
    SensorModel model = EffectsModel(data, x);
    albedo->ApplyTo(albedo_coefficients, &model);
    return model;
  }
  std::vector<std::vector<double>> Unpack(const double* x) const {
    std::vector<std::vector<double>> p(effects.size());
    for (size_t i = 0; i < effects.size(); ++i) {
      const int end = i + 1 < effects.size() ? offset[i + 1] : size;
      p[i].assign(x + offset[i], x + end);
    }
    return p;
  }
};

// Signed deviance residuals of one measurement.
struct MeasurementResidual {
  const ForwardData* data;
  const Packing* packing;
  int m;
  bool operator()(double const* const* x, double* residuals) const {
    const SensorModel model = packing->EffectsModel(*data, x[0]);
    const Result<Transport> transport = packing->TransportAt(*data, x[0]);
    if (!transport.ok()) return false;
    const int n = data->time.bins;
    std::vector<double> lambda(n);
    Predict(*data, model, std::exp(x[0][0]), m, lambda, Span(*transport));
    const std::span<const double> k = data->counts_of(m);
    for (int b = 0; b < n; ++b) residuals[b] = DevianceResidual(k[b], lambda[b]);
    return true;
  }
};

// A measurement's residuals with the albedo nuisance: parameter blocks x (as MeasurementResidual's) and
// the nuisance's coefficients c. The nuisance multiplies the point's signal as the scale does (both act
// before the sensor's nonlinearity), so `inner` is evaluated at x with x[0] + log gain, and the derivative
// by c_j is the one by x[0] times the term phi_j of the point.
class WithAlbedo final : public ceres::CostFunction {
 public:
  WithAlbedo(ceres::CostFunction* inner, std::span<const double> basis, int x_size)
      : inner_(inner), basis_(basis.begin(), basis.end()), x_size_(x_size) {
    set_num_residuals(inner->num_residuals());
    mutable_parameter_block_sizes()->push_back(x_size);
    mutable_parameter_block_sizes()->push_back(static_cast<int>(basis_.size()));
  }
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    std::vector<double> x(p[0], p[0] + x_size_);
    for (size_t j = 0; j < basis_.size(); ++j) x[0] += basis_[j] * p[1][j];
    const double* at[] = {x.data()};
    const bool derive = jacobians != nullptr && (jacobians[0] != nullptr || jacobians[1] != nullptr);
    const int n = num_residuals();
    std::vector<double> dx(derive ? static_cast<size_t>(n) * x_size_ : 0);
    double* dx_blocks[] = {dx.data()};
    if (!inner_->Evaluate(at, residuals, derive ? dx_blocks : nullptr)) return false;
    if (!derive) return true;
    if (jacobians[0] != nullptr) std::copy(dx.begin(), dx.end(), jacobians[0]);
    if (jacobians[1] != nullptr)
      for (int b = 0; b < n; ++b)
        for (size_t j = 0; j < basis_.size(); ++j)
          jacobians[1][b * basis_.size() + j] = dx[static_cast<size_t>(b) * x_size_] * basis_[j];
    return true;
  }

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
  std::vector<double> basis_;
  int x_size_;
};

std::vector<double> PredictAt(const ForwardData& data, const Packing& packing, const std::vector<double>& x,
                              const SensorModel& model) {
  const Result<Transport> t = packing.TransportAt(data, x.data());
  if (!t.ok()) return std::vector<double>(data.counts.size(), std::numeric_limits<double>::quiet_NaN());
  return PredictAll(data, model, std::exp(x[0]), Span(*t));
}

// Deviance at x (infinite where the scene could not be rendered).
double DevianceAt(const ForwardData& data, const Packing& packing, const std::vector<double>& x) {
  const double d = TotalDeviance(data, PredictAt(data, packing, x, packing.Model(data, x.data())));
  return std::isnan(d) ? std::numeric_limits<double>::infinity() : d;
}

// Sets x[0] to the scale that makes the predicted total match the recorded total (two fixed-point steps,
// exact for a model linear in the scale with no background).
void MatchTotal(const ForwardData& data, const Packing& packing, std::vector<double>& x) {
  double recorded = 0.0;
  for (double k : data.counts) recorded += k;
  const SensorModel model = packing.Model(data, x.data());
  for (int step = 0; step < 2; ++step) {
    const std::vector<double> p = PredictAt(data, packing, x, model);
    double predicted = 0.0, background = 0.0;
    const double bg = model.background_counts_per_bin + model.DarkCountsPerBin(data.time.bin_width_s);
    for (double v : p) predicted += v;
    background = bg * static_cast<double>(p.size());
    const double signal = predicted - background, wanted = recorded - background;
    if (signal > 0.0 && wanted > 0.0 && std::isfinite(signal)) x[0] += std::log(wanted / signal);
  }
}

}  // namespace

Result<std::vector<double>> TransportWith(const ForwardData& data, std::span<const Effect* const> effects,
                                          std::span<const std::vector<double>> params) {
  RenderScene scene = data.scene;
  bool changed = false;
  for (size_t i = 0; i < effects.size(); ++i)
    if (effects[i]->changes_scene()) {
      effects[i]->ApplyToScene(params[i], &scene);
      changed = true;
    }
  std::vector<double> transport = data.transport;
  if (changed) {
    UMBRA_ASSIGN_OR_RETURN(transport, RenderTransport(scene, data.time, data.accuracy));
  }
  for (size_t i = 0; i < effects.size(); ++i)
    if (effects[i]->changes_transport())
      UMBRA_RETURN_IF_ERROR(effects[i]->AddToTransport(params[i], data.scene, data.time, &transport));
  return transport;
}

double ClosedFormScale(const ForwardData& data, const SensorModel& model) {
  const std::vector<double> unit = PredictAll(data, model, 1.0);
  const double bg = model.background_counts_per_bin + model.DarkCountsPerBin(data.time.bin_width_s);
  double signal = 0.0, wanted = 0.0;
  for (size_t i = 0; i < unit.size(); ++i) {
    signal += unit[i] - bg;
    wanted += data.counts[i] - bg;
  }
  return signal > 0.0 && wanted > 0.0 ? wanted / signal : 1.0;
}

Result<FitSummary> FitEffects(const ForwardData& data, std::span<const Effect* const> effects,
                              std::span<const std::vector<double>> initial, const FitOptions& options,
                              const std::vector<bool>& held, const AlbedoNuisance& albedo,
                              std::span<const double> albedo_start) {
  UMBRA_RETURN_IF_ERROR(options.Validate());
  if (!albedo_start.empty() && albedo_start.size() != static_cast<size_t>(albedo.terms()))
    return InvalidArgumentError("diagnose: the albedo nuisance's start has the wrong number of terms");
  const auto is_held = [&](size_t i) { return i < held.size() && held[i]; };
  for (size_t i = 0; i < effects.size(); ++i)
    if (is_held(i) &&
        (i >= initial.size() || initial[i].size() != effects[i]->parameters(data.context).size()))
      return InvalidArgumentError("diagnose: an effect held in a fit needs its initial parameters");
  TransportCache cache;
  Packing packing;
  packing.effects = effects;
  packing.cache = &cache;
  packing.albedo = &albedo;
  packing.albedo_coefficients.assign(albedo.terms(), 0.0);
  std::copy(albedo_start.begin(), albedo_start.end(), packing.albedo_coefficients.begin());
  for (const Effect* e : effects) packing.renders = packing.renders || e->changes_transport();
  std::vector<std::vector<EffectParameter>> params(effects.size());
  for (size_t i = 0; i < effects.size(); ++i) {
    params[i] = effects[i]->parameters(data.context);
    packing.offset.push_back(packing.size);
    packing.size += static_cast<int>(params[i].size());
  }
  // Starting point: given initial values, else the best of each effect's starts (each trial with the scale
  // matched to the recorded total).
  std::vector<double> x(packing.size, 0.0);
  SensorModel nominal = data.base;
  albedo.ApplyTo(packing.albedo_coefficients, &nominal);
  x[0] = std::log(ClosedFormScale(data, nominal));
  for (size_t i = 0; i < effects.size(); ++i)
    for (size_t j = 0; j < params[i].size(); ++j) x[packing.offset[i] + j] = params[i][j].starts.front();
  for (size_t i = 0; i < effects.size(); ++i) {
    if (i < initial.size() && initial[i].size() == params[i].size()) {
      std::copy(initial[i].begin(), initial[i].end(), x.begin() + packing.offset[i]);
      continue;
    }
    // One parameter after the other over its starts, the others held at the best values so far.
    for (size_t j = 0; j < params[i].size(); ++j) {
      std::vector<double> best_x = x;
      double best = std::numeric_limits<double>::infinity();
      for (double start : params[i][j].starts) {
        std::vector<double> trial = x;
        trial[packing.offset[i] + j] = start;
        MatchTotal(data, packing, trial);
        const double d = DevianceAt(data, packing, trial);
        if (d < best) best = d, best_x = trial;
      }
      x = best_x;
    }
  }
  MatchTotal(data, packing, x);

  ceres::Problem problem;
  // Derivatives of a re-rendered transport take steps of 1e-4 of a parameter (Ceres' 1e-6 sits near the
  // renderer's rounding and gave steps the fit then rejected), the others Ceres' default.
  ceres::NumericDiffOptions diff;
  if (packing.renders) diff.relative_step_size = 1e-4;
  std::vector<double>& c = packing.albedo_coefficients;
  for (int m = 0; m < data.measurements; ++m) {
    auto* cost = new ceres::DynamicNumericDiffCostFunction<MeasurementResidual, ceres::FORWARD>(
        new MeasurementResidual{&data, &packing, m}, ceres::TAKE_OWNERSHIP, diff);
    cost->AddParameterBlock(packing.size);
    cost->SetNumResiduals(data.time.bins);
    if (c.empty())
      problem.AddResidualBlock(cost, nullptr, x.data());
    else
      problem.AddResidualBlock(new WithAlbedo(cost, albedo.basis(m), packing.size), nullptr, x.data(),
                               c.data());
  }
  for (size_t i = 0; i < effects.size(); ++i)
    for (size_t j = 0; j < params[i].size(); ++j) {
      problem.SetParameterLowerBound(x.data(), packing.offset[i] + j, params[i][j].lower);
      problem.SetParameterUpperBound(x.data(), packing.offset[i] + j, params[i][j].upper);
    }
  std::vector<int> constant;
  for (size_t i = 0; i < effects.size(); ++i)
    if (is_held(i))
      for (size_t j = 0; j < params[i].size(); ++j)
        constant.push_back(packing.offset[i] + static_cast<int>(j));
  if (!constant.empty()) problem.SetManifold(x.data(), new ceres::SubsetManifold(packing.size, constant));
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  so.num_threads = options.threads > 0 ? options.threads : omp_get_max_threads();
  // A fit that re-renders stops once a step changes the deviance by less than 1e-5 of itself (0.2 at 2e4
  // bins), far below any BIC difference that decides; the others are cheap enough to polish further.
  so.function_tolerance = packing.renders ? 1e-5 : 1e-9;
  so.parameter_tolerance = packing.renders ? 1e-4 : 1e-9;
  // With parameter bounds Ceres follows each trust-region step by a projected line search, whose every
  // point costs a residual and a Jacobian evaluation (three renders for two parameters); a fit that
  // re-renders takes the plain step (one render) and lets the trust region shrink instead.
  if (packing.renders) so.max_num_line_search_step_size_iterations = 0;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (!summary.IsSolutionUsable()) return InternalError("diagnose: the fit failed: " + summary.message);

  FitSummary s;
  s.scale = std::exp(x[0]);
  s.params = packing.Unpack(x.data());
  s.albedo = c;
  s.deviance = DevianceAt(data, packing, x);
  s.iterations = static_cast<int>(summary.iterations.size());
  s.converged = summary.termination_type == ceres::CONVERGENCE;
  return s;
}

SensorModel FittedModel(const ForwardData& data, std::span<const Effect* const> effects,
                        const FitSummary& fit, const AlbedoNuisance& albedo) {
  SensorModel model = ApplyEffects(data, effects, fit.params);
  albedo.ApplyTo(fit.albedo, &model);
  return model;
}

}  // namespace umbra::recon::diagnose
