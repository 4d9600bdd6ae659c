// `umbra calibrate` end to end: recordings the photon sampler made (written as a T2 PTU as the simulated
// tagger streams them), the merged cal.json, the fit picture, the errors for the wrong recordings, and the
// real recordings of ../shared/data.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "acquisition/ptu_file.h"
#include "calibration/calibrate.h"
#include "core/capture_io.h"
#include "core/json_io.h"
#include "core/tttr/event_codec.h"
#include "core/units.h"
#include "sim/photon_sampler.h"
#include "tests/calibration/test_detector.h"
#include "tests/support/test_support.h"

namespace umbra::calibration {
namespace {

// A HydraHarp V2 T2 file (1 ps timetags) of the detections of steady light on channel 1.
void WriteSteadyLightPtu(const std::string& path, const SensorModel& m, double rate_hz, double seconds,
                         std::uint64_t seed) {
  auto times = sim::SampleSteadyLightTimes(m, rate_hz, static_cast<std::int64_t>(seconds * 1e7), seed);
  ASSERT_TRUE(times.ok());
  const tttr::RecordFormat format = *tttr::FindRecordFormat(tttr::kHydraHarpV2T2);
  tttr::EventEncoder encoder(format);
  std::vector<std::uint32_t> records;
  for (double t : *times) {
    tttr::Event e;
    e.kind = tttr::RecordKind::kPhoton;
    e.channel = 1;
    e.time = static_cast<std::uint64_t>(std::llround(t));
    ASSERT_TRUE(encoder.Append(e, &records).ok());
  }
  ASSERT_TRUE(
      acquisition::WritePtuFile(path, acquisition::MakePtuHeader(format, 1e-12, 1e-12, 10e6), records).ok());
}

TEST(Calibrate, DeadTimeThenAfterpulsingMergeIntoOneFile) {
  testing::TempDir dir;
  const SensorModel truth = testing::CalibrationDetector();
  WriteSteadyLightPtu(dir.file("steady.ptu"), truth, 1e6, 0.3, 21);
  const std::string cal = dir.file("cal.json");
  auto r = testing::RunUmbra({"calibrate", "--kind", "deadtime", "--in", dir.file("steady.ptu"), "--out", cal,
                              "--plot", dir.file("deadtime.png")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos)
      << "0.3 s give the dead time to 5 % at 3 sigma: " << r.err;
  r = testing::RunUmbra(
      {"calibrate", "--kind", "afterpulsing", "--in", dir.file("steady.ptu"), "--out", cal});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = ReadJsonFile(cal);
  ASSERT_TRUE(j.ok());
  const nlohmann::json& sm = (*j)["sensor_model"];
  const nlohmann::json& u = (*j)["uncertainty"];
  EXPECT_NEAR(sm["dead_time_ns"].get<double>(), 40.0, 4 * u["dead_time_ns"].get<double>() + 1e-3);
  EXPECT_NEAR(sm["afterpulsing_probability"].get<double>(), 0.03,
              4 * u["afterpulsing_probability"].get<double>());
  EXPECT_NEAR(sm["afterpulsing_tau_ns"].get<double>(), 50.0, 4 * u["afterpulsing_tau_ns"].get<double>());
  EXPECT_TRUE((*j)["calibrations"].contains("deadtime"));
  EXPECT_TRUE((*j)["calibrations"].contains("afterpulsing"));
  // The whole model is there (defaults where nothing was calibrated) and reads back.
  EXPECT_TRUE(ReadSensorModelFile(cal).ok());
  EXPECT_GT(std::filesystem::file_size(dir.file("deadtime.png")), 1000u);
  // The second run kept the first one's part.
  auto state = ReadCalibrationState(cal);
  ASSERT_TRUE(state.ok());
  EXPECT_NEAR(state->model.dead_time_ns, 40.0, 0.5);
}

// A HydraHarp V2 T3 file (100 ps microtimes over the 100 ns period) of a strong peak, 5 % per pulse at
// 10 ns, made photon by photon.
void WriteStrongPeakT3Ptu(const std::string& path, const SensorModel& m, std::int64_t pulses,
                          std::uint64_t seed) {
  const TimeAxis period{1000, 100e-12, 0.0, false};
  std::vector<double> peak(1000, 0.0);
  peak[100] = 0.05;
  sim::PhotonSamplerOptions o;
  o.seed = seed;
  SensorModel exposed = m;
  exposed.exposure_s = pulses / m.laser_repetition_rate_hz;
  auto sampler = sim::PhotonSampler::Create(peak, period, exposed, 0, o);
  ASSERT_TRUE(sampler.ok()) << sampler.status().message();
  std::vector<sim::PhotonEvent> events;
  sampler->Next(pulses, &events);
  const tttr::RecordFormat format = *tttr::FindRecordFormat(tttr::kHydraHarpV2T3);
  tttr::EventEncoder encoder(format);
  std::vector<std::uint32_t> records;
  for (const sim::PhotonEvent& p : events) {
    tttr::Event e;
    e.kind = tttr::RecordKind::kPhoton;
    e.channel = 1;
    e.time = static_cast<std::uint64_t>(p.pulse);
    e.dtime = static_cast<std::uint16_t>(std::floor(p.time_ps / 100.0));
    ASSERT_TRUE(encoder.Append(e, &records).ok());
  }
  ASSERT_TRUE(
      acquisition::WritePtuFile(path, acquisition::MakePtuHeader(format, 1e-7, 100e-12, 10e6), records).ok());
}

// `--kind afterpulsing` on a T3 recording: the tail after its strong peak, with cal.json's dead time; without
// a dead time in cal.json, the error says to calibrate it first; a recording too short for the accuracy
// target is warned about.
TEST(Calibrate, AfterpulsingFromTheTailOfAT3Recording) {
  testing::TempDir dir;
  WriteStrongPeakT3Ptu(dir.file("peak.ptu"), testing::CalibrationDetector(), 20'000'000, 31);
  const std::string cal = dir.file("cal.json");
  auto r =
      testing::RunUmbra({"calibrate", "--kind", "afterpulsing", "--in", dir.file("peak.ptu"), "--out", cal});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--kind deadtime"), std::string::npos) << r.err;
  CalibrationPart dead;
  dead.sensor_model["dead_time_ns"] = 40.0;
  ASSERT_TRUE(MergeCalibration(cal, CalibrationKind::kDeadTime, "bench", dead).ok());
  r = testing::RunUmbra({"calibrate", "--kind", "afterpulsing", "--in", dir.file("peak.ptu"), "--out", cal,
                         "--plot", dir.file("tail.png")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // 2 s give p to +-4.5 %, where 10 % at 3 sigma needs 3.3 %: a warning says how much longer to record.
  EXPECT_NE(
      r.err.find("warning: " + dir.file("peak.ptu") + ": the afterpulsing probability is determined to"),
      std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("times longer"), std::string::npos) << r.err;
  auto j = ReadJsonFile(cal);
  ASSERT_TRUE(j.ok());
  const double p = (*j)["sensor_model"]["afterpulsing_probability"].get<double>();
  EXPECT_NEAR(p, 0.03, 4 * (*j)["uncertainty"]["afterpulsing_probability"].get<double>());
  EXPECT_NEAR(p, 0.03, 0.003);
  EXPECT_GT(std::filesystem::file_size(dir.file("tail.png")), 1000u);
}

TEST(Calibrate, DarkCountsFromALaserOffRecording) {
  testing::TempDir dir;
  SensorModel truth = testing::CalibrationDetector();
  truth.dark_count_rate_hz = 30'000.0;
  WriteSteadyLightPtu(dir.file("dark.ptu"), truth, 0.0, 1.0, 5);
  CalibrateOptions o;
  o.kind = CalibrationKind::kDark;
  o.input = dir.file("dark.ptu");
  auto part = Calibrate(o, SensorModel{}, false);
  ASSERT_TRUE(part.ok()) << part.status().message();
  EXPECT_NEAR(part->sensor_model["dark_count_rate_hz"].get<double>(), 30'000.0,
              4 * part->uncertainty["dark_count_rate_hz"].get<double>());
}

TEST(Calibrate, TimingAndGainOfASimulatedScan) {
  // 16 points, each a direct return at its own time offset with its own gain, photon by photon.
  testing::TempDir dir;
  SensorModel m = SensorModel::Ideal();
  m.irf.model = IrfModel::kEmg;
  m.irf.sigma_ps = 20;
  m.irf.tau_ps = 40;
  m.dark_count_rate_hz = 1e4;
  const std::int64_t pulses = 1'000'000;
  m.exposure_s = pulses / m.laser_repetition_rate_hz;
  Capture c = Capture::Zeros(ScanGeometry::ConfocalGrid({4, 4}, 1.0), TimeAxis{300, 8e-12, 0.0, false});
  std::vector<double> offsets, gains;
  for (int p = 0; p < 16; ++p) {
    offsets.push_back(200.0 + 7.0 * p);  // ps
    gains.push_back(0.8 + 0.03 * p);
  }
  for (int p = 0; p < 16; ++p) {
    SensorModel point = m;
    point.time_offset_ps = {offsets[p]};
    point.gain = {gains[p]};
    std::vector<double> per_pulse(300, 0.0);
    per_pulse[0] = 0.01;  // the wall return at t = 0
    sim::PhotonSamplerOptions po;
    po.seed = 100 + p;
    auto h = sim::SampleHistogram(per_pulse, c.time, point, pulses, po);
    ASSERT_TRUE(h.ok()) << h.status().message();
    for (int b = 0; b < 300; ++b) c.histogram(p)[b] = static_cast<float>((*h)[b]);
  }
  ASSERT_TRUE(WriteCapture(c, dir.file("scan.h5")).ok());
  CalibrateOptions o;
  o.kind = CalibrationKind::kTiming;
  o.input = dir.file("scan.h5");
  auto timing = Calibrate(o, SensorModel{}, false);
  ASSERT_TRUE(timing.ok()) << timing.status().message();
  const auto zeros = timing->extra["time_zero_ps"].get<std::vector<double>>();
  const auto sigma = timing->uncertainty["time_offset_ps"].get<std::vector<double>>();
  ASSERT_EQ(zeros.size(), 16u);
  // Relative to the first point the time zeros are the offsets (whatever the shape's own centre): within a
  // quarter of the 8 ps bins. Absolutely, the wall return sits at the centre of bin 0 (4 ps) plus the offset,
  // up to how the fitted shape places its centre against the true one.
  double mean_error = 0;
  for (int p = 0; p < 16; ++p) {
    const double relative = (zeros[p] - zeros[0]) - (offsets[p] - offsets[0]);
    EXPECT_LT(std::abs(relative), 4 * std::hypot(sigma[p], sigma[0])) << p << ": " << timing->report;
    EXPECT_LT(std::abs(relative), 2.0) << "a quarter of the 8 ps bins, point " << p;
    mean_error += (zeros[p] - 4.0 - offsets[p]) / 16;
  }
  EXPECT_LT(std::abs(mean_error), 4.0) << timing->report;
  // With cal.json's galvo geometry the wall legs come from its points, which must match the capture's.
  o.wall_geometry = {
      {"laser_points", nlohmann::json::array({{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, {0.1, 0.1, 0}})}};
  auto mismatched = Calibrate(o, SensorModel{}, false);
  ASSERT_FALSE(mismatched.ok());
  EXPECT_NE(mismatched.status().message().find("geometry.laser_points has 4 points for a capture of 16"),
            std::string::npos)
      << mismatched.status().message();
  o.wall_geometry = nullptr;
  o.kind = CalibrationKind::kGain;
  auto gain = Calibrate(o, SensorModel{}, false);
  ASSERT_TRUE(gain.ok()) << gain.status().message();
  const auto g = gain->sensor_model["gain"].get<std::vector<double>>();
  double mean_gain = 0;
  for (double v : gains) mean_gain += v / 16;
  for (int p = 0; p < 16; ++p) EXPECT_NEAR(g[p], gains[p] / mean_gain, 0.05) << p;  // + dark counts

  // The calibrated capture: cal.json's model travels with it, raw counts kept.
  const std::string cal = dir.file("cal.json");
  ASSERT_TRUE(MergeCalibration(cal, CalibrationKind::kTiming, o.input, *timing).ok());
  ASSERT_TRUE(MergeCalibration(cal, CalibrationKind::kGain, o.input, *gain).ok());
  auto r =
      testing::RunUmbra({"convert", dir.file("scan.h5"), dir.file("calibrated.h5"), "--calibration", cal});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto calibrated = ReadCapture(dir.file("calibrated.h5"));
  ASSERT_TRUE(calibrated.ok()) << calibrated.status().message();
  ASSERT_TRUE(calibrated->sensor_model.has_value());
  EXPECT_EQ(calibrated->sensor_model->time_offset_ps.size(), 16u);
  EXPECT_EQ(calibrated->sensor_model->gain, g);
  EXPECT_EQ(calibrated->histograms, c.histograms);
  // The time axis is moved by the mean time zero (the wall returns land at t = 0 on average) and the mean
  // leaves the per-point offsets, so that axis + offset still put each return where it was measured.
  double mean_zero = 0;
  for (double z : zeros) mean_zero += z / 16;
  EXPECT_NEAR(SecondsToPicoseconds(calibrated->time.start_s), -mean_zero, 1e-6);
  const auto offsets_fit = timing->sensor_model["time_offset_ps"].get<std::vector<double>>();
  for (int p = 0; p < 16; ++p)
    EXPECT_NEAR(calibrated->sensor_model->time_offset_ps[p], offsets_fit[p] - mean_zero, 1e-9) << p;
  // A calibration of another scan (4 points) does not fit this one.
  CalibrationPart other;
  other.sensor_model["gain"] = std::vector<double>(4, 1.0);
  ASSERT_TRUE(MergeCalibration(dir.file("other.json"), CalibrationKind::kGain, "x", other).ok());
  r = testing::RunUmbra(
      {"convert", dir.file("scan.h5"), dir.file("bad.h5"), "--calibration", dir.file("other.json")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("gain has 4 values for a capture of 16 points"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("bad.h5")));
}

TEST(Calibrate, WrongRecordingsSayWhatIsNeeded) {
  testing::TempDir dir;
  UMBRA_REQUIRE_SHARED_DATA("picoquant/hydraharp_v2_t3.ptu");
  const std::string t3 = testing::SharedDataPath("picoquant/hydraharp_v2_t3.ptu");
  auto r = testing::RunUmbra({"calibrate", "--kind", "deadtime", "--in", t3, "--out", dir.file("cal.json")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("a T3 recording, where a T2 one is needed"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("cal.json")));
  // Pulsed light in a T2 file: no steady light.
  SensorModel m = testing::CalibrationDetector();
  TimeAxis time{1000, 100e-12, 0.0, false};
  std::vector<double> per_pulse(1000, 0.0);
  for (int b = 300; b < 310; ++b) per_pulse[b] = 0.01;
  auto sampler = sim::PhotonSampler::Create(per_pulse, time, m, 0, {});
  ASSERT_TRUE(sampler.ok());
  std::vector<sim::PhotonEvent> events;
  sampler->Next(3'000'000, &events);
  const tttr::RecordFormat format = *tttr::FindRecordFormat(tttr::kHydraHarpV2T2);
  tttr::EventEncoder encoder(format);
  std::vector<std::uint32_t> records;
  for (const auto& e : events) {
    tttr::Event ev;
    ev.channel = 1;
    ev.time = static_cast<std::uint64_t>(std::llround(e.pulse * 1e5 + e.time_ps));
    ASSERT_TRUE(encoder.Append(ev, &records).ok());
  }
  ASSERT_TRUE(acquisition::WritePtuFile(dir.file("pulsed.ptu"),
                                        acquisition::MakePtuHeader(format, 1e-12, 1e-12, 1e7), records)
                  .ok());
  r = testing::RunUmbra(
      {"calibrate", "--kind", "afterpulsing", "--in", dir.file("pulsed.ptu"), "--out", dir.file("cal.json")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no steady light"), std::string::npos) << r.err;
  r = testing::RunUmbra({"calibrate", "--kind", "galvo", "--in", t3, "--out", dir.file("cal.json")});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("needs the galvo folder"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("cal.json")));
}

// Every kind given a recording too short for it: exit 1, one line on stderr naming the file and what to
// record, and the existing cal.json left as it was.
TEST(Calibrate, TooShortRecordingsOfEveryKindAreOneLineNamingTheFile) {
  testing::TempDir dir;
  const SensorModel truth = testing::CalibrationDetector();
  WriteSteadyLightPtu(dir.file("brief.ptu"), truth, 1e6, 0.001, 3);  // about 1000 detections
  WriteStrongPeakT3Ptu(dir.file("weak.ptu"), truth, 100'000, 4);     // a peak of about 5000 counts
  WriteStrongPeakT3Ptu(dir.file("few.ptu"), truth, 400, 5);          // about 20 counts
  const std::string cal = dir.file("cal.json");
  CalibrationPart dead;
  dead.sensor_model["dead_time_ns"] = 40.0;
  ASSERT_TRUE(MergeCalibration(cal, CalibrationKind::kDeadTime, "bench", dead).ok());
  auto before = ReadJsonFile(cal);
  ASSERT_TRUE(before.ok());
  struct Case {
    const char* kind;
    std::string input, needed;
  };
  const std::vector<Case> cases = {
      {"deadtime", dir.file("brief.ptu"), "record longer under steady light"},
      {"afterpulsing", dir.file("brief.ptu"), "record longer under steady light"},
      {"dark", dir.file("brief.ptu"), "record longer under steady light"},
      {"afterpulsing", dir.file("weak.ptu"), "a T3 recording of a strong peak (at least 10000 counts)"},
      {"irf", dir.file("few.ptu"), "record the direct return longer"},
      {"timing", dir.file("brief.ptu"), "--kind timing needs a capture"},
      {"gain", dir.file("brief.ptu"), "--kind gain needs a capture"},
  };
  for (const Case& c : cases) {
    const auto r = testing::RunUmbra({"calibrate", "--kind", c.kind, "--in", c.input, "--out", cal});
    EXPECT_EQ(r.exit_code, 1) << c.kind << " " << c.input;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.kind << ": " << r.err;
    EXPECT_NE(r.err.find(c.input), std::string::npos) << c.kind << ": " << r.err;
    EXPECT_NE(r.err.find(c.needed), std::string::npos) << c.kind << ": " << r.err;
    auto after = ReadJsonFile(cal);
    ASSERT_TRUE(after.ok());
    EXPECT_EQ(*after, *before) << c.kind;
  }
}

TEST(Calibrate, MeasuredJitterHistogram) {
  UMBRA_REQUIRE_SHARED_DATA("irf/jitter.mat");
  testing::TempDir dir;
  CalibrateOptions o;
  o.kind = CalibrationKind::kIrf;
  o.input = testing::SharedDataPath("irf/jitter.mat");
  auto part = Calibrate(o, SensorModel{}, false);
  ASSERT_TRUE(part.ok()) << part.status().message();
  // The README's figure: FWHM about 37 ps, a long tail.
  EXPECT_NEAR(part->sensor_model["irf"]["fwhm_ps"].get<double>(), 37.0, 2.0);
  EXPECT_GT(part->sensor_model["irf"]["tau_ps"].get<double>(), 10.0);
  ASSERT_TRUE(part->plot.has_value());
  ASSERT_TRUE(WriteFitPlot(dir.file("irf.png"), *part->plot).ok());
  ASSERT_TRUE(MergeCalibration(dir.file("cal.json"), o.kind, o.input, *part).ok());
  auto model = ReadSensorModelFile(dir.file("cal.json"));
  ASSERT_TRUE(model.ok());
  EXPECT_EQ(model->irf.model, IrfModel::kEmg);
  // Two tails follow the measured one better, and the model reads back with both.
  o.irf_model = IrfModel::kEmg2;
  auto two = Calibrate(o, SensorModel{}, false);
  ASSERT_TRUE(two.ok()) << two.status().message();
  ASSERT_TRUE(MergeCalibration(dir.file("cal.json"), o.kind, o.input, *two).ok());
  model = ReadSensorModelFile(dir.file("cal.json"));
  ASSERT_TRUE(model.ok());
  EXPECT_EQ(model->irf.model, IrfModel::kEmg2);
  EXPECT_GT(model->irf.tau2_ps, model->irf.tau_ps);
  EXPECT_GT(model->irf.tail2_fraction, 0.0);
}

}  // namespace
}  // namespace umbra::calibration
