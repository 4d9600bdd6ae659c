#include "calibration/calibrate.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <tuple>

#include "calibration/afterpulse_tail_fit.h"
#include "calibration/galvo_fit.h"
#include "calibration/galvo_recording.h"
#include "calibration/inter_arrival_fit.h"
#include "calibration/irf_fit.h"
#include "calibration/recordings.h"
#include "core/capture_io.h"
#include "core/json_io.h"
#include "core/median.h"
#include "core/units.h"
#include "core/wall_legs.h"

namespace umbra::calibration {

const char* CalibrationKindName(CalibrationKind kind) {
  switch (kind) {
    case CalibrationKind::kIrf:
      return "irf";
    case CalibrationKind::kDeadTime:
      return "deadtime";
    case CalibrationKind::kAfterpulsing:
      return "afterpulsing";
    case CalibrationKind::kDark:
      return "dark";
    case CalibrationKind::kTiming:
      return "timing";
    case CalibrationKind::kGain:
      return "gain";
    case CalibrationKind::kGalvo:
      return "galvo";
  }
  return "unknown";
}

Result<CalibrationKind> ParseCalibrationKind(const std::string& name) {
  for (CalibrationKind k :
       {CalibrationKind::kIrf, CalibrationKind::kDeadTime, CalibrationKind::kAfterpulsing,
        CalibrationKind::kDark, CalibrationKind::kTiming, CalibrationKind::kGain, CalibrationKind::kGalvo})
    if (name == CalibrationKindName(k)) return k;
  return InvalidArgumentError("--kind: unknown calibration kind '" + name +
                              "' (irf, deadtime, afterpulsing, dark, timing, gain, galvo)");
}

Status CalibrateOptions::Validate() const {
  if (input.empty()) return InvalidArgumentError("--in: a recording is needed");
  if (channel < -1) return InvalidArgumentError("--channel must be >= 0");
  if (!(max_reduced_chi2 > 0)) return InvalidArgumentError("--max-reduced-chi2 must be positive");
  if (!(galvo_mirror_separation_m >= 0 && galvo_mirror_separation_m < 0.5))
    return InvalidArgumentError("--mirror-separation-mm must be in [0, 500)");
  return Status::Ok();
}

namespace {

// Issue 11's accuracy targets are 3-sigma bounds: an estimate whose relative sigma is above a third of its
// target (`what` is within `target` of the truth, both fractions) gets a warning saying how much longer to
// record (the sigma falls as one over the square root of the counts).
void WarnIfShort(const std::string& input, const std::string& what, double sigma, double target,
                 CalibrationPart* part) {
  if (!(sigma > target / 3)) return;
  part->warnings.push_back(fmt::format(
      "{}: {} is determined to +-{:.2g} %; reaching {:.3g} % (3 sigma) needs a recording about {:.3g} times "
      "longer",
      input, what, 100 * sigma, 100 * target, std::pow(sigma / (target / 3), 2)));
}

nlohmann::json IrfJson(const Irf& irf) {
  SensorModel m;
  m.irf = irf;
  return SensorModelToJson(m)["irf"];
}

// The inter-arrival histogram of a T2 recording, its bins chosen from the data: 200,000 bins over ten mean
// gaps (the exponential's tail past them is e^-10 of the gaps), no finer than the timetag resolution.
Result<InterArrivalHistogram> InterArrivalOf(const DetectionTimes& d, const std::string& path) {
  if (d.times_ps.size() < 2)
    return InvalidArgumentError(
        fmt::format("{}: too few counts: {} photons on channel {}; record longer under steady light", path,
                    d.times_ps.size(), d.channel));
  const double mean_gap = (d.times_ps.back() - d.times_ps.front()) / (d.times_ps.size() - 1);
  constexpr int kBins = 200'000;
  double width = 10.0 * mean_gap / kBins;
  if (d.resolution_ps > 0) width = std::max(1.0, std::round(width / d.resolution_ps)) * d.resolution_ps;
  return InterArrivalHistogram::FromTimes(d.times_ps, width, kBins);
}

// The inter-arrival fit's picture: native bins merged into about 400 points up to where 99.9 % of the gaps
// lie.
FitPlot InterArrivalPlot(const InterArrivalHistogram& h, const InterArrivalFitSummary& fit,
                         const std::string& title) {
  const int n = static_cast<int>(h.counts.size());
  int first = 0;
  while (first < n && h.counts[first] <= 0) ++first;
  double seen = 0;
  int last = first;
  const double total = h.total();
  while (last < n && seen < 0.999 * total) seen += h.counts[last++];
  const int group = std::max(1, (last - first) / 400);
  FitPlot p;
  p.title = title;
  p.x_label = "time between detections (ns)";
  p.y_label = fmt::format("gaps per {:.3g} ns", group * h.bin_width_ps * 1e-3);
  for (int k = first; k + group <= last; k += group) {
    double c = 0, m = 0;
    for (int j = k; j < k + group; ++j) c += h.counts[j], m += fit.model_counts[j];
    p.x.push_back((k + 0.5 * group) * h.bin_width_ps * 1e-3);
    p.data.push_back(c);
    p.model.push_back(m);
  }
  return p;
}

// Afterpulsing from the tail after the strong peak of a T3 recording; the dead time comes from cal.json.
Result<CalibrationPart> CalibrateAfterpulsingFromTail(const CalibrateOptions& o, const SensorModel& current) {
  UMBRA_ASSIGN_OR_RETURN(const PeriodHistogram h, ReadT3PeriodHistogram(o.input, o.channel));
  AfterpulseTailFitOptions fit_options;
  fit_options.dead_time_ns = current.dead_time_ns;
  fit_options.period_ps = h.period_ps;
  fit_options.pulses = h.pulses;
  fit_options.max_reduced_chi2 = o.max_reduced_chi2;
  UMBRA_ASSIGN_OR_RETURN(const AfterpulseTailFitSummary fit,
                         FitAfterpulseTail(h.counts, h.bin_width_ps, fit_options, o.input));
  CalibrationPart part;
  part.sensor_model["afterpulsing_probability"] = fit.probability;
  part.sensor_model["afterpulsing_tau_ns"] = fit.tau_ns;
  part.uncertainty["afterpulsing_probability"] = fit.probability_sigma;
  part.uncertainty["afterpulsing_tau_ns"] = fit.tau_sigma_ns;
  part.report = fmt::format("channel {}, T3 tail after the peak: {}", h.channel, fit.BriefReport());
  WarnIfShort(o.input, "the afterpulsing probability", fit.probability_sigma / fit.probability, 0.10, &part);
  std::vector<double> t(h.counts.size());
  for (size_t k = 0; k < t.size(); ++k) t[k] = (k + 0.5) * h.bin_width_ps;
  part.plot = FitPlot{fmt::format("afterpulsing from the T3 tail, channel {}", h.channel),
                      "time (ps)",
                      "counts per bin",
                      t,
                      h.counts,
                      fit.model_counts};
  return part;
}

Result<CalibrationPart> CalibrateFromGaps(const CalibrateOptions& o) {
  ProgressCounter steps(o.progress, "read, histogram, fit", 3);
  UMBRA_ASSIGN_OR_RETURN(const DetectionTimes d, ReadT2DetectionTimes(o.input, o.channel));
  steps.Add();
  UMBRA_ASSIGN_OR_RETURN(const InterArrivalHistogram h, InterArrivalOf(d, o.input));
  steps.Add();
  InterArrivalFitOptions fit_options;
  fit_options.max_reduced_chi2 = o.max_reduced_chi2;
  UMBRA_ASSIGN_OR_RETURN(const InterArrivalFitSummary fit, FitInterArrival(h, fit_options, o.input));
  steps.Add();
  CalibrationPart part;
  switch (o.kind) {
    case CalibrationKind::kDeadTime:
      part.sensor_model["dead_time_ns"] = fit.dead_time_ns;
      part.uncertainty["dead_time_ns"] = fit.dead_time_sigma_ns;
      WarnIfShort(o.input, "the dead time", fit.dead_time_sigma_ns / fit.dead_time_ns, 0.05, &part);
      break;
    case CalibrationKind::kAfterpulsing:
      part.sensor_model["afterpulsing_probability"] = fit.afterpulsing_probability;
      part.sensor_model["afterpulsing_tau_ns"] = fit.afterpulsing_tau_ns;
      part.uncertainty["afterpulsing_probability"] = fit.afterpulsing_sigma;
      part.uncertainty["afterpulsing_tau_ns"] = fit.afterpulsing_tau_sigma_ns;
      WarnIfShort(o.input, "the afterpulsing probability",
                  fit.afterpulsing_sigma / fit.afterpulsing_probability, 0.10, &part);
      break;
    default:  // kDark
      part.sensor_model["dark_count_rate_hz"] = fit.rate_hz;
      part.uncertainty["dark_count_rate_hz"] = fit.rate_sigma_hz;
      WarnIfShort(o.input, "the dark count rate", fit.rate_sigma_hz / fit.rate_hz, 0.05, &part);
      break;
  }
  part.report = fmt::format("channel {}: {}", d.channel, fit.BriefReport());
  part.plot = InterArrivalPlot(
      h, fit, fmt::format("{}: inter-arrival fit, channel {}", CalibrationKindName(o.kind), d.channel));
  return part;
}

Result<CalibrationPart> CalibrateIrf(const CalibrateOptions& o) {
  ProgressCounter steps(o.progress, "read, fit", 2);
  UMBRA_ASSIGN_OR_RETURN(const MeasuredHistogram h, ReadIrfHistogram(o.input));
  steps.Add();
  IrfFitOptions fit_options;
  fit_options.model = o.irf_model;
  auto fit = FitIrf(h.times_ps, h.counts, fit_options);
  steps.Add();
  if (!fit.ok()) return Status(fit.status().code(), o.input + ": " + fit.status().message());
  CalibrationPart part;
  part.sensor_model["irf"] = IrfJson(fit->irf);
  part.uncertainty["irf"] = {{"sigma_ps", fit->uncertainty.sigma_ps},
                             {"tau_ps", fit->uncertainty.tau_ps},
                             {"offset_ps", fit->uncertainty.offset_ps},
                             {"fwhm_ps", fit->fwhm_sigma_ps}};
  if (fit->irf.model == IrfModel::kEmg2) {
    part.uncertainty["irf"]["tau2_ps"] = fit->uncertainty.tau2_ps;
    part.uncertainty["irf"]["tail2_fraction"] = fit->uncertainty.tail2_fraction;
  }
  part.report = h.what + ": " + fit->BriefReport();
  // A model that does not describe the response (its sigma scaled by the reduced chi^2) is not helped by a
  // longer recording.
  if (fit->reduced_chi2 <= 3)
    WarnIfShort(o.input, "the FWHM", fit->fwhm_sigma_ps / fit->fwhm_ps, 0.03, &part);
  part.plot = FitPlot{fmt::format("irf ({}): {}", IrfModelName(fit->irf.model), h.what),
                      "time (ps)",
                      "counts per bin",
                      h.times_ps,
                      h.counts,
                      fit->model_counts};
  return part;
}

// The capture the timing and gain kinds need; a file that is not one says so.
Result<Capture> ReadCaptureFor(const CalibrateOptions& o) {
  auto c = ReadCapture(o.input);
  if (!c.ok())
    return Status(
        c.status().code(),
        fmt::format("{}; --kind {} needs a capture (histograms per scan point: .h5, a capture .mat or a "
                    "galvo folder)",
                    c.status().message(), CalibrationKindName(o.kind)));
  return c;
}

// The time of the wall return of measurement m in the capture's time axis (0 where the axis starts at the
// wall).
double WallReturnPs(const Capture& c, int m) {
  return SecondsToPicoseconds(MetresToSeconds(WallLegsInTime(c.geometry, c.time, m)));
}

std::vector<double> HistogramOf(const Capture& c, int m) {
  const int n = c.time.bins;
  std::vector<double> h(n);
  for (int b = 0; b < n; ++b)
    h[b] = c.histograms.empty() ? c.raw_counts[static_cast<size_t>(m) * n + b] : c.histogram(m)[b];
  return h;
}

// The bin of a histogram's maximum and its full width at half maximum above the median, in bins.
std::pair<int, int> PeakAndWidth(const std::vector<double>& h) {
  const int peak = static_cast<int>(std::max_element(h.begin(), h.end()) - h.begin());
  const double half = 0.5 * (h[peak] + Median(h));
  int lo = peak, hi = peak;
  while (lo > 0 && h[lo] > half) --lo;
  while (hi + 1 < static_cast<int>(h.size()) && h[hi] > half) ++hi;
  return {peak, std::max(hi - lo, 1)};
}

Result<CalibrationPart> CalibrateTiming(const CalibrateOptions& o, const SensorModel& current,
                                        bool irf_calibrated) {
  UMBRA_ASSIGN_OR_RETURN(Capture c, ReadCaptureFor(o));
  if (!o.wall_geometry.is_null()) {
    UMBRA_ASSIGN_OR_RETURN(
        c.geometry, GeometryWithCalibration(c.geometry, o.wall_geometry, "the calibration's galvo geometry"));
  }
  const int nm = c.num_measurements(), n = c.time.bins;
  const double bin_ps = SecondsToPicoseconds(c.time.bin_width_s);
  const double start_ps = SecondsToPicoseconds(c.time.start_s);
  // Each point is fitted on its own window around its return: from 4 of the points' median FWHM before its
  // peak to 5 after (later returns of the hidden scene, which follow within a nanosecond, stay outside).
  std::vector<std::vector<double>> points(nm);
  std::vector<int> reference(nm), widths(nm);
  for (int m = 0; m < nm; ++m) {
    points[m] = HistogramOf(c, m);
    std::tie(reference[m], widths[m]) = PeakAndWidth(points[m]);
  }
  const int width = Median(widths), before = 4 * width, after = 5 * width;
  const int len = before + after + 1;
  auto window_of = [&](int m, std::vector<double>* t, std::vector<double>* counts) {
    t->clear(), counts->clear();
    for (int b = std::max(0, reference[m] - before); b <= std::min(n - 1, reference[m] + after); ++b) {
      t->push_back(start_ps + (b + 0.5) * bin_ps);
      counts->push_back(points[m][b]);
    }
  };
  std::vector<double> centres(nm), sigmas(nm), aligned(len), aligned_model(len), t, counts;
  // Each point's response centre with the shape fixed; the points' data and models summed aligned on their
  // reference bins (for the shape and the picture).
  auto fit_points = [&](const Irf& shape) -> Status {
    IrfFitOptions point_options;
    point_options.fix_shape = true;
    point_options.shape = shape;
    point_options.min_counts = 20;
    std::fill(aligned_model.begin(), aligned_model.end(), 0.0);
    for (int m = 0; m < nm; ++m) {
      window_of(m, &t, &counts);
      auto fit = FitIrf(t, counts, point_options);
      if (!fit.ok())
        return Status(fit.status().code(),
                      fmt::format("{}: point {}: {}", o.input, m, fit.status().message()));
      centres[m] = fit->irf.offset_ps;
      sigmas[m] = fit->uncertainty.offset_ps;
      const int first = std::max(0, reference[m] - before) - (reference[m] - before);
      for (size_t k = 0; k < fit->model_counts.size(); ++k) aligned_model[first + k] += fit->model_counts[k];
    }
    return Status::Ok();
  };
  auto align = [&] {
    std::fill(aligned.begin(), aligned.end(), 0.0);
    for (int m = 0; m < nm; ++m)
      for (int k = 0; k < len; ++k) {
        const int b = reference[m] - before + k;
        if (b >= 0 && b < n) aligned[k] += points[m][b];
      }
  };
  std::vector<double> aligned_t(len);
  for (int k = 0; k < len; ++k) aligned_t[k] = (k - before) * bin_ps;  // relative to the reference bin
  Irf shape = current.irf;
  std::string shape_from = "the IRF of the calibration file";
  if (!irf_calibrated || shape.model == IrfModel::kTable) {
    // The shape from the sum of the points aligned on their peaks, then (once) on their fitted centres.
    for (int pass = 0; pass < 2; ++pass) {
      align();
      auto fit = FitIrf(aligned_t, aligned);
      if (!fit.ok())
        return Status(fit.status().code(), o.input + ": aligned direct returns: " + fit.status().message());
      shape = fit->irf;
      if (pass == 1) break;
      UMBRA_RETURN_IF_ERROR(fit_points(shape));
      for (int m = 0; m < nm; ++m)
        reference[m] = static_cast<int>(std::lround((centres[m] - start_ps) / bin_ps - 0.5));
    }
    shape_from = "an EMG fitted to the direct returns aligned on their centres";
  }
  UMBRA_RETURN_IF_ERROR(fit_points(shape));
  align();
  // A shape fitted here was fitted in times relative to the points' bins: its centre sits at each point's own
  // time zero (offset 0), and time_offset_ps carries the rest.
  if (shape_from != "the IRF of the calibration file") shape.offset_ps = 0.0;
  std::vector<double> offsets(nm), zeros(nm);
  for (int m = 0; m < nm; ++m) {
    zeros[m] = centres[m] - WallReturnPs(c, m);
    offsets[m] = zeros[m] - shape.offset_ps;
  }
  // Drift over the scan: the least-squares slope of the time zero against the point index.
  double mi = 0.5 * (nm - 1), num = 0, den = 0, mean_zero = 0;
  for (int m = 0; m < nm; ++m) mean_zero += zeros[m] / nm;
  for (int m = 0; m < nm; ++m) num += (m - mi) * (zeros[m] - mean_zero), den += (m - mi) * (m - mi);
  const double drift = den > 0 ? num / den : 0.0;
  double rms = 0;
  for (double z : zeros) rms += (z - mean_zero) * (z - mean_zero) / nm;
  CalibrationPart part;
  if (irf_calibrated) {
    part.sensor_model["time_offset_ps"] = offsets;
  } else {
    part.sensor_model["irf"] = IrfJson(shape);
    part.sensor_model["time_offset_ps"] = offsets;
  }
  part.uncertainty["time_offset_ps"] = sigmas;
  part.extra["time_zero_ps"] = zeros;
  const double median_sigma = Median(sigmas);
  part.report = fmt::format(
      "{} points, shape from {}: time zero mean {:.2f} ps, spread (rms) {:.2f} ps, drift {:.4f} ps per "
      "point, median uncertainty {:.2f} ps",
      nm, shape_from, mean_zero, std::sqrt(rms), drift, median_sigma);
  WarnIfShort(o.input, "the median point's time zero (in bins)", median_sigma / bin_ps, 0.25, &part);
  part.plot = FitPlot{"timing: the points' direct returns and fits, summed aligned",
                      "time from the return's bin (ps)",
                      "counts per bin",
                      aligned_t,
                      aligned,
                      aligned_model};
  return part;
}

Result<CalibrationPart> CalibrateGain(const CalibrateOptions& o) {
  UMBRA_ASSIGN_OR_RETURN(const Capture c, ReadCaptureFor(o));
  const int nm = c.num_measurements();
  std::vector<double> totals(nm, 0.0);
  double mean = 0;
  for (int m = 0; m < nm; ++m) {
    for (double v : HistogramOf(c, m)) totals[m] += v;
    mean += totals[m] / nm;
  }
  if (!(mean >= 100))
    return InvalidArgumentError(fmt::format(
        "{}: too few counts: {:.1f} per point on average; a flat-field gain needs >= 100 per point (expose "
        "longer)",
        o.input, mean));
  std::vector<double> gain(nm), sigma(nm);
  for (int m = 0; m < nm; ++m) {
    gain[m] = totals[m] / mean;
    sigma[m] = std::sqrt(std::max(totals[m], 1.0)) / mean;  // Poisson
  }
  CalibrationPart part;
  part.sensor_model["gain"] = gain;
  part.uncertainty["gain"] = sigma;
  const auto [lo, hi] = std::minmax_element(gain.begin(), gain.end());
  part.report =
      fmt::format("{} points, {:.0f} counts per point on average: gain {:.3f} .. {:.3f}", nm, mean, *lo, *hi);
  return part;
}

nlohmann::json PointJson(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

// A JSON number, or null where the fit could not determine it.
nlohmann::json NumberOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

nlohmann::json GalvoModelJson(const GalvoModel& m) {
  return {{"mirror_position",
           {m.mirror_position.x(), m.mirror_position.y(), NumberOrNull(m.mirror_position.z())}},
          {"gain_x_deg_per_v", NumberOrNull(m.gain_x_deg_per_v)},
          {"gain_y_deg_per_v", NumberOrNull(m.gain_y_deg_per_v)},
          {"offset_x_deg", NumberOrNull(m.offset_x_deg)},
          {"offset_y_deg", NumberOrNull(m.offset_y_deg)},
          {"skew_deg_per_v", NumberOrNull(m.skew_deg_per_v)},
          {"time_zero_ps", NumberOrNull(m.time_zero_ps)},
          {"mirror_separation_m", NumberOrNull(m.mirror_separation_m)},
          {"tilt_deg", NumberOrNull(m.tilt_deg)},
          {"orientation",
           {{m.orientation(0, 0), m.orientation(0, 1), m.orientation(0, 2)},
            {m.orientation(1, 0), m.orientation(1, 1), m.orientation(1, 2)},
            {m.orientation(2, 0), m.orientation(2, 1), m.orientation(2, 2)}}}};
}

// Fits one path's command -> wall mapping; `points` (measurement order) receives the fitted wall points.
Result<GalvoFitSummary> FitGalvoPath(const GalvoCalibrationScans& g, const GalvoPathScan& scan,
                                     const CalibrateOptions& options, std::vector<Eigen::Vector3d>* points,
                                     std::string* report) {
  GalvoFitOptions o;
  o.initial.mirror_position = g.galvo_position;
  // The data sheet's scale (../shared/data/README.md): optical angle = 2 V / scale, scale -0.5 V/deg on X,
  // +0.5 V/deg on Y. The time axis carries the lab's absolute time zero (record.txt distances), held.
  o.initial.gain_x_deg_per_v = -4.0, o.initial.gain_y_deg_per_v = 4.0;
  o.initial.orientation = g.orientation;
  // That time zero is a whole number of bins (delta_p): its rounding, uniform over a bin, is its error.
  o.time_zero_sigma_ps = g.bin_width_ps / std::sqrt(12.0);
  // The times cannot separate the mirror separation from the distance, nor the tilt from the X offset
  // (docs/calibration.md): both held at the given values unless asked.
  o.initial.mirror_separation_m = options.galvo_mirror_separation_m;
  o.fit_separation = false;
  o.fit_tilt = options.galvo_fit_tilt;
  // Fitted on the timed steps; the mapping then gives every step's wall point.
  std::vector<Eigen::Vector2d> volts;
  std::vector<double> times;
  for (size_t k = 0; k < scan.volts.size(); ++k)
    if (!std::isnan(scan.times_ps[k])) volts.push_back(scan.volts[k]), times.push_back(scan.times_ps[k]);
  UMBRA_ASSIGN_OR_RETURN(GalvoFitSummary fit, FitGalvo(volts, times, o));
  fit.wall_points.resize(scan.volts.size());
  points->assign(scan.volts.size(), Eigen::Vector3d::Zero());
  for (size_t k = 0; k < scan.volts.size(); ++k) {
    fit.wall_points[k] = fit.model.WallPoint(scan.volts[k].x(), scan.volts[k].y());
    (*points)[scan.measurement[k]] = fit.wall_points[k];
  }
  *report = fmt::format("{} ({} of {} steps timed): {}", scan.what, times.size(), scan.volts.size(),
                        fit.BriefReport());
  if (!scan.lab_points.empty()) {
    double sum = 0, sum_z = 0, lab_residual = 0;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (size_t k = 0; k < scan.volts.size(); ++k) {
      const Eigen::Vector3d d = fit.wall_points[k] - scan.lab_points[k];
      sum += d.squaredNorm(), sum_z += d.z() * d.z(), mean += d / scan.volts.size();
      // How well the lab's points explain the same times (round trip from the same galvo position).
      if (std::isnan(scan.times_ps[k])) continue;
      const double r =
          scan.times_ps[k] -
          SecondsToPicoseconds(MetresToSeconds(2.0 * (scan.lab_points[k] - g.galvo_position).norm()));
      lab_residual += r * r / times.size();
    }
    const double n = scan.volts.size();
    *report += fmt::format(
        "; against the lab's points: rms {:.1f} mm (of which {:.1f} mm along the wall normal), mean offset "
        "({:.1f}, {:.1f}, {:.1f}) mm; the lab's points explain the times to {:.2f} ps rms",
        std::sqrt(sum / n) * 1e3, std::sqrt(sum_z / n) * 1e3, mean.x() * 1e3, mean.y() * 1e3, mean.z() * 1e3,
        std::sqrt(lab_residual));
  }
  return fit;
}

Result<CalibrationPart> CalibrateGalvo(const CalibrateOptions& o) {
  UMBRA_ASSIGN_OR_RETURN(const GalvoCalibrationScans g, ReadGalvoCalibrationScans(o.input));
  std::vector<Eigen::Vector3d> laser, sensor;
  std::string laser_report, detect_report;
  UMBRA_ASSIGN_OR_RETURN(const GalvoFitSummary lf, FitGalvoPath(g, g.laser, o, &laser, &laser_report));
  UMBRA_ASSIGN_OR_RETURN(const GalvoFitSummary df, FitGalvoPath(g, g.detect, o, &sensor, &detect_report));
  CalibrationPart part;
  nlohmann::json lp = nlohmann::json::array(), sp = nlohmann::json::array();
  for (const auto& p : laser) lp.push_back(PointJson(p));
  for (const auto& p : sensor) sp.push_back(PointJson(p));
  part.extra["geometry"] = {{"laser_points", lp},
                            {"sensor_points", sp},
                            {"laser_origin", PointJson(g.galvo_position)},
                            {"sensor_origin", PointJson(g.galvo_position)}};
  part.extra["galvo"] = {{"laser",
                          {{"model", GalvoModelJson(lf.model)},
                           {"uncertainty", GalvoModelJson(lf.uncertainty)},
                           {"rms_residual_ps", lf.rms_residual_ps}}},
                         {"detect",
                          {{"model", GalvoModelJson(df.model)},
                           {"uncertainty", GalvoModelJson(df.uncertainty)},
                           {"rms_residual_ps", df.rms_residual_ps}}}};
  part.report = laser_report + " | " + detect_report;
  return part;
}

}  // namespace

Result<CalibrationPart> Calibrate(const CalibrateOptions& options, const SensorModel& current,
                                  bool irf_calibrated) {
  UMBRA_RETURN_IF_ERROR(options.Validate());
  std::error_code ec;
  if (!std::filesystem::exists(options.input, ec))
    return NotFoundError(options.input + ": no such file or folder");
  switch (options.kind) {
    case CalibrationKind::kIrf:
      return CalibrateIrf(options);
    case CalibrationKind::kAfterpulsing:
      if (IsT3Recording(options.input)) return CalibrateAfterpulsingFromTail(options, current);
      return CalibrateFromGaps(options);
    case CalibrationKind::kDeadTime:
    case CalibrationKind::kDark:
      return CalibrateFromGaps(options);
    case CalibrationKind::kTiming:
      return CalibrateTiming(options, current, irf_calibrated);
    case CalibrationKind::kGain:
      return CalibrateGain(options);
    case CalibrationKind::kGalvo:
      return CalibrateGalvo(options);
  }
  return InvalidArgumentError("unknown calibration kind");
}

Result<CalibrationState> ReadCalibrationState(const std::string& path) {
  CalibrationState s;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return s;
  UMBRA_ASSIGN_OR_RETURN(const nlohmann::json j, ReadJsonFile(path));
  if (!j.is_object()) return FormatError(path + ": a calibration file must be a JSON object");
  if (j.contains("sensor_model")) {
    UMBRA_ASSIGN_OR_RETURN(s.model, SensorModelFromJson(j.at("sensor_model"), path));
  }
  if (j.contains("calibrations") && j.at("calibrations").is_object()) s.calibrations = j.at("calibrations");
  if (j.contains("geometry")) s.geometry = j.at("geometry");
  return s;
}

Result<std::vector<Eigen::Vector3d>> WallPointsFromJson(const nlohmann::json& j, const std::string& what,
                                                        size_t count) {
  if (!j.is_array() || j.size() != count)
    return InvalidArgumentError(
        fmt::format("{} has {} points for a capture of {}", what, j.is_array() ? j.size() : 0, count));
  std::vector<Eigen::Vector3d> points;
  for (const auto& p : j) {
    if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() || !p[2].is_number())
      return InvalidArgumentError(what + ": every point must be [x, y, z] in metres");
    points.emplace_back(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
  }
  return points;
}

Result<ScanGeometry> GeometryWithCalibration(const ScanGeometry& geometry, const nlohmann::json& g,
                                             const std::string& file) {
  ScanGeometry out = geometry;
  UMBRA_ASSIGN_OR_RETURN(out.laser_points,
                         WallPointsFromJson(g.value("laser_points", nlohmann::json()),
                                            file + ": geometry.laser_points", geometry.laser_points.size()));
  if (!geometry.sensor_points.empty() && g.contains("sensor_points")) {
    UMBRA_ASSIGN_OR_RETURN(out.sensor_points,
                           WallPointsFromJson(g["sensor_points"], file + ": geometry.sensor_points",
                                              geometry.sensor_points.size()));
  }
  for (const char* key : {"laser_origin", "sensor_origin"})
    if (g.contains(key)) {
      UMBRA_ASSIGN_OR_RETURN(const auto origin, WallPointsFromJson(nlohmann::json::array({g[key]}),
                                                                   file + ": geometry." + key, 1));
      (std::string(key) == "laser_origin" ? out.laser_origin : out.sensor_origin) = origin[0];
    }
  return out;
}

Status MergeCalibration(const std::string& path, CalibrationKind kind, const std::string& input,
                        const CalibrationPart& part) {
  nlohmann::json j = nlohmann::json::object();
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) {
    UMBRA_ASSIGN_OR_RETURN(j, ReadJsonFile(path));
    if (!j.is_object()) return FormatError(path + ": a calibration file must be a JSON object");
  }
  for (const char* key : {"sensor_model", "uncertainty", "calibrations"})
    if (!j.contains(key) || !j[key].is_object()) j[key] = nlohmann::json::object();
  j["sensor_model"].update(part.sensor_model);
  j["uncertainty"].update(part.uncertainty);
  for (const auto& [key, value] : part.extra.items()) j[key] = value;
  j["calibrations"][CalibrationKindName(kind)] = {{"input", input}, {"report", part.report}};
  // Complete the model with the defaults of keys no calibration set, and check it.
  UMBRA_ASSIGN_OR_RETURN(const SensorModel model, SensorModelFromJson(j["sensor_model"], path));
  UMBRA_RETURN_IF_ERROR(model.Validate());
  nlohmann::json full = SensorModelToJson(model);
  full.update(j["sensor_model"]);
  j["sensor_model"] = full;
  return WriteJsonFile(path, j);
}

}  // namespace umbra::calibration
