#include "recon/diagnose/diagnose.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "recon/diagnose/albedo.h"
#include "recon/diagnose/locate.h"

namespace umbra::recon::diagnose {
namespace {

// Every effect in the order they are tried.
std::vector<std::unique_ptr<Effect>> AllEffects() {
  std::vector<std::unique_ptr<Effect>> all = MakeSensorEffects();
  for (std::unique_ptr<Effect>& e : MakeTransportEffects()) all.push_back(std::move(e));
  all.push_back(MakeGeometrySimilarity());
  return all;
}

// Whether `e` is among `wanted` ("name" or "name/variant"; none: every effect tried by default is).
bool Wanted(const Effect& e, const std::vector<std::string>& wanted) {
  if (wanted.empty()) return e.tried_by_default();
  return std::any_of(wanted.begin(), wanted.end(), [&](const std::string& w) {
    return w == e.name() || w == e.name() + "/" + e.variant();
  });
}

}  // namespace

Status DiagnoseOptions::Validate() const {
  UMBRA_RETURN_IF_ERROR(accuracy.Validate());
  UMBRA_RETURN_IF_ERROR(fit.Validate());
  if (!(bic_threshold >= 0.0)) return InvalidArgumentError("diagnose: bic_threshold must be >= 0");
  if (!(min_deviance_share >= 0.0 && min_deviance_share < 1.0))
    return InvalidArgumentError("diagnose: min_deviance_share must be in [0, 1)");
  if (max_effects < 0) return InvalidArgumentError("diagnose: max_effects must be >= 0");
  if (albedo_degree < 0 || albedo_degree > 4)
    return InvalidArgumentError("diagnose: albedo_degree must be in [0, 4]");
  const std::vector<std::unique_ptr<Effect>> all = AllEffects();
  for (const std::string& w : effects)
    if (std::none_of(all.begin(), all.end(), [&](const auto& e) { return Wanted(*e, {w}); }))
      return InvalidArgumentError("diagnose: no effect named '" + w + "' (name or name/variant)");
  return Status::Ok();
}

Result<DiagnosisSummary> Diagnose(const Capture& capture, const Mesh& scene, const DiagnoseOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  UMBRA_RETURN_IF_ERROR(options.Validate());
  UMBRA_RETURN_IF_ERROR(capture.Validate());
  DiagnosisSummary s;
  UMBRA_ASSIGN_OR_RETURN(s.data, PrepareForwardData(capture, scene, options.accuracy));
  ForwardData& data = s.data;
  s.measurements = data.measurements;
  s.bins = data.time.bins;
  const double log_n = std::log(static_cast<double>(data.counts.size()));
  const AlbedoNuisance albedo(data.scene.geometry, data.measurements, options.albedo_degree);
  if (capture.acquisition_order.size() == static_cast<size_t>(data.measurements))
    data.context.scan_drift = albedo.ScanOrderBeyondAlbedo(data.context.scan_position);

  // Base fit: the scale on the capture's sensor model, with the albedo nuisance.
  UMBRA_ASSIGN_OR_RETURN(FitSummary base, FitEffects(data, {}, {}, options.fit, {}, albedo));
  s.base_deviance = base.deviance;
  s.base_scale = base.scale;
  s.predicted_before = PredictAll(data, FittedModel(data, {}, base, albedo), base.scale);
  s.location = LocateMismatch(data, s.predicted_before);

  // Forward selection by BIC.
  const std::vector<std::unique_ptr<Effect>> all = AllEffects();
  std::vector<const Effect*> accepted;
  std::vector<int> accepted_index;  // into all / findings
  FitSummary current = base;
  std::vector<EffectFinding> findings(all.size());
  std::vector<bool> taken(all.size(), false);  // accepted, not asked for, or untestable
  for (size_t i = 0; i < all.size(); ++i) {
    taken[i] = !Wanted(*all[i], options.effects);
    const std::string why = all[i]->Untestable(data.context);
    if (taken[i] || why.empty()) continue;
    s.untested.push_back({all[i]->name(), all[i]->variant(), why});
    taken[i] = true;
  }
  for (int round = 0; round <= options.max_effects; ++round) {
    int best = -1;
    FitSummary best_fit;
    ProgressCounter tried(options.progress, "effects tried, round " + std::to_string(round + 1),
                          static_cast<long>(std::count(taken.begin(), taken.end(), false)));
    for (size_t i = 0; i < all.size(); ++i) {
      if (taken[i]) continue;
      std::vector<const Effect*> trial = accepted;
      trial.push_back(all[i].get());
      std::vector<std::vector<double>> init = current.params;
      // From the second round on, a transport effect starts where it was fitted in the round before (on
      // fewer effects) instead of searching its starts again: each start costs a render. (A sensor effect
      // searches again: its starts are cheap, and its last fit may be a poor start on top of a new effect.)
      if (round > 0 && all[i]->changes_transport()) init.push_back(findings[i].values);
      // The accepted transport effects stay where they were fitted during a trial (one render per trial
      // instead of one per step); the accepted set is refitted jointly below. The albedo nuisance is
      // refitted with the trial's effect, so that each trial extends a model fitted with the same freedom.
      std::vector<bool> held(trial.size(), false);
      for (size_t a = 0; a < accepted.size(); ++a) held[a] = accepted[a]->changes_scene();
      UMBRA_ASSIGN_OR_RETURN(FitSummary fit,
                             FitEffects(data, trial, init, options.fit, held, albedo, current.albedo));
      tried.Add();
      EffectFinding& f = findings[i];
      f.name = all[i]->name();
      f.variant = all[i]->variant();
      f.parameters = all[i]->parameters(data.context);
      f.values = fit.params.back();
      f.deviance_before = current.deviance;
      f.deviance_after = fit.deviance;
      f.delta_bic = (fit.deviance - current.deviance) + all[i]->parameter_count(data.context) * log_n;
      f.round = round;
      f.sentence = all[i]->Describe(f.values, data.context);
      const bool significant =
          f.delta_bic < -options.bic_threshold &&
          f.deviance_before - f.deviance_after >= options.min_deviance_share * f.deviance_before;
      if (significant && (best < 0 || f.delta_bic < findings[best].delta_bic)) {
        best = static_cast<int>(i);
        best_fit = std::move(fit);
      }
    }
    if (best < 0 || round == options.max_effects) break;
    // One variant per name: the other shapes of an accepted effect are not tried on top of it.
    for (size_t i = 0; i < all.size(); ++i)
      if (all[i]->name() == all[best]->name()) taken[i] = true;
    findings[best].accepted = true;
    accepted.push_back(all[best].get());
    accepted_index.push_back(best);
    s.verdict.push_back(all[best]->name());
    current = std::move(best_fit);
  }
  // The accepted effects fitted together (the last accepted fit already is that refit unless it held a
  // transport effect), and their final parameters reported.
  const bool held_any =
      std::any_of(accepted.begin(), accepted.size() > 1 ? accepted.end() - 1 : accepted.begin(),
                  [](const Effect* e) { return e->changes_scene(); });
  if (held_any) {
    UMBRA_ASSIGN_OR_RETURN(
        current, FitEffects(data, accepted, current.params, options.fit, {}, albedo, current.albedo));
  }
  s.albedo_terms = albedo.names();
  s.base_albedo = base.albedo;
  s.final_albedo = current.albedo;
  s.final_params = current.params;
  s.final_scale = current.scale;
  s.final_deviance = current.deviance;
  for (size_t a = 0; a < accepted.size(); ++a) {
    EffectFinding& f = findings[accepted_index[a]];
    f.values = current.params[a];
    f.sentence = accepted[a]->Describe(f.values, data.context);
  }
  const std::vector<std::vector<double>>& p = current.params;
  UMBRA_ASSIGN_OR_RETURN(const std::vector<double> transport, TransportWith(data, accepted, p));
  s.predicted_after =
      PredictAll(data, FittedModel(data, accepted, current, albedo), current.scale, transport);
  // Ranked: accepted in acceptance order, then the rest by delta_bic.
  for (int i : accepted_index) s.effects.push_back(findings[i]);
  std::vector<EffectFinding> rest;
  for (const EffectFinding& f : findings)
    if (!f.accepted && !f.name.empty()) rest.push_back(f);
  std::sort(rest.begin(), rest.end(), [](auto& a, auto& b) { return a.delta_bic < b.delta_bic; });
  s.effects.insert(s.effects.end(), rest.begin(), rest.end());
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

nlohmann::json DiagnosisToJson(const DiagnosisSummary& s) {
  nlohmann::json effects = nlohmann::json::array();
  for (const EffectFinding& f : s.effects) {
    nlohmann::json params = nlohmann::json::object();
    for (size_t j = 0; j < f.parameters.size(); ++j)
      params[f.parameters[j].name] = {{"value", f.values[j]}, {"unit", f.parameters[j].unit}};
    const double share =
        s.base_deviance > 0.0 ? (f.deviance_before - f.deviance_after) / s.base_deviance : 0.0;
    effects.push_back({{"name", f.name},
                       {"params", params},
                       {"deviance_before", f.deviance_before},
                       {"deviance_after", f.deviance_after},
                       {"delta_bic", f.delta_bic},
                       {"accepted", f.accepted},
                       {"residual_share", share},
                       {"round", f.round},
                       {"description", f.sentence}});
    if (!f.variant.empty()) effects.back()["shape"] = f.variant;
  }
  nlohmann::json untested = nlohmann::json::array();
  for (const UntestedEffect& u : s.untested) {
    untested.push_back({{"name", u.name}, {"reason", u.reason}});
    if (!u.variant.empty()) untested.back()["shape"] = u.variant;
  }
  const auto albedo = [&](const std::vector<double>& coefficients) {
    nlohmann::json a = nlohmann::json::object();
    for (size_t j = 0; j < s.albedo_terms.size(); ++j) a[s.albedo_terms[j]] = coefficients[j];
    return a;
  };
  const double bins = static_cast<double>(s.measurements) * s.bins;
  return {{"effects", effects},
          {"verdict", s.verdict},
          {"untested", untested},
          {"measurements", s.measurements},
          {"bins", s.bins},
          {"base",
           {{"deviance", s.base_deviance},
            {"deviance_per_bin", s.base_deviance / bins},
            {"scale", s.base_scale},
            {"albedo_log_gain", albedo(s.base_albedo)}}},
          {"final",
           {{"deviance", s.final_deviance},
            {"deviance_per_bin", s.final_deviance / bins},
            {"scale", s.final_scale},
            {"albedo_log_gain", albedo(s.final_albedo)}}},
          {"location", s.location},
          {"timings_s", {{"total", s.seconds}}}};
}

}  // namespace umbra::recon::diagnose
