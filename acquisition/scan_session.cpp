#include "acquisition/scan_session.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include <filesystem>
#include <memory>

#include "acquisition/point_journal.h"
#include "acquisition/ptu_file.h"
#include "acquisition/stream_histogrammer.h"
#include "core/capture_io.h"
#include "core/file_paths.h"
#include "core/tttr/record_format.h"
#include "core/units.h"

namespace umbra::acquisition {

namespace {

// What identifies a scan: a journal may only be resumed by the same plan.
nlohmann::json JournalHeader(const ScanPlan& plan) {
  return {{"umbra_scan_journal", 1}, {"plan", plan.ToJson()}};
}

struct PointResult {
  std::vector<std::uint32_t> counts;
  std::uint64_t photons = 0;
  double seconds = 0;
};

// A fault worth measuring the point again for; anything else stops the scan.
bool IsTransient(const Status& s) {
  return s.code() == StatusCode::kTimeout || s.code() == StatusCode::kDeviceError;
}

class Session {
 public:
  Session(drivers::GalvoScanner& scanner, drivers::TimeTagger& tagger, const ScanPlan& plan,
          const ScanSessionOptions& options, drivers::Clock& clock)
      : scanner_(scanner), tagger_(tagger), plan_(plan), options_(options), clock_(clock) {}

  Result<ScanSessionSummary> Run(const ProgressCallback& progress);

 private:
  Status Prepare();
  Status MoveTo(std::int32_t measurement);
  Result<PointResult> MeasurePoint(std::int32_t measurement);
  Result<PointResult> MeasurePointWithRetries(std::int32_t measurement, int step);
  Status OpenRawOutput();
  Status CheckPointsReachable() const;
  void DiscardEmptyScan();
  Status Finish();

