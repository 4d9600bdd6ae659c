#include "core/figure_axes.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace umbra {

const char* PictureViewName(PictureView view) { return view == PictureView::kWall ? "wall" : "behind"; }

std::vector<double> LinearTicks(double a, double b, int target) {
  const double lo = std::min(a, b), hi = std::max(a, b);
  if (!std::isfinite(lo) || !std::isfinite(hi) || target < 1) return {};
  if (hi == lo) return {lo};
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double r = raw / mag;
  const double step = (r < 1.5 ? 1 : r < 3.5 ? 2 : r < 7.5 ? 5 : 10) * mag;
  std::vector<double> ticks;
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; k += 1)
    ticks.push_back(std::abs(k) < 0.5 ? 0.0 : k * step);  // an exact 0, never -0 or 1e-17
  return ticks;
}

std::vector<double> LogTicks(double lo, double hi) {
  if (!(lo > 0) || !(hi >= lo) || !std::isfinite(hi)) return {};
  const int first = static_cast<int>(std::ceil(std::log10(lo) - 1e-9));
  const int last = static_cast<int>(std::floor(std::log10(hi) + 1e-9));
  const int every = last - first > 12 ? 5 : last - first > 6 ? 2 : 1;
  std::vector<double> ticks;
  for (int e = first; e <= last; ++e)
    if ((e - first) % every == 0) ticks.push_back(std::pow(10.0, e));
  return ticks;
}

std::string TickLabel(double value, double step) {
  if (value == 0) return "0";
  const double a = std::abs(value);
  if (a >= 1e5 || a < 1e-3) return fmt::format("{:.0e}", value);
  const int decimals = step > 0 ? std::clamp(static_cast<int>(std::ceil(-std::log10(step) - 1e-9)), 0, 6) : 3;
  return fmt::format("{:.{}f}", value, decimals);
}

Status RobustRangeOptions::Validate() const {
  if (!(lo_quantile >= 0 && lo_quantile < hi_quantile && hi_quantile <= 1))
    return InvalidArgumentError("robust range: expected 0 <= lo_quantile < hi_quantile <= 1");
  if (!(pad >= 0) || !(min_span >= 0))
    return InvalidArgumentError("robust range: pad and min_span must be >= 0");
  return Status::Ok();
}

ValueRange RobustRange(std::span<const float> values, const RobustRangeOptions& o) {
  std::vector<float> finite;
  finite.reserve(values.size());
  for (float v : values)
    if (std::isfinite(v)) finite.push_back(v);
  if (finite.empty()) return {};
  auto quantile = [&](double q) {
    const size_t k =
        std::min(finite.size() - 1, static_cast<size_t>(std::floor(q * (finite.size() - 1) + 0.5)));
    std::nth_element(finite.begin(), finite.begin() + k, finite.end());
    return static_cast<double>(finite[k]);
  };
  double lo = quantile(o.lo_quantile), hi = quantile(o.hi_quantile);
  const double spread = hi - lo;
  lo -= o.pad * spread, hi += o.pad * spread;
  // A flat picture still gets a span: the minimum asked for, or a small one around its value.
  const double span = std::max(o.min_span, hi > lo ? 0.0 : std::max(1e-6, 1e-3 * std::abs(lo)));
  if (hi - lo < span) {
    const double mid = 0.5 * (lo + hi);
    lo = mid - span / 2, hi = mid + span / 2;
  }
  return {lo, hi};
}

}  // namespace umbra
