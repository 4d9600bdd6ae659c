#include "recon/diagnose/locate.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/figure.h"
#include "core/wall_pictures.h"

namespace umbra::recon::diagnose {
namespace {

double BackgroundPerBin(const ForwardData& data) {
  return data.base.background_counts_per_bin + data.base.DarkCountsPerBin(data.time.bin_width_s);
}

// Sums of deviance, (k - lambda), lambda and bins of one group.
struct Tally {
  double deviance = 0.0, excess = 0.0, predicted = 0.0, bins = 0.0;
  void Add(double k, double lambda) {
    deviance += BinDeviance(k, lambda);
    excess += k - lambda;
    predicted += lambda;
    bins += 1.0;
  }
  nlohmann::json Json() const {
    return {{"deviance_per_bin", bins > 0 ? deviance / bins : 0.0},
            {"relative_excess", predicted > 0 ? excess / predicted : 0.0},
            {"bins", bins}};
  }
};

nlohmann::json Tallies(const std::vector<Tally>& t) {
  nlohmann::json a = nlohmann::json::array();
  for (const Tally& x : t) a.push_back(x.Json());
  return a;
}

TimeClass ClassOf(int b, int first, int w) {
  if (first < 0 || b >= first + 10 * w) return TimeClass::kLongAfter;
  if (b < first - w) return TimeClass::kBefore;
  if (b < first + w) return TimeClass::kRising;
  return TimeClass::kJustAfter;
}

}  // namespace

std::vector<int> FirstReturnBins(const ForwardData& data, std::span<const double> predicted) {
  const int n = data.time.bins;
  const double bg = BackgroundPerBin(data);
  std::vector<int> first(data.measurements, -1);
  for (int m = 0; m < data.measurements; ++m) {
    const double* p = predicted.data() + static_cast<size_t>(m) * n;
    double peak = 0.0;
    for (int b = 0; b < n; ++b) peak = std::max(peak, p[b] - bg);
    if (!(peak > 0.0)) continue;
    for (int b = 0; b < n; ++b)
      if (p[b] - bg >= 0.1 * peak) {
        first[m] = b;
        break;
      }
  }
  return first;
}

int RisingEdgeHalfWidthBins(const ForwardData& data) {
  const double fwhm_ps = data.base.irf.fwhm_ps();
  return std::max(1, static_cast<int>(std::lround(2.0 * fwhm_ps / 2.355 / data.context.bin_width_ps)));
}

nlohmann::json LocateMismatch(const ForwardData& data, std::span<const double> predicted) {
  const int n = data.time.bins, w = RisingEdgeHalfWidthBins(data);
  const std::vector<int> first = FirstReturnBins(data, predicted);
  std::vector<Tally> by_time(4), by_row(data.grid_ny), by_column(data.grid_nx), by_scan(8), by_rate(4);
  // Count-rate classes: quartile edges of the predicted counts over all bins.
  std::vector<double> sorted(predicted.begin(), predicted.end());
  std::sort(sorted.begin(), sorted.end());
  const double q1 = sorted[sorted.size() / 4], q2 = sorted[sorted.size() / 2],
               q3 = sorted[3 * sorted.size() / 4];
  Tally total;
  for (int m = 0; m < data.measurements; ++m) {
    const int scan = std::min(7, static_cast<int>(data.context.scan_position[m] * 8.0));
    for (int b = 0; b < n; ++b) {
      const size_t i = static_cast<size_t>(m) * n + b;
      const double k = data.counts[i], lambda = predicted[i];
      total.Add(k, lambda);
      by_time[static_cast<int>(ClassOf(b, first[m], w))].Add(k, lambda);
      by_row[m % data.grid_ny].Add(k, lambda);
      by_column[m / data.grid_ny].Add(k, lambda);
      by_scan[scan].Add(k, lambda);
      by_rate[lambda < q1 ? 0 : lambda < q2 ? 1 : lambda < q3 ? 2 : 3].Add(k, lambda);
    }
  }
  nlohmann::json time = nlohmann::json::object();
  const char* names[] = {"before_first_return", "rising_edge", "just_after", "long_after"};
  for (int c = 0; c < 4; ++c) time[names[c]] = by_time[c].Json();
  return {{"total", total.Json()},
          {"time_relative_to_first_return", time},
          {"rising_edge_half_width_bins", w},
          {"by_row", Tallies(by_row)},
          {"by_column", Tallies(by_column)},
          {"by_scan_order_eighths", Tallies(by_scan)},
          {"by_count_rate_quartiles", Tallies(by_rate)},
          {"count_rate_quartile_edges", {q1, q2, q3}}};
}

Image ResidualStreak(const ForwardData& data, std::span<const double> predicted, int row) {
  const int n = data.time.bins;
  Image img = Image::Zeros(data.grid_nx, n);
  for (int x = 0; x < data.grid_nx; ++x) {
    const int m = x * data.grid_ny + row;
    for (int b = 0; b < n; ++b) {
      const size_t i = static_cast<size_t>(m) * n + b;
      img.at(x, b) = static_cast<float>(DevianceResidual(data.counts[i], predicted[i]));
    }
  }
  return img;
}

Image ResidualMap(const ForwardData& data, std::span<const double> predicted) {
  const int n = data.time.bins;
  Image img = Image::Zeros(data.grid_nx, data.grid_ny);
  for (int m = 0; m < data.measurements; ++m) {
    double d = 0.0;
    for (int b = 0; b < n; ++b) {
      const size_t i = static_cast<size_t>(m) * n + b;
      d += BinDeviance(data.counts[i], predicted[i]);
    }
    img.at(data.grid_nx - 1 - m / data.grid_ny, data.grid_ny - 1 - m % data.grid_ny) =
        static_cast<float>(d / n);
  }
  return img;
}

std::vector<double> ResidualAfterFirstReturn(const ForwardData& data, std::span<const double> predicted,
                                             int before, int after) {
  const int n = data.time.bins;
  const std::vector<int> first = FirstReturnBins(data, predicted);
  std::vector<double> sum(before + after + 1, 0.0), count(before + after + 1, 0.0);
  for (int m = 0; m < data.measurements; ++m) {
    if (first[m] < 0) continue;
    for (int b = std::max(0, first[m] - before); b <= std::min(n - 1, first[m] + after); ++b) {
      const size_t i = static_cast<size_t>(m) * n + b;
      sum[b - first[m] + before] += DevianceResidual(data.counts[i], predicted[i]);
      count[b - first[m] + before] += 1.0;
    }
  }
  for (size_t j = 0; j < sum.size(); ++j) sum[j] = count[j] > 0 ? sum[j] / count[j] : 0.0;
  return sum;
}

namespace {

// The wall x of the scan grid's columns and y of its rows (their sensor points), ascending; a point list
// (one column) or a grid whose points do not ascend gets grid indices instead.
struct GridCoordinates {
  std::vector<double> x, y;
  bool metres = true;
};
GridCoordinates GridCoordinatesOf(const ForwardData& data, const ScanGeometry& g) {
  GridCoordinates c;
  auto point = [&](int m) { return g.sensor_points[g.pair(m).sensor]; };
  for (int ix = 0; ix < data.grid_nx; ++ix) c.x.push_back(point(ix * data.grid_ny).x());
  for (int iy = 0; iy < data.grid_ny; ++iy) c.y.push_back(point(iy).y());
  auto ascending = [](const std::vector<double>& v) {
    for (size_t i = 1; i < v.size(); ++i)
      if (!(v[i] > v[i - 1])) return false;
    return true;
  };
  if (data.grid_nx < 2 || !ascending(c.x) || !ascending(c.y)) {
    c.metres = false;
    for (int ix = 0; ix < data.grid_nx; ++ix) c.x[ix] = ix;
    for (int iy = 0; iy < data.grid_ny; ++iy) c.y[iy] = iy;
  }
  return c;
}

void LabelGridAxes(const GridCoordinates& c, ImagePanel* p) {
  if (c.metres) return;
  p->x.label = "grid column";
  p->y.label = "grid row";
}

}  // namespace

Status WriteResidualPngs(const std::string& dir, const ForwardData& data, const ScanGeometry& geometry,
                         std::span<const double> predicted, const std::string& suffix,
                         const std::string& title, PictureView view) {
  const GridCoordinates grid = GridCoordinatesOf(data, geometry);
  const std::string what = suffix.empty() ? "before the fit" : "after the fit";
  ImagePanel streak = StreakPanel(ResidualStreak(data, predicted, data.grid_ny / 2), grid.x, data.time, 0,
                                  view, {Colormap::kCoolWarm, -3.0, 3.0, "deviance residual (sd)"});
  LabelGridAxes(grid, &streak);
  UMBRA_RETURN_IF_ERROR(
      WriteImageFigure(fmt::format("{}/residual_streak{}.png", dir, suffix),
                       {fmt::format("{}: residuals of the middle row, {}", title, what), {streak}}));
  const Image map = ResidualMap(data, predicted);
  float top = 2.0f;
  for (float v : map.pixels) top = std::max(top, v);
  ImagePanel map_panel =
      WallMapPanel(map, grid.x, grid.y, view, {Colormap::kInferno, 0.0, top, "deviance per bin"});
  LabelGridAxes(grid, &map_panel);
  UMBRA_RETURN_IF_ERROR(
      WriteImageFigure(fmt::format("{}/residual_map{}.png", dir, suffix),
                       {fmt::format("{}: deviance per point, {}", title, what), {map_panel}}));
  const int before = 20, after = std::min(data.time.bins, 200);
  const std::vector<double> profile = ResidualAfterFirstReturn(data, predicted, before, after);
  LineSeries series{"", {}, profile, false, {200, 40, 40}};
  for (size_t j = 0; j < profile.size(); ++j)
    series.x.push_back((static_cast<double>(j) - before) * data.time.bin_width_s * 1e9);
  LinePanel panel;
  panel.y_label = "mean deviance residual (sd)";
  panel.y_lines = {0};
  panel.series = {series};
  return WriteLineFigure(fmt::format("{}/residual_vs_time{}.png", dir, suffix),
                         {fmt::format("{}: residual against time, {}", title, what),
                          "time after the first return (ns)",
                          {panel}});
}

}  // namespace umbra::recon::diagnose