  drivers::GalvoScanner& scanner_;
  drivers::TimeTagger& tagger_;
  const ScanPlan& plan_;
  const ScanSessionOptions& options_;
  drivers::Clock& clock_;
  ScanGeometry geometry_;
  std::vector<std::int32_t> order_;
  tttr::RecordFormat format_;
  std::unique_ptr<PointJournal> journal_;
  std::unique_ptr<PtuWriter> raw_;
  std::vector<std::uint32_t> point_records_;
  ScanSessionSummary summary_;
  bool created_journal_ = false;  // this run started the journal (not a resume)
};

Status Session::Prepare() {
  UMBRA_RETURN_IF_ERROR(plan_.Validate());
  UMBRA_RETURN_IF_ERROR(options_.Validate());
  if (plan_.mode != ScanMode::kConfocal && !options_.detection_scanner)
    return InvalidArgumentError(
        "acquire: a non-confocal plan needs a second (detection) scanner that points the SPAD at each "
        "sensor point (--detect-scanner); use a confocal plan or add one");
  UMBRA_ASSIGN_OR_RETURN(geometry_, ScanPlanGeometry(plan_));
  order_ = MeasurementOrder(plan_);
  const auto format = tttr::FindRecordFormat(tagger_.record_type());
  if (!format)
    return DeviceError(fmt::format("{}: delivers record type {} which this build cannot decode",
                                   tagger_.Describe(), tttr::RecordTypeHex(tagger_.record_type())));
  format_ = *format;

  const std::string journal_path = options_.journal();
  const nlohmann::json header = JournalHeader(plan_);
  if (options_.resume) {
    if (!std::filesystem::exists(journal_path))
      return NotFoundError(journal_path + ": no scan journal to resume (start the scan without --resume)");
    UMBRA_ASSIGN_OR_RETURN(PointJournal j, PointJournal::Resume(journal_path, header));
    journal_ = std::make_unique<PointJournal>(std::move(j));
    for (size_t k = 0; k < journal_->points().size(); ++k) {
      const JournalPoint& p = journal_->points()[k];
      if (p.step != k || static_cast<std::int32_t>(p.measurement) != order_[k])
        return FormatError(fmt::format("{}: point {} is out of scan order", journal_path, k));
      summary_.photons += p.photons;
    }
    summary_.steps_resumed = static_cast<int>(journal_->points().size());
  } else {
    if (std::filesystem::exists(options_.out_path))
      return InvalidArgumentError(options_.out_path + ": already exists; choose another output or remove it");
    if (!options_.ptu_path.empty() && std::filesystem::exists(options_.ptu_path))
      return InvalidArgumentError(options_.ptu_path +
                                  ": already exists; choose another raw output (--ptu) or remove it");
    UMBRA_RETURN_IF_ERROR(CheckPointsReachable());
    UMBRA_ASSIGN_OR_RETURN(PointJournal j, PointJournal::Create(journal_path, header));
    journal_ = std::make_unique<PointJournal>(std::move(j));
    created_journal_ = true;
  }
  Status raw = OpenRawOutput();
  if (!raw.ok()) DiscardEmptyScan();
  return raw;
}

// Every wall point of the plan within the mirrors' limits, checked before anything is created.
Status Session::CheckPointsReachable() const {
  auto check = [](drivers::GalvoScanner& galvo, const std::vector<Eigen::Vector3d>& points,
                  const char* what) -> Status {
    const drivers::GalvoLimits& l = galvo.limits();
    int first = -1;
    double widest_deg = 0;  // the largest mirror angle the plan needs
    for (size_t i = 0; i < points.size(); ++i) {
      const drivers::MirrorAngles a = galvo.geometry().WallToAngles(points[i]);
      widest_deg = std::max({widest_deg, std::abs(a.x_deg), std::abs(a.y_deg)});
      if (first < 0 && !l.Contains(a)) first = static_cast<int>(i);
    }
    if (first < 0) return Status::Ok();
    const Eigen::Vector3d& p = points[first];
    const drivers::MirrorAngles a = galvo.geometry().WallToAngles(p);
    return InvalidArgumentError(fmt::format(
        "{} point {} ({:.3f}, {:.3f}, {:.3f}) m needs mirror angles ({:.1f}, {:.1f})° but {} reaches x "
        "{:.1f}..{:.1f}°, y {:.1f}..{:.1f}°; the plan needs ±{:.1f}°: raise the scanner's limit_deg (e.g. "
        "--scanner \"sim,limit_deg={:.0f}\"), shrink the plan's wall_size_m or move the scanner",
        what, first, p.x(), p.y(), p.z(), a.x_deg, a.y_deg, galvo.Describe(), l.x_min_deg, l.x_max_deg,
        l.y_min_deg, l.y_max_deg, widest_deg, std::ceil(widest_deg + 0.5)));
  };
  if (plan_.mode == ScanMode::kConfocal || !options_.detection_scanner)
    return check(scanner_, geometry_.laser_points, "laser");
  UMBRA_RETURN_IF_ERROR(check(scanner_, geometry_.laser_points, "laser"));
  return check(*options_.detection_scanner, geometry_.sensor_points, "sensor");
}

// A new scan that measured nothing leaves nothing behind: its empty journal and raw file go.
void Session::DiscardEmptyScan() {
  if (!created_journal_ || !journal_ || !journal_->points().empty()) return;
  std::error_code ec;
  if (raw_) {
    (void)raw_->Close();
    raw_.reset();
    std::filesystem::remove(options_.ptu_path, ec);
  }
  const std::string path = journal_->path();
  journal_.reset();
  std::filesystem::remove(path, ec);
}

// The raw PTU is checkpointed like the journal: each point's records are durable before the point enters
// the journal, which records the file's length after it; a resumed scan cuts off what came after the
// journal's last point and continues the same file.
Status Session::OpenRawOutput() {
  if (options_.ptu_path.empty()) return Status::Ok();
  const std::string& path = options_.ptu_path;
  const std::uint64_t keep = journal_->points().empty() ? 0 : journal_->points().back().raw_records;
  if (options_.resume && std::filesystem::exists(path)) {
    UMBRA_ASSIGN_OR_RETURN(raw_, PtuWriter::ResumeCheckpointed(path, keep, format_.code));
    return Status::Ok();
  }
  if (keep > 0)
    return NotFoundError(
        fmt::format("{}: the raw records of the scan's first {} points are missing (restore "
                    "the file, or resume with another --ptu)",
                    path, journal_->points().size()));
  // T3: the sync period is the global resolution; T2 records the sync as events, its rate is measured.
  double sync_rate = 0.0;
  if (format_.is_t3()) {
    if (tagger_.global_resolution_s() > 0) sync_rate = 1.0 / tagger_.global_resolution_s();
  } else if (auto rates = tagger_.GetCountRates(); rates.ok()) {
    sync_rate = rates->sync_hz;
  }
  UMBRA_ASSIGN_OR_RETURN(
      raw_, PtuWriter::CreateCheckpointed(path, MakePtuHeader(format_, tagger_.global_resolution_s(),
                                                              tagger_.resolution_s(), sync_rate)));
  return Status::Ok();
}

// Points the laser (and, non-confocal, the SPAD) at the measurement's wall points; both mirrors move at
// once and both have settled on return.
Status Session::MoveTo(std::int32_t measurement) {
  const MeasurementPair pair = geometry_.pair(measurement);
  const Eigen::Vector3d& laser = geometry_.laser_points[pair.laser];
  drivers::GalvoScanner* detect = options_.detection_scanner;
  if (plan_.mode == ScanMode::kConfocal || !detect) return scanner_.MoveToWallPoint(laser);
  const Eigen::Vector3d& sensor = geometry_.sensor_points[pair.sensor];
  UMBRA_RETURN_IF_ERROR(scanner_.MoveToAngles(scanner_.geometry().WallToAngles(laser)));
  UMBRA_RETURN_IF_ERROR(detect->MoveToAngles(detect->geometry().WallToAngles(sensor)));
  UMBRA_RETURN_IF_ERROR(scanner_.WaitSettled());
  return detect->WaitSettled();
}

Result<PointResult> Session::MeasurePoint(std::int32_t measurement) {
  UMBRA_RETURN_IF_ERROR(MoveTo(measurement));

  // One point: it ends after the dwell time (in stream time) or the photon target.
  StreamHistogramOptions h;
  h.bins = plan_.bins;
  h.bin_width_s = PicosecondsToSeconds(plan_.bin_width_ps);
  h.window_start_s = PicosecondsToSeconds(plan_.window_start_ps);
  h.channel = plan_.channel;
  if (plan_.dwell_s) {
    h.points.delimiter = PointDelimiter::kSchedule;
    h.points.dwell_s = *plan_.dwell_s;
  } else {
    h.points.delimiter = PointDelimiter::kPhotonCount;
    h.points.photons_per_point = *plan_.photons_per_point;
  }
  h.points.max_points = 1;
  UMBRA_ASSIGN_OR_RETURN(
      StreamHistogrammer histogrammer,
      StreamHistogrammer::Create(format_, tagger_.global_resolution_s(), tagger_.resolution_s(), h));

  point_records_.clear();
  const double start = clock_.NowSeconds();
  UMBRA_RETURN_IF_ERROR(tagger_.Start());
  Status marker = scanner_.EmitMarker(options_.marker_channel);
  if (!marker.ok() && marker.code() != StatusCode::kUnimplemented) {
    (void)tagger_.Stop();
    return marker;
  }
  std::vector<std::uint32_t> records;
  double last_activity = start;
  Status status;
  while (histogrammer.finished_points() < 1) {
    records.clear();
    status = tagger_.ReadRecords(&records);
    if (!status.ok()) break;
    const double now = clock_.NowSeconds();
    if (records.empty()) {
      if (now - last_activity > options_.sync_timeout_s) {
        auto rates = tagger_.GetCountRates();
        if (!rates.ok()) {
          status = rates.status();
          break;
        }
        if (rates->sync_hz <= 0.0) {
          status = DeviceError(fmt::format("{}: laser sync lost (no sync signal for {:.3g} s)",
                                           tagger_.Describe(), now - last_activity));
          break;
        }
        last_activity = now;
      }
      clock_.SleepFor(options_.poll_interval_s);
      continue;
    }
    last_activity = now;
    point_records_.insert(point_records_.end(), records.begin(), records.end());
    status = histogrammer.Feed(records);
    if (!status.ok()) {
      status = DeviceError(tagger_.Describe() + ": garbage in the record stream: " + status.message());
      break;
    }
  }
  const Status stop = tagger_.Stop();
  UMBRA_RETURN_IF_ERROR(status);
  UMBRA_RETURN_IF_ERROR(stop);
  PointResult result;
  result.counts.assign(static_cast<size_t>(histogrammer.bins()), 0);
  histogrammer.AddCounts(0, result.counts);
  result.photons = histogrammer.counted();
  result.seconds = clock_.NowSeconds() - start;
  return result;
}

Result<PointResult> Session::MeasurePointWithRetries(std::int32_t measurement, int step) {
  for (int attempt = 0;; ++attempt) {
    auto result = MeasurePoint(measurement);
    if (result.ok()) return result;
    const Status& s = result.status();
    summary_.faults.push_back(fmt::format("step {}: {}", step, s.message()));
    if (!IsTransient(s) || attempt >= options_.faults.max_retries) return s;
    ++summary_.retries;
    clock_.SleepFor(options_.faults.retry_delay_s);
  }
}

Result<ScanSessionSummary> Session::Run(const ProgressCallback& progress) {
  UMBRA_RETURN_IF_ERROR(Prepare());
  const double start = clock_.NowSeconds();
  summary_.steps_total = plan_.num_steps();
  const int first = static_cast<int>(journal_->points().size());
  int new_points = 0;
  auto stopped = [&](const Status& s) -> Status {
    if (created_journal_ && journal_->points().empty()) {
      DiscardEmptyScan();
      return Status(s.code(), s.message() + "; nothing was measured and nothing is kept");
    }
    return Status(s.code(),
                  fmt::format("{}; {} of {} points are kept in {} (continue with --resume)", s.message(),
                              journal_->points().size(), summary_.steps_total, journal_->path()));
  };
  for (int step = first; step < summary_.steps_total; ++step) {
    if (options_.max_new_points > 0 && new_points >= options_.max_new_points) break;
    if (options_.cancel && options_.cancel->load()) break;
    const std::int32_t m = order_[step];
    auto measured = MeasurePointWithRetries(m, step);
    if (!measured.ok()) return stopped(measured.status());
    JournalPoint jp;
    jp.step = static_cast<std::uint32_t>(step);
    jp.measurement = static_cast<std::uint32_t>(m);
    jp.repeat = static_cast<std::uint32_t>(step / plan_.steps_per_repeat());
    jp.photons = measured->photons;
    jp.counts = std::move(measured->counts);
    // Durable before the next point starts: its raw records first, then the journal entry.
    if (raw_) {
      if (Status s = raw_->Append(point_records_); !s.ok()) return stopped(s);
      jp.raw_records = raw_->records_written();
    }
    if (Status s = journal_->Append(jp); !s.ok()) return stopped(s);
    summary_.photons += jp.photons;
    ++new_points;
    if (progress) {
      ScanProgress p;
      p.steps_done = step + 1;
      p.steps_total = summary_.steps_total;
      p.elapsed_s = clock_.NowSeconds() - start;
      p.count_rate_hz = measured->seconds > 0 ? jp.photons / measured->seconds : 0.0;
      progress(p);
    }
  }
  summary_.steps_done = static_cast<int>(journal_->points().size());
  if (raw_) UMBRA_RETURN_IF_ERROR(raw_->Close());
  if (summary_.steps_done == summary_.steps_total) UMBRA_RETURN_IF_ERROR(Finish());
  summary_.seconds = clock_.NowSeconds() - start;
  return summary_;
}

Status Session::Finish() {
  UMBRA_ASSIGN_OR_RETURN(Capture capture,
                         CaptureFromJournal(journal_->path(), plan_, options_.time_includes_wall_legs));
  capture.provenance["acquisition"] = {{"scanner", scanner_.Describe()},
                                       {"tagger", tagger_.Describe()},
                                       {"record_type", tttr::RecordTypeHex(format_.code)},
                                       {"points_resumed", summary_.steps_resumed},
                                       {"retries", summary_.retries},
                                       {"faults", summary_.faults}};
  if (plan_.mode != ScanMode::kConfocal)
    capture.provenance["acquisition"]["detection_scanner"] = options_.detection_scanner->Describe();
  for (auto it = options_.provenance.begin(); it != options_.provenance.end(); ++it)
    capture.provenance[it.key()] = it.value();
  if (Status s = WriteCapture(capture, options_.out_path); !s.ok())
    return Status(s.code(),
                  fmt::format("{}; the scan is kept in {} (rerun with --resume to write the capture "
                              "again)",
                              s.message(), journal_->path()));
  // The journal goes only once the capture reads back from disk with every count it holds.
  auto written = ReadCapture(options_.out_path);
  if (!written.ok() || written->raw_counts != capture.raw_counts)
    return IoError(fmt::format(
        "{}: the capture written does not read back{}; the scan is kept in {} (rerun "
        "with --resume to write it again)",
        options_.out_path, written.ok() ? " with the same counts" : ": " + written.status().message(),
        journal_->path()));
  std::error_code ec;
  std::filesystem::remove(journal_->path(), ec);
  summary_.complete = true;
  return Status::Ok();
}

}  // namespace

Status ScanSessionOptions::Validate() const {
  if (out_path.empty()) return InvalidArgumentError("acquire: no output path");
  if (faults.max_retries < 0) return InvalidArgumentError("acquire: max_retries must be >= 0");
  if (!(sync_timeout_s > 0)) return InvalidArgumentError("acquire: sync_timeout_s must be positive");
  if (!(poll_interval_s > 0)) return InvalidArgumentError("acquire: poll_interval_s must be positive");
  if (marker_channel < 1 || marker_channel > 4)
    return InvalidArgumentError("acquire: marker channel must be 1..4");
  UMBRA_RETURN_IF_ERROR(CheckOutputPaths(
      {}, {{out_path, "--out"}, {ptu_path, "--ptu"}, {journal(), resume ? "the journal" : "--journal"}}));
  return Status::Ok();
}

std::string ScanSessionSummary::BriefReport() const {
  return fmt::format("{} of {} points ({} resumed), {} photons, {} retries, {:.3g} s{}", steps_done,
                     steps_total, steps_resumed, photons, retries, seconds, complete ? "" : " (incomplete)");
}

Result<ScanSessionSummary> RunScanSession(drivers::GalvoScanner& scanner, drivers::TimeTagger& tagger,
                                          const ScanPlan& plan, const ScanSessionOptions& options,
                                          drivers::Clock& clock, const ProgressCallback& progress) {
  Session session(scanner, tagger, plan, options, clock);
  return session.Run(progress);
}

Result<Capture> CaptureFromJournal(const std::string& journal_path, const ScanPlan& plan,
                                   bool time_includes_wall_legs) {
  nlohmann::json header;
  UMBRA_ASSIGN_OR_RETURN(const std::vector<JournalPoint> points,
                         PointJournal::ReadPoints(journal_path, &header));
  if (header != JournalHeader(plan))
    return InvalidArgumentError(journal_path + ": the journal belongs to a different scan plan");
  UMBRA_ASSIGN_OR_RETURN(ScanGeometry geometry, ScanPlanGeometry(plan));
  TimeAxis time;
  time.bins = plan.bins;
  time.bin_width_s = PicosecondsToSeconds(plan.bin_width_ps);
  time.start_s = PicosecondsToSeconds(plan.window_start_ps);
  time.includes_wall_legs = time_includes_wall_legs;
  Capture capture = Capture::Zeros(std::move(geometry), time);
  capture.raw_counts.assign(capture.histograms.size(), 0);
  std::vector<bool> measured(capture.num_measurements(), false);
  for (const JournalPoint& p : points) {
    if (p.counts.size() != static_cast<size_t>(plan.bins) ||
        p.measurement >= static_cast<std::uint32_t>(capture.num_measurements()))
      return FormatError(fmt::format("{}: point {} does not fit the plan", journal_path, p.step));
    std::uint32_t* dst = capture.raw_counts.data() + static_cast<size_t>(p.measurement) * plan.bins;
    for (int b = 0; b < plan.bins; ++b) dst[b] += p.counts[b];
    measured[p.measurement] = true;
  }
  capture.HistogramsFromRawCounts();
  const std::vector<std::int32_t> order = MeasurementOrder(plan);
  capture.acquisition_order.assign(order.begin(), order.begin() + plan.steps_per_repeat());
  nlohmann::json missing = nlohmann::json::array();
  for (size_t m = 0; m < measured.size(); ++m)
    if (!measured[m]) missing.push_back(m);
  capture.provenance["plan"] = plan.ToJson();
  capture.provenance["points_measured"] = points.size();
  if (!missing.empty()) capture.provenance["missing_measurements"] = missing;
  return capture;
}

}  // namespace umbra::acquisition
