// SensorModel: the detector and timing electronics between the light on the wall and the counts in the
// histograms (DESIGN.md section 2): expected counts per bin = gain_p * (I conv IRF)(t - offset_p)
// + background + afterpulsing, then dead time / pile-up (Coates 1968), then Poisson.
// Every parameter has a name, a unit and a default; calibration estimates them, the simulator samples
// from them, reconstruction and diagnosis forward-model them. JSON keys are fixed by DESIGN.md section 6.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "core/status.h"

namespace umbra {

enum class IrfModel {
  kGaussian,  // normal distribution of width sigma_ps
  kEmg,       // exponentially modified Gaussian: Gaussian sigma_ps convolved with an exponential tail tau_ps
  kTable,     // a measured histogram (e.g. shared/data/irf/jitter.mat)
  kEmg2,      // two EMGs of one Gaussian: tails tau_ps (weight 1 - tail2_fraction) and tau2_ps (the slow
              // diffusion tail of a SPAD)
};

const char* IrfModelName(IrfModel model);

// Instrument response function: the distribution of the detected time of a photon that hit the wall at t.
struct Irf {
  IrfModel model = IrfModel::kGaussian;
  double sigma_ps = 25.5;       // Gaussian width (default: 60 ps FWHM, the O'Toole 2018 system jitter)
  double tau_ps = 0.0;          // exponential tail of the EMG
  double tau2_ps = 0.0;         // kEmg2: the second (slow) tail
  double tail2_fraction = 0.0;  // kEmg2: the share of the response in the second EMG
  double offset_ps = 0.0;       // shift of the response (a delay > 0 moves counts later)
  // kTable: samples of the response on a regular grid starting at table_start_ps with step table_step_ps.
  std::vector<double> table;
  double table_start_ps = 0.0;
  double table_step_ps = 0.0;

  // Full width at half maximum in ps, computed from the model (numerically for EMG and tables).
  double fwhm_ps() const;
  // The response integrated over bins of width bin_width_ps, normalised to sum 1. Entry k covers
  // [first_bin_start_ps + k w, first_bin_start_ps + (k+1) w); the kernel spans the response's support
  // (+-6 sigma for analytic models). `first_bin_start_ps` is returned through the pointer.
  std::vector<double> Discretise(double bin_width_ps, double* first_bin_start_ps) const;
  Status Validate() const;
};

struct SensorModel {
  Irf irf;
  double dark_count_rate_hz = 40.9;        // detector dark counts (MPD PDM of O'Toole 2018)
  double background_counts_per_bin = 0.0;  // ambient light, expected counts per bin per point
  double afterpulsing_probability = 0.0;   // probability that a detection triggers an afterpulse
  double afterpulsing_tau_ns = 50.0;       // exponential delay profile of afterpulses
  double dead_time_ns = 0.0;               // detector + electronics dead time after a detection
  double laser_repetition_rate_hz = 10e6;  // pulses per second (pile-up and dark counts per pulse)
  double exposure_s = 1.0;                 // integration time per scan point (dark counts per bin)
  std::vector<double> gain;                // per measurement (empty: 1 everywhere)
  std::vector<double> time_offset_ps;      // per measurement (empty: 0 everywhere)

  // A perfect detector: no jitter, no noise, unit gain. What `--noiseless` renders with no sensor file.
  static SensorModel Ideal();

  double gain_at(int measurement) const { return gain.empty() ? 1.0 : gain[measurement]; }
  double time_offset_ps_at(int measurement) const {
    return time_offset_ps.empty() ? 0.0 : time_offset_ps[measurement];
  }
  // Expected dark counts in one bin of the given width over the exposure.
  double DarkCountsPerBin(double bin_width_s) const;

  Status Validate() const;
};

// One scalar parameter: name (the JSON key), unit, default and meaning; with a pointer to its member so
// calibration and diagnosis can read and set parameters by name.
struct SensorParameter {
  const char* name;
  const char* unit;
  const char* description;
  double SensorModel::*member;  // null for IRF fields (see irf_member)
  double Irf::*irf_member;
};
const std::vector<SensorParameter>& SensorParameters();
// The value of the named scalar parameter (e.g. "dead_time_ns", "irf.sigma_ps"); NotFound otherwise.
Result<double> GetSensorParameter(const SensorModel& model, const std::string& name);
Status SetSensorParameter(SensorModel& model, const std::string& name, double value);

// JSON with the keys of DESIGN.md section 6.
nlohmann::json SensorModelToJson(const SensorModel& model);
// `source` names the file in error messages. Missing keys keep their defaults; wrong types are errors.
Result<SensorModel> SensorModelFromJson(const nlohmann::json& json, const std::string& source);
// Reads a sensor model file: either the model object itself or a cal.json {"sensor_model": {...}}.
Result<SensorModel> ReadSensorModelFile(const std::string& path);

}  // namespace umbra
