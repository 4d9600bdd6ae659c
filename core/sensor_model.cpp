#include "core/sensor_model.h"
#include "core/file_paths.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "core/irf_cdf.h"
#include "core/json_fields.h"
#include "core/units.h"

namespace umbra {

const char* IrfModelName(IrfModel model) {
  switch (model) {
    case IrfModel::kGaussian:
      return "gaussian";
    case IrfModel::kEmg:
      return "emg";
    case IrfModel::kTable:
      return "table";
    case IrfModel::kEmg2:
      return "emg2";
  }
  return "unknown";
}

namespace {

// Cumulative distribution of the IRF at t (ps), for analytic models.
double AnalyticCdf(const Irf& irf, double t_ps) {
  const double s = std::max(irf.sigma_ps, 1e-9);
  if (irf.model == IrfModel::kEmg2)
    return IrfCdf2(t_ps, s, irf.tau_ps, irf.tau2_ps, irf.tail2_fraction, irf.offset_ps);
  const bool emg = irf.model == IrfModel::kEmg && irf.tau_ps > 0.0;
  return IrfCdf(t_ps, s, irf.tau_ps, irf.offset_ps, emg);
}

}  // namespace

std::vector<double> Irf::Discretise(double bin_width_ps, double* first_bin_start_ps) const {
  std::vector<double> kernel;
  if (model == IrfModel::kTable) {
    // Integrate the piecewise-constant table (each sample covers one step) over the output bins.
    const double t0 = table_start_ps, t1 = table_start_ps + table.size() * table_step_ps;
    const double start = std::floor(t0 / bin_width_ps) * bin_width_ps;
    const int n = static_cast<int>(std::ceil((t1 - start) / bin_width_ps));
    kernel.assign(std::max(n, 1), 0.0);
    for (size_t i = 0; i < table.size(); ++i) {
      const double a = t0 + i * table_step_ps, b = a + table_step_ps;
      const double w = std::max(table[i], 0.0);
      for (int k = static_cast<int>(std::floor((a - start) / bin_width_ps));
           k <= static_cast<int>(std::floor((b - start) / bin_width_ps)) && k < n; ++k) {
        const double lo = std::max(a, start + k * bin_width_ps),
                     hi = std::min(b, start + (k + 1) * bin_width_ps);
        if (hi > lo && k >= 0) kernel[k] += w * (hi - lo) / table_step_ps;
      }
    }
    *first_bin_start_ps = start;
  } else {
    const double s = std::max(sigma_ps, 0.0);
    const double tail = model == IrfModel::kEmg    ? 10.0 * tau_ps
                        : model == IrfModel::kEmg2 ? 10.0 * std::max(tau_ps, tau2_ps)
                                                   : 0.0;
    const double lo = offset_ps - 6.0 * s - 0.5 * bin_width_ps,
                 hi = offset_ps + 6.0 * s + tail + 0.5 * bin_width_ps;
    // Bins are centred so that a zero-width response falls into one bin centred on the offset.
    const double start = std::floor(lo / bin_width_ps + 0.5) * bin_width_ps - 0.5 * bin_width_ps;
    const int n = std::max(1, static_cast<int>(std::ceil((hi - start) / bin_width_ps)));
    kernel.resize(n);
    if (s <= 0.0 && tail <= 0.0) {
      std::fill(kernel.begin(), kernel.end(), 0.0);
      kernel[std::clamp(static_cast<int>(std::floor((offset_ps - start) / bin_width_ps)), 0, n - 1)] = 1.0;
    } else {
      for (int k = 0; k < n; ++k)
        kernel[k] =
            AnalyticCdf(*this, start + (k + 1) * bin_width_ps) - AnalyticCdf(*this, start + k * bin_width_ps);
    }
    *first_bin_start_ps = start;
  }
  double sum = 0.0;
  for (double v : kernel) sum += v;
  if (sum > 0.0)
    for (double& v : kernel) v /= sum;
  return kernel;
}

double Irf::fwhm_ps() const {
  if (model == IrfModel::kGaussian) return 2.0 * std::sqrt(2.0 * std::log(2.0)) * sigma_ps;
  // Numerically: sample finely and measure the width at half the maximum. A table is sampled at its own
  // bin centres (the FWHM read off a histogram, linear between them: it moves smoothly with the counts,
  // where finer samples of the piecewise-constant table would jump by a bin as the crossing bin changes).
  double start = 0.0;
  const double step = model == IrfModel::kTable
                          ? table_step_ps
                          : std::max(std::min(sigma_ps, std::max(tau_ps, 1e-3)) / 50.0, 1e-3);
  std::vector<double> k;
  if (model == IrfModel::kTable)
    for (double v : table) k.push_back(std::max(v, 0.0));
  else
    k = Discretise(step, &start);
  if (k.empty()) return 0.0;
  const auto peak = std::max_element(k.begin(), k.end());
  const double half = *peak / 2.0;
  // The half-maximum crossings interpolated linearly between the samples (a count of the samples above
  // half would move in whole steps, 0.5 % of the width, as the shape changes smoothly).
  const long n = static_cast<long>(k.size());
  long first =
      std::distance(k.begin(), std::find_if(k.begin(), k.end(), [&](double v) { return v >= half; }));
  long last =
      n - 1 -
      std::distance(k.rbegin(), std::find_if(k.rbegin(), k.rend(), [&](double v) { return v >= half; }));
  const double rise = first > 0 ? first - (k[first] - half) / (k[first] - k[first - 1]) : first - 0.5;
  const double fall = last + 1 < n ? last + (k[last] - half) / (k[last] - k[last + 1]) : last + 0.5;
  return (fall - rise) * step;
}

Status Irf::Validate() const {
  if (!(sigma_ps >= 0.0) || !(tau_ps >= 0.0))
    return InvalidArgumentError("sensor model: irf sigma_ps and tau_ps must be non-negative");
  if (!(tail2_fraction >= 0.0 && tail2_fraction <= 1.0))
    return InvalidArgumentError("sensor model: irf tail2_fraction must lie in [0, 1]");
  if (model == IrfModel::kTable && (table.empty() || !(table_step_ps > 0.0)))
    return InvalidArgumentError("sensor model: irf table needs samples and a positive step");
  return Status::Ok();
}

SensorModel SensorModel::Ideal() {
  SensorModel m;
  m.irf.sigma_ps = 0.0;
  m.dark_count_rate_hz = 0.0;
  m.background_counts_per_bin = 0.0;
  m.afterpulsing_probability = 0.0;
  m.dead_time_ns = 0.0;
  return m;
}

double SensorModel::DarkCountsPerBin(double bin_width_s) const {
  // Dark counts arrive uniformly in time; a bin is open once per laser pulse.
  return dark_count_rate_hz * bin_width_s * laser_repetition_rate_hz * exposure_s;
}

Status SensorModel::Validate() const {
  UMBRA_RETURN_IF_ERROR(irf.Validate());
  // Far beyond any real detector, and small enough that expected counts, bins of dead time and the laser
  // period in bins stay finite and in range (a Poisson draw of mean 1e300 never returns).
  static const std::map<std::string, double> kMaxMagnitude = {{"irf.sigma_ps", 1e6},
                                                              {"irf.tau_ps", 1e6},
                                                              {"irf.offset_ps", 1e9},
                                                              {"dark_count_rate_hz", 1e9},
                                                              {"background_counts_per_bin", 1e9},
                                                              {"afterpulsing_probability", 1.0},
                                                              {"afterpulsing_tau_ns", 1e9},
                                                              {"dead_time_ns", 1e6},
                                                              {"laser_repetition_rate_hz", 1e10},
                                                              {"exposure_s", 1e5}};
  for (const SensorParameter& p : SensorParameters()) {
    const double v = p.member ? this->*p.member : irf.*p.irf_member;
    if (!std::isfinite(v)) return InvalidArgumentError(fmt::format("sensor model: {} is not finite", p.name));
    if (v < 0.0 && std::string(p.name) != "irf.offset_ps")
      return InvalidArgumentError(fmt::format("sensor model: {} must be non-negative, got {}", p.name, v));
    const auto limit = kMaxMagnitude.find(p.name);
    if (limit != kMaxMagnitude.end() && std::abs(v) > limit->second)
      return InvalidArgumentError(fmt::format("sensor model: {} {:.6g} {} is beyond the limit of {:g}",
                                              p.name, v, p.unit, limit->second));
  }
  for (size_t i = 0; i < gain.size(); ++i)
    if (!(gain[i] >= 0 && gain[i] <= 1e6))
      return InvalidArgumentError(fmt::format("sensor model: gain {} is {}, expected 0..1e6", i, gain[i]));
  if (afterpulsing_probability >= 1.0)
    return InvalidArgumentError("sensor model: afterpulsing_probability must be below 1");
  if (!(laser_repetition_rate_hz > 0.0))
    return InvalidArgumentError("sensor model: laser_repetition_rate_hz must be positive");
  return Status::Ok();
}

const std::vector<SensorParameter>& SensorParameters() {
  static const std::vector<SensorParameter> kParams = {
      {"irf.sigma_ps", "ps", "Gaussian width of the timing jitter", nullptr, &Irf::sigma_ps},
      {"irf.tau_ps", "ps", "exponential tail of the timing jitter (EMG)", nullptr, &Irf::tau_ps},
      {"irf.offset_ps", "ps", "delay of the instrument response", nullptr, &Irf::offset_ps},
      {"irf.tau2_ps", "ps", "second (slow) tail of the timing jitter (emg2)", nullptr, &Irf::tau2_ps},
      {"irf.tail2_fraction", "1", "share of the second tail (emg2)", nullptr, &Irf::tail2_fraction},
      {"dark_count_rate_hz", "Hz", "detector dark count rate", &SensorModel::dark_count_rate_hz, nullptr},
      {"background_counts_per_bin", "counts/bin", "ambient background per bin and point",
       &SensorModel::background_counts_per_bin, nullptr},
      {"afterpulsing_probability", "1", "probability of an afterpulse per detection",
       &SensorModel::afterpulsing_probability, nullptr},
      {"afterpulsing_tau_ns", "ns", "mean delay of afterpulses", &SensorModel::afterpulsing_tau_ns, nullptr},
      {"dead_time_ns", "ns", "dead time after each detection", &SensorModel::dead_time_ns, nullptr},
      {"laser_repetition_rate_hz", "Hz", "laser pulse repetition rate",
       &SensorModel::laser_repetition_rate_hz, nullptr},
      {"exposure_s", "s", "integration time per scan point", &SensorModel::exposure_s, nullptr},
  };
  return kParams;
}

namespace {
const SensorParameter* FindParameter(const std::string& name) {
  for (const SensorParameter& p : SensorParameters())
    if (name == p.name) return &p;
  return nullptr;
}
}  // namespace

Result<double> GetSensorParameter(const SensorModel& model, const std::string& name) {
  const SensorParameter* p = FindParameter(name);
  if (!p) return NotFoundError("sensor model: no parameter named '" + name + "'");
  return p->member ? model.*p->member : model.irf.*p->irf_member;
}

Status SetSensorParameter(SensorModel& model, const std::string& name, double value) {
  const SensorParameter* p = FindParameter(name);
  if (!p) return NotFoundError("sensor model: no parameter named '" + name + "'");
  (p->member ? model.*p->member : model.irf.*p->irf_member) = value;
  return Status::Ok();
}

nlohmann::json SensorModelToJson(const SensorModel& m) {
  nlohmann::json irf = {{"model", IrfModelName(m.irf.model)},
                        {"sigma_ps", m.irf.sigma_ps},
                        {"tau_ps", m.irf.tau_ps},
                        {"offset_ps", m.irf.offset_ps},
                        {"fwhm_ps", m.irf.fwhm_ps()}};
  if (m.irf.model == IrfModel::kEmg2) {
    irf["tau2_ps"] = m.irf.tau2_ps;
    irf["tail2_fraction"] = m.irf.tail2_fraction;
  }
  if (m.irf.model == IrfModel::kTable) {
    irf["table"] = m.irf.table;
    irf["table_start_ps"] = m.irf.table_start_ps;
    irf["table_step_ps"] = m.irf.table_step_ps;
  }
  nlohmann::json j = {{"irf", irf},
                      {"dark_count_rate_hz", m.dark_count_rate_hz},
                      {"background_counts_per_bin", m.background_counts_per_bin},
                      {"afterpulsing_probability", m.afterpulsing_probability},
                      {"afterpulsing_tau_ns", m.afterpulsing_tau_ns},
                      {"dead_time_ns", m.dead_time_ns},
                      {"laser_repetition_rate_hz", m.laser_repetition_rate_hz},
                      {"exposure_s", m.exposure_s}};
  if (!m.gain.empty()) j["gain"] = m.gain;
  if (!m.time_offset_ps.empty()) j["time_offset_ps"] = m.time_offset_ps;
  return j;
}

Result<SensorModel> SensorModelFromJson(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) return FormatError(source + ": sensor model must be a JSON object");
  SensorModel m;
  if (j.contains("irf")) {
    const nlohmann::json& irf = j.at("irf");
    if (!irf.is_object()) return FieldError(source, "irf", "expected an object");
    if (irf.contains("model")) {
      std::string name;
      UMBRA_RETURN_IF_ERROR(ReadString(irf, "model", source, "irf.", &name));
      if (name == "gaussian")
        m.irf.model = IrfModel::kGaussian;
      else if (name == "emg")
        m.irf.model = IrfModel::kEmg;
      else if (name == "table")
        m.irf.model = IrfModel::kTable;
      else if (name == "emg2")
        m.irf.model = IrfModel::kEmg2;
      else
        return FieldError(source, "irf.model", "unknown model '" + name + "' (gaussian, emg, emg2, table)");
    }
    UMBRA_RETURN_IF_ERROR(ReadNumber(irf, "sigma_ps", source, "irf.", &m.irf.sigma_ps));
    UMBRA_RETURN_IF_ERROR(ReadNumber(irf, "tau_ps", source, "irf.", &m.irf.tau_ps));
    UMBRA_RETURN_IF_ERROR(ReadNumber(irf, "offset_ps", source, "irf.", &m.irf.offset_ps));
    UMBRA_RETURN_IF_ERROR(ReadNumber(irf, "tau2_ps", source, "irf.", &m.irf.tau2_ps));
    UMBRA_RETURN_IF_ERROR(ReadNumber(irf, "tail2_fraction", source, "irf.", &m.irf.tail2_fraction));
    // fwhm_ps alone (no sigma) describes a Gaussian of that width.
    if (irf.contains("fwhm_ps") && !irf.contains("sigma_ps") && m.irf.model == IrfModel::kGaussian) {
      double fwhm = 0.0;
      UMBRA_RETURN_IF_ERROR(ReadNumber(irf, "fwhm_ps", source, "irf.", &fwhm));
      m.irf.sigma_ps = fwhm / (2.0 * std::sqrt(2.0 * std::log(2.0)));
    }
    UMBRA_RETURN_IF_ERROR(ReadNumberArray(irf, "table", source, "irf.", &m.irf.table));
    UMBRA_RETURN_IF_ERROR(ReadNumber(irf, "table_start_ps", source, "irf.", &m.irf.table_start_ps));
    UMBRA_RETURN_IF_ERROR(ReadNumber(irf, "table_step_ps", source, "irf.", &m.irf.table_step_ps));
  }
  for (const SensorParameter& p : SensorParameters()) {
    if (!p.member) continue;
    UMBRA_RETURN_IF_ERROR(ReadNumber(j, p.name, source, "", &(m.*p.member)));
  }
  UMBRA_RETURN_IF_ERROR(ReadNumberArray(j, "gain", source, "", &m.gain));
  UMBRA_RETURN_IF_ERROR(ReadNumberArray(j, "time_offset_ps", source, "", &m.time_offset_ps));
  Status valid = m.Validate();
  if (!valid.ok()) return FormatError(source + ": " + valid.message());
  return m;
}

Result<SensorModel> ReadSensorModelFile(const std::string& path) {
  UMBRA_RETURN_IF_ERROR(CheckRegularFile(path));
  std::ifstream in(path);
  if (!in) return NotFoundError(path + ": cannot open sensor model file");
  nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return FormatError(path + ": not valid JSON");
  if (j.is_object() && j.contains("sensor_model")) return SensorModelFromJson(j.at("sensor_model"), path);
  return SensorModelFromJson(j, path);
}

}  // namespace umbra
