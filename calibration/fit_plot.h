// The picture of a calibration fit: the data (dots) and the fitted model (line) on a log count axis, with
// the Poisson deviance residual of each bin below (in standard deviations), axes labelled with units.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"

namespace umbra::calibration {

struct FitPlot {
  std::string title;
  std::string x_label;  // with the unit, e.g. "time (ps)"
  std::string y_label = "counts per bin";
  std::vector<double> x, data, model;  // one entry per bin
  Status Validate() const;
};

// Writes the plot as a PNG (atomically).
Status WriteFitPlot(const std::string& path, const FitPlot& plot);

}  // namespace umbra::calibration
