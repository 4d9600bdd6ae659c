#include "core/figure.h"

#include <cairo.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "core/figure_axes.h"

namespace umbra {

Status ImagePanel::Validate() const {
  UMBRA_RETURN_IF_ERROR(image.Validate("figure panel '" + title + "'"));
  if (!std::isfinite(colour.lo) || !std::isfinite(colour.hi))
    return InvalidArgumentError(
        fmt::format("figure panel '{}': colour range [{}, {}] is not finite", title, colour.lo, colour.hi));
  for (const FigureAxis* a : {&x, &y})
    if (!std::isfinite(a->first) || !std::isfinite(a->last) || a->first == a->last)
      return InvalidArgumentError(
          fmt::format("figure panel '{}': axis '{}' spans [{}, {}]: needs two different "
                      "finite ends",
                      title, a->label, a->first, a->last));
  return Status::Ok();
}

Status ImageFigure::Validate() const {
  if (panels.empty()) return InvalidArgumentError(fmt::format("figure '{}': no panels", title));
  for (const ImagePanel& p : panels) UMBRA_RETURN_IF_ERROR(p.Validate());
  return Status::Ok();
}

Status LineFigure::Validate() const {
  if (panels.empty()) return InvalidArgumentError(fmt::format("figure '{}': no panels", title));
  int finite_x = 0;
  for (const LinePanel& p : panels) {
    if (p.height_px < 40) return InvalidArgumentError(fmt::format("figure '{}': a panel under 40 px", title));
    if (p.fixed_y && (!std::isfinite(p.y_first) || !std::isfinite(p.y_last) || p.y_first == p.y_last ||
                      (p.log_y && !(p.y_first > 0 && p.y_last > 0))))
      return InvalidArgumentError(
          fmt::format("figure '{}': panel '{}': bad fixed y range", title, p.y_label));
    for (const LineSeries& s : p.series) {
      if (s.x.size() != s.y.size())
        return InvalidArgumentError(fmt::format("figure '{}': series '{}': {} x for {} y values", title,
                                                s.name, s.x.size(), s.y.size()));
      for (double v : s.x) finite_x += std::isfinite(v);
    }
  }
  if (finite_x == 0) return InvalidArgumentError(fmt::format("figure '{}': no data to plot", title));
  return Status::Ok();
}

Rgb8 FigureRaster::at(int x, int y) const {
  const size_t i = 3 * (static_cast<size_t>(y) * width + x);
  return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

namespace {

constexpr const char* kFont = "DejaVu Sans";
constexpr double kTickFont = 12, kLabelFont = 13, kTitleFont = 15;

using SurfacePtr = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
using ContextPtr = std::unique_ptr<cairo_t, decltype(&cairo_destroy)>;

// A white canvas and its drawing context.
struct Canvas {
  SurfacePtr surface;
  ContextPtr cr;
  Canvas(int w, int h)
      : surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h), cairo_surface_destroy),
        cr(cairo_create(surface.get()), cairo_destroy) {
    cairo_set_source_rgb(cr.get(), 1, 1, 1);
    cairo_paint(cr.get());
    cairo_select_font_face(cr.get(), kFont, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  }
  cairo_t* get() const { return cr.get(); }
};

void SetColour(cairo_t* cr, Rgb8 c) { cairo_set_source_rgb(cr, c[0] / 255.0, c[1] / 255.0, c[2] / 255.0); }

enum class Anchor { kLeft, kCentre, kRight };
// Text with its baseline at y (or, `vertical`, reading upwards with its centre at (x, y)).
void Text(cairo_t* cr, double x, double y, const std::string& s, double size, Anchor anchor = Anchor::kLeft,
          bool vertical = false) {
  cairo_set_font_size(cr, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  const double shift = anchor == Anchor::kLeft     ? 0
                       : anchor == Anchor::kCentre ? e.x_advance / 2
                                                   : e.x_advance;
  cairo_save(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_move_to(cr, x, y);
  if (vertical) cairo_rotate(cr, -M_PI / 2);
  cairo_rel_move_to(cr, -shift, 0);
  cairo_show_text(cr, s.c_str());
  cairo_restore(cr);
}

// A white canvas with the figure's title centred at its top.
Canvas TitledCanvas(int width, int height, const std::string& title) {
  Canvas canvas(width, height);
  Text(canvas.get(), width / 2.0, 22, title, kTitleFont, Anchor::kCentre);
  return canvas;
}

// A one-pixel line on the pixel grid (coordinates are pixel indices).
void PixelLine(cairo_t* cr, double x0, double y0, double x1, double y1, Rgb8 c) {
  SetColour(cr, c);
  cairo_set_line_width(cr, 1);
  cairo_move_to(cr, x0 + 0.5, y0 + 0.5);
  cairo_line_to(cr, x1 + 0.5, y1 + 0.5);
  cairo_stroke(cr);
}

void Frame(cairo_t* cr, const PixelBox& b) {
  SetColour(cr, {0, 0, 0});
  cairo_set_line_width(cr, 1);
  cairo_rectangle(cr, b.left - 0.5, b.top - 0.5, b.width + 1, b.height + 1);
  cairo_stroke(cr);
}

// Pixel of data value v on an axis whose ends `first`, `last` sit at pixels p0 and p0 + length.
double AxisPixel(double v, double first, double last, double p0, double length) {
  return p0 + (v - first) / (last - first) * length;
}

constexpr Rgb8 kTickColour = {0, 0, 0}, kGridColour = {215, 215, 215};
constexpr int kTickLength = 5;

// Ticks and labels below a box (x axis), values from `first` at the left edge to `last` at the right.
void XTicks(cairo_t* cr, const PixelBox& b, double first, double last) {
  const std::vector<double> ticks = LinearTicks(first, last);
  const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : std::abs(last - first);
  for (double t : ticks) {
    const double px = std::round(AxisPixel(t, first, last, b.left, b.width - 1));
    PixelLine(cr, px, b.top + b.height, px, b.top + b.height + kTickLength, kTickColour);
    Text(cr, px, b.top + b.height + kTickLength + 14, TickLabel(t, step), kTickFont, Anchor::kCentre);
  }
}

// Ticks and labels left of (or, `right`, right of) a box, `first` at the bottom edge, `last` at the top.
void YTicks(cairo_t* cr, const PixelBox& b, double first, double last, bool right, bool log_y = false,
            bool grid = false) {
  const std::vector<double> ticks =
      log_y ? LogTicks(std::pow(10.0, first), std::pow(10.0, last)) : LinearTicks(first, last);
  const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : std::abs(last - first);
  for (double t : ticks) {
    const double v = log_y ? std::log10(t) : t;
    const double py = std::round(AxisPixel(v, first, last, b.top + b.height - 1, -(b.height - 1)));
    if (grid) PixelLine(cr, b.left, py, b.left + b.width - 1, py, kGridColour);
    const std::string label =
        log_y ? fmt::format("1e{}", static_cast<int>(std::lround(v))) : TickLabel(t, step);
    if (right) {
      PixelLine(cr, b.left + b.width, py, b.left + b.width + kTickLength, py, kTickColour);
      Text(cr, b.left + b.width + kTickLength + 3, py + 4, label, kTickFont);
    } else {
      PixelLine(cr, b.left - 1 - kTickLength, py, b.left - 1, py, kTickColour);
      Text(cr, b.left - kTickLength - 4, py + 4, label, kTickFont, Anchor::kRight);
    }
  }
}

// The plotted size of an image dimension: small images enlarged by an integer factor to at least 480
// pixels, large ones shrunk to 800.
int PlotSize(int pixels) {
  if (pixels < 480) return pixels * ((480 + pixels - 1) / pixels);
  return std::min(pixels, 800);
}

// The image's colours in a cairo surface of its own size.
SurfacePtr ColourImage(const ImagePanel& p) {
  SurfacePtr s(cairo_image_surface_create(CAIRO_FORMAT_RGB24, p.image.width, p.image.height),
               cairo_surface_destroy);
  cairo_surface_flush(s.get());
  unsigned char* data = cairo_image_surface_get_data(s.get());
  const int stride = cairo_image_surface_get_stride(s.get());
  const double span = p.colour.hi - p.colour.lo;
  for (int y = 0; y < p.image.height; ++y) {
    auto* row = reinterpret_cast<std::uint32_t*>(data + static_cast<size_t>(y) * stride);
    for (int x = 0; x < p.image.width; ++x) {
      const float v = p.image.at(x, y);
      const Rgb8 c =
          std::isnan(v) ? NanRgb() : ColormapRgb(p.colour.map, span != 0 ? (v - p.colour.lo) / span : 0);
      row[x] = (std::uint32_t{c[0]} << 16) | (std::uint32_t{c[1]} << 8) | c[2];
    }
  }
  cairo_surface_mark_dirty(s.get());
  return s;
}

void DrawImage(cairo_t* cr, const ImagePanel& p, const PixelBox& b) {
  SurfacePtr image = ColourImage(p);
  cairo_save(cr);
  cairo_rectangle(cr, b.left, b.top, b.width, b.height);
  cairo_clip(cr);
  cairo_translate(cr, b.left, b.top);
  cairo_scale(cr, static_cast<double>(b.width) / p.image.width,
              static_cast<double>(b.height) / p.image.height);
  cairo_set_source_surface(cr, image.get(), 0, 0);
  const bool enlarged = b.width >= p.image.width && b.height >= p.image.height;
  cairo_pattern_set_filter(cairo_get_source(cr), enlarged ? CAIRO_FILTER_NEAREST : CAIRO_FILTER_GOOD);
  cairo_paint(cr);
  cairo_restore(cr);
}

// The colour bar: the map from lo at the bottom to hi at the top, ticks and the unit label on its right.
void DrawColourBar(cairo_t* cr, const ColourScale& c, const PixelBox& b) {
  for (int y = 0; y < b.height; ++y) {
    const double t = b.height > 1 ? 1.0 - static_cast<double>(y) / (b.height - 1) : 1.0;
    PixelLine(cr, b.left, b.top + y, b.left + b.width - 1, b.top + y, ColormapRgb(c.map, t));
  }
  Frame(cr, b);
  YTicks(cr, b, c.lo, c.hi, true);
  Text(cr, b.left + b.width + 62, b.top + b.height / 2.0, c.label, kLabelFont, Anchor::kCentre, true);
}

constexpr int kLeft = 78, kBarGap = 14, kBarWidth = 18, kBarRight = 84, kBottom = 54, kTitleTop = 34;

FigureRaster Finish(const Canvas& canvas, int w, int h) {
  FigureRaster r;
  r.width = w, r.height = h;
  r.rgb.resize(static_cast<size_t>(w) * h * 3);
  cairo_surface_flush(canvas.surface.get());
  const unsigned char* data = cairo_image_surface_get_data(canvas.surface.get());
  const int stride = cairo_image_surface_get_stride(canvas.surface.get());
  for (int y = 0; y < h; ++y) {
    const auto* row = reinterpret_cast<const std::uint32_t*>(data + static_cast<size_t>(y) * stride);
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &r.rgb[3 * (static_cast<size_t>(y) * w + x)];
      p[0] = (row[x] >> 16) & 0xff, p[1] = (row[x] >> 8) & 0xff, p[2] = row[x] & 0xff;
    }
  }
  return r;
}

Status CairoStatus(const Canvas& canvas, const std::string& what) {
  const cairo_status_t s = cairo_status(canvas.get());
  if (s != CAIRO_STATUS_SUCCESS) return InternalError(what + ": cairo: " + cairo_status_to_string(s));
  return Status::Ok();
}

}  // namespace

Result<FigureRaster> RenderImageFigure(const ImageFigure& f) {
  UMBRA_RETURN_IF_ERROR(f.Validate());
  bool panel_titles = false;
  for (const ImagePanel& p : f.panels) panel_titles |= !p.title.empty();
  const int top = kTitleTop + (panel_titles ? 20 : 0);
  std::vector<PixelBox> plots, bars;
  int width = 0, plot_height = 0;
  for (const ImagePanel& p : f.panels) {
    PixelBox b{width + kLeft, top, PlotSize(p.image.width), PlotSize(p.image.height)};
    plots.push_back(b);
    bars.push_back({b.left + b.width + kBarGap, top, kBarWidth, b.height});
    width = bars.back().left + kBarWidth + kBarRight;
    plot_height = std::max(plot_height, b.height);
  }
  const int height = top + plot_height + kBottom;
  const Canvas canvas = TitledCanvas(width, height, f.title);
  cairo_t* cr = canvas.get();
  for (size_t i = 0; i < f.panels.size(); ++i) {
    const ImagePanel& p = f.panels[i];
    const PixelBox& b = plots[i];
    if (!p.title.empty()) Text(cr, b.left + b.width / 2.0, top - 8, p.title, kLabelFont, Anchor::kCentre);
    DrawImage(cr, p, b);
    Frame(cr, b);
    XTicks(cr, b, p.x.first, p.x.last);
    YTicks(cr, b, p.y.first, p.y.last, false);
    Text(cr, b.left + b.width / 2.0, b.top + b.height + 46, p.x.label, kLabelFont, Anchor::kCentre);
    Text(cr, b.left - 60, b.top + b.height / 2.0, p.y.label, kLabelFont, Anchor::kCentre, true);
    DrawColourBar(cr, p.colour, bars[i]);
  }
  UMBRA_RETURN_IF_ERROR(CairoStatus(canvas, "figure '" + f.title + "'"));
  FigureRaster r = Finish(canvas, width, height);
  r.plots = std::move(plots);
  r.colour_bars = std::move(bars);
  return r;
}

Result<FigureRaster> RenderLineFigure(const LineFigure& f) {
  UMBRA_RETURN_IF_ERROR(f.Validate());
  constexpr int kWidth = 900, kLineLeft = 92, kRight = 24, kGap = 18;
  double x0 = INFINITY, x1 = -INFINITY;
  for (const LinePanel& p : f.panels)
    for (const LineSeries& s : p.series)
      for (double v : s.x)
        if (std::isfinite(v)) x0 = std::min(x0, v), x1 = std::max(x1, v);
  if (x1 == x0) x0 -= 0.5, x1 += 0.5;
  std::vector<PixelBox> plots;
  int y = kTitleTop;
  for (const LinePanel& p : f.panels) {
    plots.push_back({kLineLeft, y, kWidth - kLineLeft - kRight, p.height_px});
    y += p.height_px + kGap;
  }
  const int height = y - kGap + kBottom;
  const Canvas canvas = TitledCanvas(kWidth, height, f.title);
  cairo_t* cr = canvas.get();
  for (size_t i = 0; i < f.panels.size(); ++i) {
    const LinePanel& p = f.panels[i];
    const PixelBox& b = plots[i];
    // The y range on the drawn scale (log10 of the values for a log axis).
    auto scale = [&](double v) { return p.log_y ? (v > 0 ? std::log10(v) : NAN) : v; };
    double y0 = INFINITY, y1 = -INFINITY;
    if (p.fixed_y) {
      y0 = scale(p.y_first), y1 = scale(p.y_last);
    } else {
      for (const LineSeries& s : p.series)
        for (double v : s.y)
          if (std::isfinite(scale(v))) y0 = std::min(y0, scale(v)), y1 = std::max(y1, scale(v));
      if (!std::isfinite(y0)) y0 = 0, y1 = 1;
      if (p.log_y) {
        y0 = std::floor(y0 + std::log10(0.8)), y1 = std::ceil(y1 + std::log10(1.2));
      } else {
        const double pad = y1 > y0 ? 0.05 * (y1 - y0) : 0.5;
        y0 -= pad, y1 += pad;
      }
    }
    YTicks(cr, b, y0, y1, false, p.log_y, true);
    auto px = [&](double v) { return AxisPixel(v, x0, x1, b.left, b.width - 1) + 0.5; };
    auto py = [&](double v) {
      const double s = std::clamp(scale(v), std::min(y0, y1), std::max(y0, y1));
      return AxisPixel(s, y0, y1, b.top + b.height - 1, -(b.height - 1)) + 0.5;
    };
    for (double r : p.y_lines)
      PixelLine(cr, b.left, std::floor(py(r)), b.left + b.width - 1, std::floor(py(r)), {0, 0, 0});
    cairo_save(cr);
    cairo_rectangle(cr, b.left, b.top, b.width, b.height);
    cairo_clip(cr);
    for (const LineSeries& s : p.series) {
      SetColour(cr, s.colour);
      cairo_set_line_width(cr, 1.5);
      bool open = false;
      for (size_t k = 0; k < s.x.size(); ++k) {
        const bool ok = std::isfinite(s.x[k]) && std::isfinite(scale(s.y[k]));
        if (s.dots) {
          if (ok) cairo_rectangle(cr, px(s.x[k]) - 1.5, py(s.y[k]) - 1.5, 3, 3);
        } else if (ok) {
          open ? cairo_line_to(cr, px(s.x[k]), py(s.y[k])) : cairo_move_to(cr, px(s.x[k]), py(s.y[k]));
          open = true;
        } else {
          open = false;
        }
      }
      s.dots ? cairo_fill(cr) : cairo_stroke(cr);
    }
    cairo_restore(cr);
    Frame(cr, b);
    Text(cr, 22, b.top + b.height / 2.0, p.y_label, kLabelFont, Anchor::kCentre, true);
    // The legend: the named series, top right of the panel.
    int row = 0;
    for (const LineSeries& s : p.series) {
      if (s.name.empty()) continue;
      const double ly = b.top + 18 + 18 * row++, lx = b.left + b.width - 160;
      SetColour(cr, s.colour);
      s.dots ? cairo_rectangle(cr, lx + 8, ly - 5.5, 4, 4) : cairo_rectangle(cr, lx, ly - 4.5, 20, 2);
      cairo_fill(cr);
      Text(cr, lx + 28, ly, s.name, kTickFont);
    }
  }
  XTicks(cr, plots.back(), x0, x1);
  for (size_t i = 0; i + 1 < plots.size(); ++i)  // tick marks on the upper panels too, without labels
    for (double t : LinearTicks(x0, x1)) {
      const double tx = std::round(AxisPixel(t, x0, x1, plots[i].left, plots[i].width - 1));
      PixelLine(cr, tx, plots[i].top + plots[i].height, tx, plots[i].top + plots[i].height + kTickLength,
                kTickColour);
    }
  const PixelBox& last = plots.back();
  Text(cr, last.left + last.width / 2.0, last.top + last.height + 46, f.x_label, kLabelFont, Anchor::kCentre);
  UMBRA_RETURN_IF_ERROR(CairoStatus(canvas, "figure '" + f.title + "'"));
  FigureRaster r = Finish(canvas, kWidth, height);
  r.plots = std::move(plots);
  return r;
}

Status WriteImageFigure(const std::string& path, const ImageFigure& figure) {
  Result<FigureRaster> r = RenderImageFigure(figure);
  if (!r.ok()) return r.status().WithContext(path);
  return WritePngRgb(path, r->width, r->height, r->rgb);
}

Status WriteLineFigure(const std::string& path, const LineFigure& figure) {
  Result<FigureRaster> r = RenderLineFigure(figure);
  if (!r.ok()) return r.status().WithContext(path);
  return WritePngRgb(path, r->width, r->height, r->rgb);
}

}  // namespace umbra
