// The acquisition session: runs a scan plan on a galvo scanner and a time tagger, point by point
// (move -> settle -> marker -> integrate -> next), histogramming the records on the fly. Nothing is lost:
// every finished point is made durable in a PointJournal before the next one starts, `resume` continues
// an interrupted scan from the last finished point, and device faults stop the scan with a clear message
// (or are retried, per FaultPolicy) with every finished point kept.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "acquisition/scan_plan.h"
#include "core/capture.h"
#include "core/status.h"
#include "drivers/clock.h"
#include "drivers/galvo_scanner.h"
#include "drivers/time_tagger.h"

namespace umbra::acquisition {

struct FaultPolicy {
  // Attempts per point after a transient fault (serial timeout or garbage, galvo error reply, FIFO
  // overflow); the point's partial data is discarded and the point is measured again.
  int max_retries = 2;
  double retry_delay_s = 0.05;
};

struct ScanSessionOptions {
  std::string out_path;      // the native HDF5 capture written at the end
  std::string journal_path;  // default: out_path + ".journal"
  std::string ptu_path;  // optional: the raw records as a PTU file, durable per point, continued on resume
  bool resume = false;
  FaultPolicy faults;
  // No record and no sync for this long while integrating means the laser sync is lost.
  double sync_timeout_s = 1.0;
  double poll_interval_s = 0.002;  // wait between FIFO reads that returned nothing
  int marker_channel = 1;
  // Whether dtime 0 is the laser sync, so that the laser->wall and wall->sensor legs are in the time axis
  // (hardware), or the moment light leaves the wall (the simulated tagger's rectified stream).
  bool time_includes_wall_legs = true;
  // Stop after this many new points (0: the whole plan); for tests and partial runs.
  int max_new_points = 0;
  // Set (e.g. by a SIGINT handler) to stop cleanly after the point in progress; the journal keeps the rest.
  const std::atomic<bool>* cancel = nullptr;
  // Non-confocal plans: the galvo that points the SPAD at each measurement's sensor point while the scanner
  // points the laser at its laser point (not owned; required for non-confocal, unused for confocal).
  drivers::GalvoScanner* detection_scanner = nullptr;
  nlohmann::json provenance = nlohmann::json::object();  // added to the capture's provenance
  Status Validate() const;
  std::string journal() const { return journal_path.empty() ? out_path + ".journal" : journal_path; }
};

struct ScanProgress {
  int steps_done = 0;
  int steps_total = 0;
  double elapsed_s = 0;
  double count_rate_hz = 0;  // detected photons per second of the last point
};

struct ScanSessionSummary {
  int steps_total = 0;
  int steps_done = 0;     // finished points, including those resumed from the journal
  int steps_resumed = 0;  // points taken from the journal
  std::uint64_t photons = 0;
  int retries = 0;
  std::vector<std::string> faults;  // every fault met, retried or not
  double seconds = 0;
  bool complete = false;  // the whole plan is done and the capture was written
  std::string BriefReport() const;
};

using ProgressCallback = std::function<void(const ScanProgress&)>;

// Runs (or resumes) the scan. The tagger must be in T3 mode. A non-confocal plan needs
// options.detection_scanner; both mirrors settle before each point's integration starts. On success with the
// whole plan done, the capture is written to options.out_path and the journal removed. On a fault that is not
// retried (or retried too often) the error names the device and the problem; the journal keeps every finished
// point.
Result<ScanSessionSummary> RunScanSession(drivers::GalvoScanner& scanner, drivers::TimeTagger& tagger,
                                          const ScanPlan& plan, const ScanSessionOptions& options,
                                          drivers::Clock& clock, const ProgressCallback& progress = {});

// The capture a finished (or partial) journal holds: raw counts summed over repeats, geometry and time
// axis from the plan. Unmeasured points are zero and listed in provenance.missing_measurements.
Result<Capture> CaptureFromJournal(const std::string& journal_path, const ScanPlan& plan,
                                   bool time_includes_wall_legs);

}  // namespace umbra::acquisition
