// Reading any supported capture format and writing the native one (DESIGN.md section 3, docs/formats.md).
#pragma once

#include <string>
#include <vector>

#include "core/capture.h"
#include "core/status.h"

namespace umbra {

struct CaptureReadOptions {
  double bin_width_ps = 0;  // 0: the format's own or default (LCT: 4 ps)
  std::string length_unit;  // "", "m", "cm": phasor .mat units, "" = detect
  Status Validate() const;
};

// Detects the format from the content:
//  - native / tal HDF5 (dataset `H`),
//  - Zaragoza NLOS dataset HDF5 (`data`, `cameraGridPositions`, `deltaT`, ...),
//  - O'Toole LCT .mat (`rect_data`, `width`), MATLAB v5 (libmatio) or v7.3 (HDF5),
//  - phasor-field .mat (struct `dataset` with `data`, `t`, `deltat`, `t0`, `laserPos`, `cameraPos`, ...),
//  - the raw galvo non-confocal capture: `path` is its folder or its data_tuan.mat (siblings are read).
Result<Capture> ReadCapture(const std::string& path, const CaptureReadOptions& options = {});

// The format ReadCapture would read `path` as: "native" (tal layout written by Umbra), "tal", "zaragoza",
// "lct_mat", "phasor_mat" or "galvo_nonconfocal"; an error names the file when it is none of them.
Result<std::string> DetectCaptureFormat(const std::string& path);

// Every file ReadCapture(path) may read: `path` itself, or all files of a galvo capture's folder (when
// `path` is that folder or one of its files). For the "no output may be an input" check.
std::vector<std::string> CaptureInputFiles(const std::string& path);

// Writes the native file: tal's datasets only (tal's reader opens it) with Umbra's own data in root-group
// attributes; H once, chunked and compressed; atomic. Round trips are bit-exact.
Status WriteCapture(const Capture& c, const std::string& path);

struct WriteCaptureOptions {
  // tal's datasets without Umbra's attributes (a file as tal itself writes it). `H` holds the exact integer
  // counts when the capture has raw counts equal to its histograms, else the float32 histograms. Dropped: the
  // raw counts when they differ from the histograms, the sensor model, provenance, acquisition order,
  // auxiliary arrays and the exact seconds of the time axis (read back from tal's metres); the layout is what
  // tal's rules infer (docs/formats.md).
  bool tal_only = false;
};
Status WriteCapture(const Capture& c, const std::string& path, const WriteCaptureOptions& options);

// O'Toole et al. 2018's LCT .mat, as ReadCapture reads it (lct_mat): `rect_data` [N1][N2][T] (uint32 exact
// counts, else double histograms; zlib-compressed MATLAB v5) and `width`. Only what the format can say fits:
// a confocal square planar grid on z = 0 centred on the origin, a time axis from 0 without the wall legs;
// the bin width is not in it (readers take 4 ps; `--bin-width-ps` otherwise), nor anything else. Atomic.
Status WriteLctMat(const Capture& c, const std::string& path);

}  // namespace umbra
