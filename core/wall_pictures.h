// Pictures of data over the relay wall, in the view of core/figure_axes.h: maps over the wall grid (depth,
// intensity, residuals, errors) and streaks (one row of wall points against time). The axes are in metres
// on the wall and nanoseconds of time; the view decides which way x runs.
#pragma once

#include <vector>

#include "core/figure.h"
#include "core/figure_axes.h"
#include "core/time_axis.h"

namespace umbra {

// The data edges of n evenly spaced cells with these centres (ascending or not): centre -+ half a cell.
FigureAxis CellAxis(const std::string& label, const std::vector<double>& centres);

// A map over the wall grid. `wall_image` is drawn as seen from the wall (column 0 = largest x, row 0 =
// largest y: recon's ImageCol / ImageRow); x and y are the grid's cell centres, ascending. kBehind mirrors
// the columns so that x runs left to right.
ImagePanel WallMapPanel(const Image& wall_image, const std::vector<double>& x, const std::vector<double>& y,
                        PictureView view, const ColourScale& colour);

// A streak: column k holds the wall point at x[k] (x ascending), row r the histogram bin first_bin + r of
// `time`. Drawn with x across in the view and time (ns) running down.
ImagePanel StreakPanel(const Image& by_point, const std::vector<double>& x, const TimeAxis& time,
                       int first_bin, PictureView view, const ColourScale& colour);

// The image with its columns in reverse order (the other view).
Image MirrorColumns(const Image& image);

}  // namespace umbra
