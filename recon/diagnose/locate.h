// Where the base model's misfit sits: deviance residuals per (point, bin) aggregated by time relative to
// each point's first return (before it, its rising edge, just after it, long after it), by row, column,
// scan order and count rate; and the images a person looks at (residual streak image, residual map,
// residual against time after the first return).
#pragma once

#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "core/figure_axes.h"
#include "core/image.h"
#include "core/scan_geometry.h"
#include "core/status.h"
#include "recon/diagnose/forward_model.h"

namespace umbra::recon::diagnose {

// Per measurement: the first bin where the predicted signal (above its background) reaches 10 % of its
// peak; -1 where there is no signal.
std::vector<int> FirstReturnBins(const ForwardData& data, std::span<const double> predicted);

// The four time classes relative to the first return f, with w the rising edge's half width in bins
// (twice the IRF sigma, at least one bin): before (b < f - w), rising (f - w <= b < f + w), just_after
// (f + w <= b < f + 10 w), long_after (the rest).
enum class TimeClass { kBefore, kRising, kJustAfter, kLongAfter };
int RisingEdgeHalfWidthBins(const ForwardData& data);

// JSON: for each grouping a list of {deviance_per_bin, relative_excess (sum(k - lambda) / sum(lambda))};
// deviance per bin is about 1 where the model fits (less at very low counts).
nlohmann::json LocateMismatch(const ForwardData& data, std::span<const double> predicted);

// Signed deviance residuals of grid row `row` (y): image column k = grid column x (ascending), row = bin.
Image ResidualStreak(const ForwardData& data, std::span<const double> predicted, int row);
// Deviance per bin of each point on the grid, as seen from the wall (column 0 = last x, row 0 = last y).
Image ResidualMap(const ForwardData& data, std::span<const double> predicted);
// Mean signed deviance residual against bins after the first return, from -before to +after bins.
std::vector<double> ResidualAfterFirstReturn(const ForwardData& data, std::span<const double> predicted,
                                             int before, int after);

// Figures (core/figure.h, in `view`): the streak of the middle row (cool-warm, +-3 sd), the map and the
// profile against time after the first return; `geometry` gives the wall coordinates, `title` names the
// capture.
Status WriteResidualPngs(const std::string& dir, const ForwardData& data, const ScanGeometry& geometry,
                         std::span<const double> predicted, const std::string& suffix,
                         const std::string& title, PictureView view = PictureView::kWall);

}  // namespace umbra::recon::diagnose
