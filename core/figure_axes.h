// What a figure's axes and colour scale show: round tick values and their labels, the robust value range of
// a picture (outliers do not set it), and the one view convention every picture follows.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "core/status.h"

namespace umbra {

// Pictures of the hidden scene are drawn as seen from the relay wall (kWall: looking into +z with +y up, so
// +x points to the viewer's left: column 0 is the largest x); kBehind flips x (seen from behind the scene,
// +x to the right). Text on a target that faces the wall reads correctly in kWall.
enum class PictureView { kWall, kBehind };
const char* PictureViewName(PictureView view);  // "wall", "behind"

// About `target` round values (1, 2 or 5 times a power of ten) within [min(a, b), max(a, b)], ascending.
std::vector<double> LinearTicks(double a, double b, int target = 5);
// The powers of ten within [lo, hi] (lo > 0), ascending; every second or fifth one over many decades.
std::vector<double> LogTicks(double lo, double hi);
// A tick label with as many decimals as `step` (the spacing of the ticks) needs: "0.25", "-1", "1e-05".
std::string TickLabel(double value, double step);

struct ValueRange {
  double lo = 0, hi = 1;
};
// Options of RobustRange: the range spans the [lo_quantile, hi_quantile] quantiles of the finite values,
// widened by `pad` of that spread on each side and to at least `min_span`.
struct RobustRangeOptions {
  double lo_quantile = 0.02, hi_quantile = 0.98;
  double pad = 0.05;
  double min_span = 0;
  Status Validate() const;
};
// The colour range of a picture; NaN and infinite values are ignored. Without finite values: [0, 1].
ValueRange RobustRange(std::span<const float> values, const RobustRangeOptions& options = {});

}  // namespace umbra
