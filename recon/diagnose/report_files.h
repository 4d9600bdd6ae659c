// The files of a diagnosis in one folder: report.json (DESIGN.md section 6), report.md (ranked effects,
// where the misfit sits, one sentence per accepted effect, the images), residual PNGs before and after the
// accepted effects, and the predicted histograms before and after (predicted_before.h5,
// predicted_after.h5, native captures). Written into a staging folder and moved in only when all were
// written: the outputs appear together or not at all. The PNGs are drawn in `view` (core/figure_axes.h).
#pragma once

#include <string>

#include "core/capture.h"
#include "core/figure_axes.h"
#include "core/status.h"
#include "recon/diagnose/diagnose.h"

namespace umbra::recon::diagnose {

Status WriteDiagnosis(const std::string& dir, const Capture& capture, const DiagnosisSummary& summary,
                      const nlohmann::json& inputs, PictureView view = PictureView::kWall);

// report.md's text.
std::string DiagnosisMarkdown(const DiagnosisSummary& summary, const nlohmann::json& inputs);

}  // namespace umbra::recon::diagnose
