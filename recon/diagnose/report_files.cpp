#include "recon/diagnose/report_files.h"

#include <fmt/format.h>

#include <algorithm>

#include "core/atomic_file.h"
#include "core/capture_io.h"
#include "core/file_paths.h"
#include "core/json_io.h"
#include "recon/diagnose/locate.h"

namespace umbra::recon::diagnose {
namespace {

Status WritePredicted(const std::string& path, const Capture& capture, const std::vector<double>& predicted) {
  Capture c;
  c.geometry = capture.geometry;
  c.time = capture.time;
  c.sensor_model = capture.sensor_model;
  c.acquisition_order = capture.acquisition_order;
  c.histograms.assign(predicted.begin(), predicted.end());
  c.provenance = {{"written_by", "umbra diagnose"}, {"content", "expected counts of the fitted model"}};
  return WriteCapture(c, path);
}

Status WriteAll(const std::string& dir, const Capture& capture, const DiagnosisSummary& s,
                const nlohmann::json& inputs, PictureView view) {
  nlohmann::json report = DiagnosisToJson(s);
  report["inputs"] = inputs;
  report["files"] = {"report.json",
                     "report.md",
                     "residual_streak.png",
                     "residual_map.png",
                     "residual_vs_time.png",
                     "residual_streak_after.png",
                     "residual_map_after.png",
                     "residual_vs_time_after.png",
                     "predicted_before.h5",
                     "predicted_after.h5"};
  const std::string title = FileStem(inputs.value("capture", "capture"));
  UMBRA_RETURN_IF_ERROR(
      WriteResidualPngs(dir, s.data, capture.geometry, s.predicted_before, "", title, view));
  UMBRA_RETURN_IF_ERROR(
      WriteResidualPngs(dir, s.data, capture.geometry, s.predicted_after, "_after", title, view));
  UMBRA_RETURN_IF_ERROR(WritePredicted(dir + "/predicted_before.h5", capture, s.predicted_before));
  UMBRA_RETURN_IF_ERROR(WritePredicted(dir + "/predicted_after.h5", capture, s.predicted_after));
  UMBRA_RETURN_IF_ERROR(WriteBytesAtomically(dir + "/report.md", DiagnosisMarkdown(s, inputs)));
  return WriteJsonFile(dir + "/report.json", report);
}

// The effect's name with its form where it has one: "temporal_blur (box)".
std::string Label(const EffectFinding& f) {
  return f.variant.empty() ? f.name : fmt::format("{} ({})", f.name, f.variant);
}

// "name = value unit, ..."; more than six values (one per row or point) as their range.
std::string ParameterList(const EffectFinding& f) {
  const auto unit = [](const EffectParameter& p) { return p.unit == "1" ? "" : " " + p.unit; };
  if (f.values.size() > 6) {
    const auto [lo, hi] = std::minmax_element(f.values.begin(), f.values.end());
    return fmt::format("{} values from {:.4g} to {:.4g}{}", f.values.size(), *lo, *hi, unit(f.parameters[0]));
  }
  std::string params;
  for (size_t j = 0; j < f.parameters.size(); ++j)
    params += fmt::format("{}{} = {:.4g}{}", j ? ", " : "", f.parameters[j].name, f.values[j],
                          unit(f.parameters[j]));
  return params;
}

}  // namespace

std::string DiagnosisMarkdown(const DiagnosisSummary& s, const nlohmann::json& inputs) {
  const double bins = static_cast<double>(s.measurements) * s.bins;
  std::string md = "# Mismatch diagnosis\n\n";
  md += fmt::format("Capture `{}`, scene `{}`: {} points x {} bins.\n\n", inputs.value("capture", "?"),
                    inputs.value("scene", "?"), s.measurements, s.bins);
  md += fmt::format(
      "Base model (three-bounce Lambertian + the capture's sensor model, scale fitted): "
      "deviance {:.1f} ({:.3f} per bin).",
      s.base_deviance, s.base_deviance / bins);
  if (!s.albedo_terms.empty()) {
    md += " Its albedo nuisance (log gain per point over the wall, u and v in [-1, 1]):";
    for (size_t j = 0; j < s.albedo_terms.size(); ++j)
      md += fmt::format("{} {:+.3f} {}", j ? "," : "", s.base_albedo[j], s.albedo_terms[j]);
    md += ".";
  }
  md += "\n\n";
  if (s.verdict.empty()) {
    md += "**Verdict: the model explains the recording; no effect is significant.**\n\n";
  } else {
    md += "**Verdict:**\n\n";
    for (const EffectFinding& f : s.effects)
      if (f.accepted)
        md += fmt::format("- `{}`: {}; deviance {:+.0f} %.\n", Label(f), f.sentence,
                          100.0 * (f.deviance_after - f.deviance_before) / f.deviance_before);
    md += fmt::format(
        "\nAll accepted effects refitted together: deviance {:.1f} ({:.3f} per bin, {:+.0f} % "
        "against the base model).\n\n",
        s.final_deviance, s.final_deviance / bins,
        100.0 * (s.final_deviance - s.base_deviance) / s.base_deviance);
  }
  md +=
      "## Effects, ranked\n\n| effect | parameters | deviance before | after | share of base residual | "
      "delta BIC | accepted |\n| --- | --- | --- | --- | --- | --- | --- |\n";
  for (const EffectFinding& f : s.effects) {
    md += fmt::format("| {} | {} | {:.1f} | {:.1f} | {:.1f} % | {:.1f} | {} |\n", Label(f), ParameterList(f),
                      f.deviance_before, f.deviance_after,
                      100.0 * (f.deviance_before - f.deviance_after) / s.base_deviance, f.delta_bic,
                      f.accepted ? "yes" : "no");
  }
  for (const UntestedEffect& u : s.untested)
    md += fmt::format("\nNot tested: `{}`: {}.\n",
                      u.variant.empty() ? u.name : u.name + " (" + u.variant + ")", u.reason);
  md +=
      "\n## Where the base model misfits\n\nDeviance per bin (about 1 where the model fits) and relative "
      "excess of counts (recorded - predicted) / predicted, by time relative to each point's first "
      "return:\n\n| time class | deviance per bin | relative excess |\n| --- | --- | --- |\n";
  for (const char* name : {"before_first_return", "rising_edge", "just_after", "long_after"}) {
    const nlohmann::json& t = s.location["time_relative_to_first_return"][name];
    md += fmt::format("| {} | {:.3f} | {:+.4f} |\n", name, t["deviance_per_bin"].get<double>(),
                      t["relative_excess"].get<double>());
  }
  md += "\nBy row, column, scan order and count rate: see `location` in report.json.\n\n";
  md +=
      "## Images\n\nSigned deviance residuals of the middle row (x across the wall, time running down), the "
      "deviance per "
      "point, and the mean residual against bins after the first return (grey: the first return), before "
      "and after the accepted effects:\n\n";
  md += "![streak before](residual_streak.png) ![streak after](residual_streak_after.png)\n\n";
  md += "![map before](residual_map.png) ![map after](residual_map_after.png)\n\n";
  md += "![profile before](residual_vs_time.png)\n![profile after](residual_vs_time_after.png)\n\n";
  md += "Predicted histograms: `predicted_before.h5`, `predicted_after.h5`.\n";
  return md;
}

Status WriteDiagnosis(const std::string& dir, const Capture& capture, const DiagnosisSummary& summary,
                      const nlohmann::json& inputs, PictureView view) {
  return WriteFolderAtomically(
      dir, [&](const std::string& staging) { return WriteAll(staging, capture, summary, inputs, view); });
}

}  // namespace umbra::recon::diagnose
