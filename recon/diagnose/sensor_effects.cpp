// The sensor-side effects: each changes the SensorModel fields that sim/sensor_response.h turns into
// expected counts, so the diagnosis models them with the simulator's own physics.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "recon/diagnose/effect.h"

namespace umbra::recon::diagnose {
namespace {

// Starting values lo, lo + step, ..., hi.
std::vector<double> Range(double lo, double hi, double step) {
  std::vector<double> v;
  for (double x = lo; x <= hi + 1e-9 * step; x += step) v.push_back(x);
  return v;
}

// The IRF convolved with a kernel whose mass over delays [a, b) ps is mass(a, b), zero outside [lo, hi): an
// analytic IRF becomes a table on a grid of step_ps first, a measured table keeps its own grid.
template <class Mass>
void ConvolveIrf(Irf* irf, double step_ps, double lo_ps, double hi_ps, Mass mass) {
  if (irf->model != IrfModel::kTable) {
    double start = 0.0;
    irf->table = irf->Discretise(step_ps, &start);
    irf->table_start_ps = start;
    irf->table_step_ps = step_ps;
    irf->model = IrfModel::kTable;
  }
  const double s = irf->table_step_ps;
  const int k0 = static_cast<int>(std::floor(lo_ps / s)), k1 = static_cast<int>(std::ceil(hi_ps / s));
  std::vector<double> kernel(k1 - k0 + 1);
  double sum = 0.0;
  for (int k = k0; k <= k1; ++k) sum += kernel[k - k0] = mass((k - 0.5) * s, (k + 0.5) * s);
  if (!(sum > 0.0)) return;
  std::vector<double> out(irf->table.size() + kernel.size() - 1, 0.0);
  for (size_t i = 0; i < irf->table.size(); ++i)
    for (size_t k = 0; k < kernel.size(); ++k) out[i + k] += irf->table[i] * kernel[k] / sum;
  irf->table = std::move(out);
  irf->table_start_ps += k0 * s;
}

// The IRF wider than modelled, by one of four shapes: a Gaussian jitter (independent jitters add in
// variance), an exponential tail on the whole response, a box of a few bins (a timing window, a smeared
// sync), or a tail holding a fraction of the response: a two-component IRF, the fast response plus a slow
// exponential (the diffusion tail of a SPAD: carriers absorbed outside the depletion layer drift in late,
// Ghioni et al. 2007; cf. shared/data/irf/jitter.mat, fitted by two EMGs in docs/calibration.md).
class TemporalBlur final : public Effect {
 public:
  // The longest tail_fraction tail: 0.5 ns, where a SPAD's afterpulses (after its hold-off) begin; the
  // afterpulsing effect's delays start there, so a signal-proportional tail gets one name either way.
  static constexpr double kMaxTailPs = 500.0;
  enum class Shape { kGaussian, kExponentialTail, kBox, kTailFraction };
  explicit TemporalBlur(Shape shape) : shape_(shape) {}
  std::string name() const override { return "temporal_blur"; }
  std::string variant() const override {
    switch (shape_) {
      case Shape::kGaussian:
        return "gaussian";
      case Shape::kExponentialTail:
        return "exponential_tail";
      case Shape::kBox:
        return "box";
      case Shape::kTailFraction:
        return "tail_fraction";
    }
    return {};
  }
  std::vector<EffectParameter> parameters(const EffectContext& c) const override {
    const double w = c.bin_width_ps;
    switch (shape_) {
      case Shape::kGaussian:
        return {{"extra_sigma_ps", "ps", 0.0, 40.0 * w, {0.5 * w, 2.0 * w, 5.0 * w}}};
      case Shape::kExponentialTail:
        return {{"tail_ps", "ps", 0.0, 40.0 * w, {0.5 * w, 2.0 * w, 5.0 * w, 15.0 * w}}};
      case Shape::kBox:
        return {{"box_width_ps", "ps", 0.0, 20.0 * w, {1.0 * w, 3.0 * w, 6.0 * w}}};
      case Shape::kTailFraction: {
        // A response's tail ends where afterpulsing's delays begin (kMaxTailPs).
        const auto start = [&](double bins) { return std::min(bins * w, 0.8 * kMaxTailPs); };
        return {{"tail_fraction", "1", 0.0, 1.0, {0.0, 0.1, 0.3}},
                {"tail_ps",
                 "ps",
                 std::min(0.5 * w, 0.1 * kMaxTailPs),
                 kMaxTailPs,
                 {start(5.0), start(2.0), start(15.0)}}};
      }
    }
    return {};
  }
  void Apply(std::span<const double> p, const EffectContext& c, SensorModel* model) const override {
    const double x = std::max(p[0], 0.0);
    Irf& irf = model->irf;
    if (shape_ == Shape::kTailFraction) {
      ApplyTailFraction(std::min(x, 1.0), std::max(p[1], 1e-3), c.bin_width_ps / 8.0, &irf);
      return;
    }
    const double step = c.bin_width_ps / 8.0;  // of an analytic IRF made a table
    switch (shape_) {
      case Shape::kGaussian: {
        if (irf.model != IrfModel::kTable) {
          irf.sigma_ps = std::sqrt(irf.sigma_ps * irf.sigma_ps + x * x);
          return;
        }
        if (x <= 1e-3 * irf.table_step_ps) return;
        const auto cdf = [x](double t) { return 0.5 * std::erfc(-t / (x * std::sqrt(2.0))); };
        ConvolveIrf(&irf, step, -4.0 * x, 4.0 * x, [&](double a, double b) { return cdf(b) - cdf(a); });
        return;
      }
      case Shape::kExponentialTail: {
        if (x <= 1e-3 * step) return;
        if (irf.model == IrfModel::kGaussian) {  // exactly an exponentially modified Gaussian
          irf.model = IrfModel::kEmg;
          irf.tau_ps = x;
          return;
        }
        const auto cdf = [x](double t) { return t <= 0.0 ? 0.0 : 1.0 - std::exp(-t / x); };
        ConvolveIrf(&irf, step, 0.0, 10.0 * x, [&](double a, double b) { return cdf(b) - cdf(a); });
        return;
      }
      case Shape::kBox: {
        if (x <= 1e-3 * step) return;
        // Centred on zero delay, so that it widens without shifting.
        ConvolveIrf(&irf, step, -0.5 * x, 0.5 * x, [&](double a, double b) {
          return std::max(0.0, std::min(b, 0.5 * x) - std::max(a, -0.5 * x));
        });
        return;
      }
      case Shape::kTailFraction:
        return;
    }
  }
  std::string Describe(std::span<const double> p, const EffectContext& c) const override {
    const double bins = p[0] / c.bin_width_ps;
    switch (shape_) {
      case Shape::kGaussian:
        return fmt::format(
            "the recording is blurred in time more than the model: an extra Gaussian jitter of {:.1f} ps "
            "({:.1f} bins) sigma, modelled as a wider IRF",
            p[0], bins);
      case Shape::kExponentialTail:
        return fmt::format(
            "the recording decays more slowly after each return than the model: an exponential tail of "
            "{:.1f} ps ({:.1f} bins) on the IRF (a SPAD diffusion tail)",
            p[0], bins);
      case Shape::kBox:
        return fmt::format(
            "the recording is blurred in time by about {:.1f} bins ({:.0f} ps) more than the model: "
            "modelled as a box IRF",
            bins, p[0]);
      case Shape::kTailFraction:
        return fmt::format(
            "a share of {:.2f} of the response arrives late, in a slow exponential tail of {:.0f} ps "
            "({:.1f} bins) after the fast part: a two-component IRF (a SPAD's diffusion tail)",
            p[0], p[1], p[1] / c.bin_width_ps);
    }
    return {};
  }

