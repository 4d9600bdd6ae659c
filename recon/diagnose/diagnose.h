// Model-mismatch diagnosis (issue 12): fit the base forward model to a capture, locate where it and the
// recording differ, try each effect (effect.h) on top of it, keep what the Bayesian information criterion
// says is significant (forward selection: the best effect is accepted, the rest are tried again on top of
// it), and refit the accepted effects together.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/capture.h"
#include "core/mesh.h"
#include "core/progress_callback.h"
#include "core/status.h"
#include "recon/diagnose/effect_fit.h"
#include "recon/diagnose/forward_model.h"

namespace umbra::recon::diagnose {

struct DiagnoseOptions {
  RenderAccuracy accuracy;
  FitOptions fit;
  // An effect is accepted when it lowers BIC = deviance + parameters * ln(bins) by more than this
  // ("very strong" evidence on the scale of Kass & Raftery 1995).
  double bic_threshold = 10.0;
  // ... and when it removes at least this share of the deviance of the model it extends. BIC's penalty does
  // not grow with the counts, but the error of a close-but-not-identical forward model (a different mesh
  // discretisation, the renderer's element tolerances) does: at 5e4 photons per point it buys a 0.4 ps
  // time offset 25 of BIC (0.2 % of the deviance). Real effects worth naming explain far more.
  double min_deviance_share = 0.005;
  int max_effects = 3;
  // Degree of the albedo nuisance, fitted in the base model and in every trial: a polynomial over the wall
  // of the log gain per point (albedo.h; 0: none).
  int albedo_degree = 2;
  // The effects tried, each "name" (all its forms) or "name/variant" (effect.h); empty: all those tried by
  // default (all but time_offset/per_point and geometry_error/similarity: effect.h tried_by_default).
  std::vector<std::string> effects;
  ProgressCallback progress;  // the effects tried in each selection round
  Status Validate() const;
};

struct EffectFinding {
  std::string name;
  std::string variant;  // the effect's form where a name has several (effect.h), else empty
  std::vector<EffectParameter> parameters;
  std::vector<double> values;
  double deviance_before = 0.0;  // of the model it was tried on (base + effects accepted before it)
  double deviance_after = 0.0;
  double delta_bic = 0.0;
  bool accepted = false;
  int round = 0;         // selection round it was last tried in (0 = on the base model)
  std::string sentence;  // plain description of the fitted effect
};

// An effect the capture cannot test (effect.h: Untestable), with the reason.
struct UntestedEffect {
  std::string name, variant, reason;
};

struct DiagnosisSummary {
  int measurements = 0, bins = 0;
  double base_deviance = 0.0;
  double final_deviance = 0.0;
  double base_scale = 0.0, final_scale = 0.0;
  std::vector<EffectFinding> effects;  // ranked: accepted first in acceptance order, then by delta_bic
  std::vector<std::string> verdict;    // accepted effect names
  std::vector<UntestedEffect> untested;
  // The albedo nuisance (albedo.h): term names, and coefficients of the log gain in the base fit and after
  // the final refit.
  std::vector<std::string> albedo_terms;
  std::vector<double> base_albedo, final_albedo;
  std::vector<std::vector<double>> final_params;  // of the verdict's effects after the joint refit
  nlohmann::json location;                        // where the base model's residual concentrates (locate.h)
  std::vector<double> predicted_before, predicted_after;  // expected counts, measurement-major
  double seconds = 0.0;
  ForwardData data;  // what was fitted (for the images)
};

Result<DiagnosisSummary> Diagnose(const Capture& capture, const Mesh& scene, const DiagnoseOptions& options);

// The report.json object (DESIGN.md section 6 keys: effects, verdict).
nlohmann::json DiagnosisToJson(const DiagnosisSummary& summary);

}  // namespace umbra::recon::diagnose
