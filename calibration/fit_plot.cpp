#include "calibration/fit_plot.h"

#include <fmt/format.h>

#include "calibration/poisson_deviance.h"
#include "core/figure.h"

namespace umbra::calibration {

Status FitPlot::Validate() const {
  if (x.size() < 2 || data.size() != x.size() || model.size() != x.size())
    return InvalidArgumentError(
        fmt::format("fit plot: need >= 2 bins with data and model each, got {} x, {} data, {} model",
                    x.size(), data.size(), model.size()));
  return Status::Ok();
}

Status WriteFitPlot(const std::string& path, const FitPlot& plot) {
  UMBRA_RETURN_IF_ERROR(plot.Validate());
  LinePanel fit;
  fit.y_label = plot.y_label;
  fit.log_y = true;
  fit.series = {{"data", plot.x, plot.data, true, {30, 30, 30}},
                {"model", plot.x, plot.model, false, {220, 40, 40}}};
  // Poisson deviance residuals in standard deviations, clamped to +-5 (calibration/poisson_deviance.h).
  LinePanel residual;
  residual.y_label = "residual (sd)";
  residual.fixed_y = true, residual.y_first = -5, residual.y_last = 5;
  residual.y_lines = {0};
  residual.height_px = 130;
  LineSeries r{"", plot.x, std::vector<double>(plot.x.size()), true, {30, 30, 30}};
  for (size_t i = 0; i < plot.x.size(); ++i) r.y[i] = -PoissonDevianceResidual(plot.model[i], plot.data[i]);
  residual.series = {r};
  return WriteLineFigure(path, {plot.title, plot.x_label, {fit, residual}});
}

}  // namespace umbra::calibration