 private:
  // The response becomes (1 - f) fast + f (fast convolved with an exponential of mean tau): an analytic
  // Gaussian or EMG becomes exactly IrfModel::kEmg2 (the bin-integrated IRF code the simulator uses; a
  // Gaussian's fast part is an EMG of a negligible 1e-3 sigma tail), a table (or an EMG2 already) is
  // convolved with the kernel (1 - f) delta + f exponential.
  static void ApplyTailFraction(double f, double tau, double step, Irf* irf) {
    if (f <= 0.0) return;
    if (irf->model == IrfModel::kGaussian || irf->model == IrfModel::kEmg) {
      if (irf->model == IrfModel::kGaussian) irf->tau_ps = 1e-3 * std::max(irf->sigma_ps, 1e-3);
      irf->model = IrfModel::kEmg2;
      irf->tau2_ps = tau;
      irf->tail2_fraction = f;
      return;
    }
    const auto cdf = [tau](double t) { return t <= 0.0 ? 0.0 : 1.0 - std::exp(-t / tau); };
    ConvolveIrf(irf, step, 0.0, 10.0 * tau, [&](double a, double b) {
      return (1.0 - f) * (a <= 0.0 && 0.0 < b ? 1.0 : 0.0) + f * (cdf(b) - cdf(a));
    });
  }

