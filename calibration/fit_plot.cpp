#include "calibration/fit_plot.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "calibration/bitmap_font.h"
#include "calibration/poisson_deviance.h"
#include "core/png_io.h"

namespace umbra::calibration {

Status FitPlot::Validate() const {
  if (x.size() < 2 || data.size() != x.size() || model.size() != x.size())
    return InvalidArgumentError(
        fmt::format("fit plot: need >= 2 bins with data and model each, got {} x, {} data, {} model",
                    x.size(), data.size(), model.size()));
  return Status::Ok();
}

namespace {

struct Rgb {
  std::uint8_t r, g, b;
};
constexpr Rgb kBlack{0, 0, 0}, kGrey{200, 200, 200}, kData{30, 30, 30}, kModel{220, 40, 40};

class Canvas {
 public:
  Canvas(int w, int h) : w_(w), h_(h), rgb_(3 * static_cast<size_t>(w) * h, 255) {}
  void Set(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= w_ || y >= h_) return;
    const size_t i = 3 * (static_cast<size_t>(y) * w_ + x);
    rgb_[i] = c.r, rgb_[i + 1] = c.g, rgb_[i + 2] = c.b;
  }
  void Line(double x0, double y0, double x1, double y1, Rgb c) {
    const int steps = static_cast<int>(std::max(std::abs(x1 - x0), std::abs(y1 - y0))) + 1;
    for (int s = 0; s <= steps; ++s) {
      const double f = static_cast<double>(s) / steps;
      Set(static_cast<int>(std::lround(x0 + f * (x1 - x0))),
          static_cast<int>(std::lround(y0 + f * (y1 - y0))), c);
    }
  }
  void Dot(double x, double y, Rgb c) {
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        Set(static_cast<int>(std::lround(x)) + dx, static_cast<int>(std::lround(y)) + dy, c);
  }
  // Text at (x, y) top-left, glyphs scaled by 2 (12 px per character); vertical: rotated to read upwards.
  void Text(int x, int y, const std::string& s, bool vertical = false) {
    for (size_t i = 0; i < s.size(); ++i) {
      const auto& g = Glyph(s[i]);
      for (int row = 0; row < 7; ++row)
        for (int col = 0; col < 5; ++col) {
          if (!(g[row] & (0x10 >> col))) continue;
          for (int k = 0; k < 4; ++k) {
            const int px = 2 * col + (k & 1), py = 2 * row + (k >> 1);
            const int along = static_cast<int>(i) * 12;
            if (vertical)
              Set(x + py, y - along - px, kBlack);
            else
              Set(x + along + px, y + py, kBlack);
          }
        }
    }
  }
  static int TextWidth(const std::string& s) { return static_cast<int>(s.size()) * 12; }
  const std::vector<std::uint8_t>& rgb() const { return rgb_; }

 private:
  int w_, h_;
  std::vector<std::uint8_t> rgb_;
};

std::string TickLabel(double v) {
  if (v == 0) return "0";
  const double a = std::abs(v);
  if (a >= 1e5 || a < 1e-2) return fmt::format("{:.1e}", v);
  return fmt::format("{:.4g}", v);
}

// About five round tick values over [lo, hi].
std::vector<double> Ticks(double lo, double hi) {
  const double raw = (hi - lo) / 5.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double step = raw / mag < 2 ? 2 * mag : raw / mag < 5 ? 5 * mag : 10 * mag;
  std::vector<double> t;
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) t.push_back(v);
  return t;
}

}  // namespace

