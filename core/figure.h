// Figures a person reads, drawn with cairo and written as PNG (atomically): image panels with axes in data
// units, tick labels, a colour bar with tick values and a unit, and a title; line plots (linear or log y,
// several series, panels stacked on one x axis, e.g. a residual panel below the fit).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/png_io.h"
#include "core/status.h"

namespace umbra {

// An axis: its label (with the unit) and the data coordinates at the two edges of the plotted area: `first`
// at the left (x) or bottom (y) edge, `last` at the right or top edge. first > last runs the axis backwards.
struct FigureAxis {
  std::string label;
  double first = 0, last = 1;
};

struct ColourScale {
  Colormap map = Colormap::kViridis;
  double lo = 0, hi = 1;  // values mapped to the bottom and the top of the map (clamped)
  std::string label;      // with the unit, e.g. "depth (m)"
};

// One picture: image column 0 is drawn at x.first's edge, row 0 at the top (y.last's edge); every pixel
// spans an equal share of each axis. The picture is enlarged (nearest neighbour) to a readable size.
struct ImagePanel {
  std::string title;  // above the panel; may be empty when the figure has one panel
  Image image;
  ColourScale colour;
  FigureAxis x, y;
  Status Validate() const;
};

struct ImageFigure {
  std::string title;
  std::vector<ImagePanel> panels;  // side by side, each with its own colour bar
  Status Validate() const;
};

struct LineSeries {
  std::string name;  // in the legend; empty: not listed
  std::vector<double> x, y;
  bool dots = false;  // dots at the points instead of a line through them; NaN y breaks a line
  Rgb8 colour = {30, 30, 30};
};

struct LinePanel {
  std::string y_label;
  bool log_y = false;    // decades; values <= 0 are not drawn
  bool fixed_y = false;  // y from y_first to y_last (values beyond are clamped to the edge), else the data's
  double y_first = 0, y_last = 1;
  std::vector<double> y_lines;  // horizontal reference lines (e.g. 0 of a residual)
  int height_px = 430;
  std::vector<LineSeries> series;
};

struct LineFigure {
  std::string title;
  std::string x_label;
  std::vector<LinePanel> panels;  // stacked top to bottom, sharing the x axis (the data's x range)
  Status Validate() const;
};

// Where a figure put things, in pixels of the raster: the plotted areas, the colour bars.
struct PixelBox {
  int left = 0, top = 0, width = 0, height = 0;
};
struct FigureRaster {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // 3 bytes a pixel, row-major, row 0 at the top
  std::vector<PixelBox> plots, colour_bars;
  Rgb8 at(int x, int y) const;
};

Result<FigureRaster> RenderImageFigure(const ImageFigure& figure);
Result<FigureRaster> RenderLineFigure(const LineFigure& figure);
Status WriteImageFigure(const std::string& path, const ImageFigure& figure);
Status WriteLineFigure(const std::string& path, const LineFigure& figure);

}  // namespace umbra