  Shape shape_;
};

// Adds delay(m) ps to every measurement m's time offset.
template <class Delay>
void AddTimeOffsets(const EffectContext& c, SensorModel* model, Delay delay) {
  if (model->time_offset_ps.empty()) model->time_offset_ps.assign(c.measurements, 0.0);
  for (int m = 0; m < c.measurements; ++m) model->time_offset_ps[m] += delay(m);
}

// A delay of every histogram (sync delay, cable length) and a lag alternating between scan rows (a galvo
// serpentine scan whose fast axis reverses each row: odd rows late by lag / 2, even rows early by lag / 2).
class TimeOffset final : public Effect {
 public:
  std::string name() const override { return "time_offset"; }
  std::string variant() const override { return "global"; }
  std::vector<EffectParameter> parameters(const EffectContext& c) const override {
    const double w = c.bin_width_ps;
    return {{"offset_ps", "ps", -40.0 * w, 40.0 * w, Range(-30.0 * w, 30.0 * w, 1.5 * w)},
            {"row_alternation_ps",
             "ps",
             -20.0 * w,
             20.0 * w,
             {0.0, -1.5 * w, 1.5 * w, -3.0 * w, 3.0 * w, -6.0 * w, 6.0 * w}}};
  }
  void Apply(std::span<const double> p, const EffectContext& c, SensorModel* model) const override {
    AddTimeOffsets(c, model, [&](int m) { return p[0] + (c.row[m] % 2 == 1 ? 0.5 : -0.5) * p[1]; });
  }
  std::string Describe(std::span<const double> p, const EffectContext& c) const override {
    std::string s =
        fmt::format("the recording arrives {:.1f} ps ({:.2f} bins) {} than the model: a timing offset",
                    std::abs(p[0]), std::abs(p[0]) / c.bin_width_ps, p[0] >= 0 ? "later" : "earlier");
    if (std::abs(p[1]) >= 0.1 * c.bin_width_ps)
      s += fmt::format(", and odd scan rows arrive {:.1f} ps {} than even ones (a serpentine lag)",
                       std::abs(p[1]), p[1] >= 0 ? "later" : "earlier");
    return s;
  }
};

// A delay of its own for every scan row (a galvo whose fast-axis timing differs from row to row); none for
// a point list (one row).
class RowTimeOffset final : public Effect {
 public:
  std::string name() const override { return "time_offset"; }
  std::string variant() const override { return "per_row"; }
  std::vector<EffectParameter> parameters(const EffectContext& c) const override {
    const double w = c.bin_width_ps;
    const int rows = c.row.empty() ? 0 : *std::max_element(c.row.begin(), c.row.end()) + 1;
    std::vector<EffectParameter> p;
    for (int r = 0; rows > 1 && r < rows; ++r)
      p.push_back(
          {fmt::format("row{}_offset_ps", r), "ps", -40.0 * w, 40.0 * w, Range(-6.0 * w, 6.0 * w, 1.5 * w)});
    return p;
  }
  std::string Untestable(const EffectContext& c) const override {
    return parameters(c).empty() ? "the capture is a list of points, not a grid of rows" : "";
  }
  void Apply(std::span<const double> p, const EffectContext& c, SensorModel* model) const override {
    AddTimeOffsets(c, model, [&](int m) { return p[c.row[m]]; });
  }
  std::string Describe(std::span<const double> p, const EffectContext& c) const override {
    const auto [lo, hi] = std::minmax_element(p.begin(), p.end());
    return fmt::format(
        "each scan row arrives at its own delay, from {:.1f} ps to {:.1f} ps ({:.2f} bins apart): a "
        "timing offset per row",
        *lo, *hi, (*hi - *lo) / c.bin_width_ps);
  }
};

// A delay of its own for every point (galvo path lengths, a wall off its nominal plane, sync jitter
// between points): one parameter per point, so BIC charges it one ln(n) per point; capped in points.
class PointTimeOffset final : public Effect {
 public:
  static constexpr int kMaxPoints = 1024;
  std::string name() const override { return "time_offset"; }
  std::string variant() const override { return "per_point"; }
  bool tried_by_default() const override { return false; }  // one parameter per point (effect.h)
  std::vector<EffectParameter> parameters(const EffectContext& c) const override {
    const double w = c.bin_width_ps;
    std::vector<EffectParameter> p;
    for (int m = 0; c.measurements <= kMaxPoints && m < c.measurements; ++m)
      p.push_back({fmt::format("point{}_offset_ps", m),
                   "ps",
                   -40.0 * w,
                   40.0 * w,
                   {0.0, -1.5 * w, 1.5 * w, -3.0 * w, 3.0 * w}});
    return p;
  }
  std::string Untestable(const EffectContext& c) const override {
    return c.measurements > kMaxPoints
               ? fmt::format("more than {} points for one offset each (diagnose fewer: --point-step)",
                             kMaxPoints)
               : "";
  }
  void Apply(std::span<const double> p, const EffectContext& c, SensorModel* model) const override {
    AddTimeOffsets(c, model, [&](int m) { return p[m]; });
  }
  std::string Describe(std::span<const double> p, const EffectContext& c) const override {
    double mean = 0.0, square = 0.0;
    for (double x : p) mean += x / p.size();
    for (double x : p) square += (x - mean) * (x - mean) / p.size();
    const auto [lo, hi] = std::minmax_element(p.begin(), p.end());
    return fmt::format(
        "each point arrives at its own delay: {:.1f} ps rms ({:.2f} bins) about a mean of {:.1f} ps, from "
        "{:.1f} ps to {:.1f} ps: a timing offset per point",
        std::sqrt(square), std::sqrt(square) / c.bin_width_ps, mean, *lo, *hi);
  }
};

// Constant ambient light or dark counts beyond the modelled ones.
class Background final : public Effect {
 public:
  std::string name() const override { return "background"; }
  std::vector<EffectParameter> parameters(const EffectContext&) const override {
    return {{"extra_counts_per_bin", "counts/bin", 0.0, 1e12, {0.0}}};
  }
  void Apply(std::span<const double> p, const EffectContext&, SensorModel* model) const override {
    model->background_counts_per_bin += std::max(p[0], 0.0);
  }
  std::string Describe(std::span<const double> p, const EffectContext&) const override {
    return fmt::format(
        "the recording holds {:.3g} more counts per bin and point than the model, flat in "
        "time: unmodelled ambient light or dark counts",
        p[0]);
  }
};

// Afterpulses: each detection triggers another with probability p after an exponential delay tau. A
// SPAD's afterpulses come from traps released after its hold-off (tens of ns; a delay below 0.5 ns would
// be a tail of the response itself, temporal_blur tail_fraction), so tau starts at 0.5 ns (kMaxTailPs).
class Afterpulsing final : public Effect {
 public:
  std::string name() const override { return "afterpulsing"; }
  std::vector<EffectParameter> parameters(const EffectContext&) const override {
    return {{"probability", "1", 0.0, 0.5, {0.01}},
            {"tau_ns", "ns", 1e-3 * TemporalBlur::kMaxTailPs, 1000.0, {1.0, 3.0, 30.0}}};
  }
  void Apply(std::span<const double> p, const EffectContext&, SensorModel* model) const override {
    model->afterpulsing_probability = std::clamp(p[0], 0.0, 0.999);
    model->afterpulsing_tau_ns = std::max(p[1], 1e-3);
  }
  std::string Describe(std::span<const double> p, const EffectContext&) const override {
    return fmt::format(
        "a share of {:.2g} of the detections is followed by an afterpulse, delayed by "
        "{:.3g} ns on average: modelled as detector afterpulsing",
        p[0], p[1]);
  }
};

// Dead time: detections are lost after each detection (pile-up, Coates 1968, steady pulse train).
class PileUp final : public Effect {
 public:
  std::string name() const override { return "pile_up"; }
  std::vector<EffectParameter> parameters(const EffectContext&) const override {
    return {{"dead_time_ns", "ns", 0.001, 1000.0, {0.3, 1.0, 3.0, 10.0, 100.0}}};
  }
  void Apply(std::span<const double> p, const EffectContext&, SensorModel* model) const override {
    model->dead_time_ns = std::max(p[0], 1e-3);
  }
  std::string Describe(std::span<const double> p, const EffectContext&) const override {
    return fmt::format(
        "strong returns suppress the counts after them: a detector dead time of {:.3g} ns, "
        "modelled as pile-up",
        p[0]);
  }
};

// Gain changing linearly over the scan order (laser power or detector efficiency drift), modelled on the
// part of the scan order that the base model's albedo nuisance cannot explain (albedo.h): its projection
// onto the albedo polynomial is absorbed there, so the nuisance and the drift together make the drift.
class GainDrift final : public Effect {
 public:
  std::string name() const override { return "gain_drift"; }
  std::vector<EffectParameter> parameters(const EffectContext& c) const override {
    if (!Untestable(c).empty()) return {};
    return {{"relative_change", "1", -0.9, 0.9, {0.0}}};
  }
  std::string Untestable(const EffectContext& c) const override {
    if (c.scan_drift.empty()) return "the capture holds no acquisition order";
    const bool left =
        std::any_of(c.scan_drift.begin(), c.scan_drift.end(), [](double s) { return std::abs(s) > 1e-6; });
    return left ? "" : "the scan order is a smooth pattern over the wall (a raster), which albedo explains";
  }
  void Apply(std::span<const double> p, const EffectContext& c, SensorModel* model) const override {
    if (model->gain.empty()) model->gain.assign(c.measurements, 1.0);
    for (int m = 0; m < c.measurements; ++m) model->gain[m] *= 1.0 + p[0] * c.scan_drift[m];
  }
  std::string Describe(std::span<const double> p, const EffectContext&) const override {
    return fmt::format("the signal {} by {:.1f} % from the first to the last scan point: a gain drift",
                       p[0] >= 0 ? "grows" : "falls", 100.0 * std::abs(p[0]));
  }
};

}  // namespace

std::vector<std::unique_ptr<Effect>> MakeSensorEffects() {
  std::vector<std::unique_ptr<Effect>> e;
  e.push_back(std::make_unique<TemporalBlur>(TemporalBlur::Shape::kGaussian));
  e.push_back(std::make_unique<TemporalBlur>(TemporalBlur::Shape::kExponentialTail));
  e.push_back(std::make_unique<TemporalBlur>(TemporalBlur::Shape::kBox));
  e.push_back(std::make_unique<TemporalBlur>(TemporalBlur::Shape::kTailFraction));
  e.push_back(std::make_unique<TimeOffset>());
  e.push_back(std::make_unique<RowTimeOffset>());
  e.push_back(std::make_unique<PointTimeOffset>());
  e.push_back(std::make_unique<Background>());
  e.push_back(std::make_unique<Afterpulsing>());
  e.push_back(std::make_unique<PileUp>());
  e.push_back(std::make_unique<GainDrift>());
  return e;
}

}  // namespace umbra::recon::diagnose