Status WriteFitPlot(const std::string& path, const FitPlot& plot) {
  UMBRA_RETURN_IF_ERROR(plot.Validate());
  constexpr int kW = 900, kH = 700, kLeft = 110, kRight = 20, kTop = 40;
  constexpr int kMainH = 430, kGap = 20, kResH = 130;
  const int res_top = kTop + kMainH + kGap;
  Canvas c(kW, kH);
  const double x0 = plot.x.front(), x1 = plot.x.back();
  double ymax = 1.0, ymin = 1e300;
  for (size_t i = 0; i < plot.x.size(); ++i) {
    ymax = std::max({ymax, plot.data[i], plot.model[i]});
    if (plot.data[i] > 0) ymin = std::min(ymin, plot.data[i]);
    if (plot.model[i] > 0) ymin = std::min(ymin, plot.model[i]);
  }
  const double ly0 = std::floor(std::log10(std::max(std::min(ymin, ymax), 0.5) * 0.8));
  const double ly1 = std::ceil(std::log10(ymax * 1.2));
  const double pw = kW - kLeft - kRight;
  auto px = [&](double x) { return kLeft + (x - x0) / (x1 - x0) * pw; };
  auto py = [&](double y) {
    const double l = std::log10(std::max(y, std::pow(10.0, ly0)));
    return kTop + (ly1 - l) / (ly1 - ly0) * kMainH;
  };
  constexpr double kResMax = 5.0;
  auto pr = [&](double r) {
    return res_top + (kResMax - std::clamp(r, -kResMax, kResMax)) / (2 * kResMax) * kResH;
  };
  // Grid, frames and ticks.
  for (double l = ly0; l <= ly1; l += 1.0) {
    c.Line(kLeft, py(std::pow(10.0, l)), kW - kRight, py(std::pow(10.0, l)), kGrey);
    const std::string label = fmt::format("1e{}", static_cast<int>(l));
    c.Text(kLeft - 8 - Canvas::TextWidth(label), static_cast<int>(py(std::pow(10.0, l))) - 7, label);
  }
  for (double r : {-3.0, 0.0, 3.0}) {
    c.Line(kLeft, pr(r), kW - kRight, pr(r), r == 0 ? kBlack : kGrey);
    const std::string label = TickLabel(r);
    c.Text(kLeft - 8 - Canvas::TextWidth(label), static_cast<int>(pr(r)) - 7, label);
  }
  for (double t : Ticks(x0, x1)) {
    c.Line(px(t), kTop + kMainH, px(t), kTop + kMainH - 6, kBlack);
    c.Line(px(t), res_top + kResH, px(t), res_top + kResH - 6, kBlack);
    const std::string label = TickLabel(t);
    c.Text(static_cast<int>(px(t)) - Canvas::TextWidth(label) / 2, res_top + kResH + 8, label);
  }
  for (int top : {kTop, res_top}) {
    const int bottom = top == kTop ? kTop + kMainH : res_top + kResH;
    c.Line(kLeft, top, kW - kRight, top, kBlack);
    c.Line(kLeft, bottom, kW - kRight, bottom, kBlack);
    c.Line(kLeft, top, kLeft, bottom, kBlack);
    c.Line(kW - kRight, top, kW - kRight, bottom, kBlack);
  }
  // Data, model, residuals.
  for (size_t i = 0; i < plot.x.size(); ++i) {
    if (plot.data[i] > 0) c.Dot(px(plot.x[i]), py(plot.data[i]), kData);
    c.Dot(px(plot.x[i]), pr(-PoissonDevianceResidual(plot.model[i], plot.data[i])), kData);
  }
  for (size_t i = 1; i < plot.x.size(); ++i) {
    c.Line(px(plot.x[i - 1]), py(plot.model[i - 1]), px(plot.x[i]), py(plot.model[i]), kModel);
    c.Line(px(plot.x[i - 1]), py(plot.model[i - 1]) + 1, px(plot.x[i]), py(plot.model[i]) + 1, kModel);
  }
  // Labels.
  c.Text(kLeft, 12, plot.title);
  c.Text(kLeft + static_cast<int>(pw) / 2 - Canvas::TextWidth(plot.x_label) / 2, kH - 24, plot.x_label);
  c.Text(14, kTop + kMainH / 2 + Canvas::TextWidth(plot.y_label) / 2, plot.y_label, true);
  const std::string res_label = "residual (sd)";
  c.Text(14, res_top + kResH / 2 + Canvas::TextWidth(res_label) / 2, res_label, true);
  const std::string legend = "dots: data   red: model";
  c.Text(kW - kRight - 10 - Canvas::TextWidth(legend), kTop + 10, legend);
  return WritePngRgb(path, kW, kH, c.rgb());
}

}  // namespace umbra::calibration
