// Internal to core: one reader per foreign capture format and the native tal-layout reader/writer, used by
// capture_io.cpp's format detection. Not part of the public API (include core/capture_io.h instead).
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include "core/capture.h"
#include "core/capture_io.h"
#include "core/internal/hdf5_file.h"
#include "core/status.h"

namespace umbra::internal {

// Native / tal layout (tal_io.cpp).
Result<Capture> ReadTalCapture(const h5::File& file);
// tal_only: tal's datasets alone (WriteCaptureOptions::tal_only), else with Umbra's root attributes.
Status WriteTalCapture(const Capture& c, h5::File& file, bool tal_only);

// Zaragoza NLOS dataset HDF5 (zaragoza_io.cpp).
Result<Capture> ReadZaragozaCapture(const h5::File& file);

// O'Toole et al. 2018 LCT .mat, v5 or v7.3 (lct_io.cpp).
Result<Capture> ReadLctCapture(const std::string& path, const CaptureReadOptions& options);

// Phasor-field .mat (Liu et al. 2019) with struct `dataset` (phasor_io.cpp).
Result<Capture> ReadPhasorCapture(const std::string& path, const CaptureReadOptions& options);

// The raw galvo non-confocal capture folder (galvo_io.cpp); `folder` holds data_tuan.mat and its siblings.
Result<Capture> ReadGalvoCapture(const std::string& folder, const std::string& counts_file,
                                 const CaptureReadOptions& options);

// Shared helpers.
// Calls f(r, c) for every r < rows, c < cols in 64 x 64 tiles: the loop of a cache-friendly transpose
// (the time-first arrays on disk against the measurement-major histograms in memory).
template <typename F>
void ForEachTiled(size_t rows, size_t cols, F&& f) {
  constexpr size_t kTile = 64;
  for (size_t r0 = 0; r0 < rows; r0 += kTile)
    for (size_t c0 = 0; c0 < cols; c0 += kTile)
      for (size_t r = r0; r < std::min(rows, r0 + kTile); ++r)
        for (size_t c = c0; c < std::min(cols, c0 + kTile); ++c) f(r, c);
}

// `in` read as rows x cols (row-major), returned as cols x rows.
template <typename T>
std::vector<T> Transposed(const std::vector<T>& in, size_t rows, size_t cols) {
  std::vector<T> out(in.size());
  ForEachTiled(rows, cols, [&](size_t r, size_t c) { out[c * rows + r] = in[r * cols + c]; });
  return out;
}
// Time-first (T, M) arrays on disk <-> measurement-major (m * bins + t) in memory.
template <typename T>
std::vector<T> TimeFirst(const std::vector<T>& measurement_major, size_t measurements, size_t bins) {
  return Transposed(measurement_major, measurements, bins);
}
template <typename T>
std::vector<T> MeasurementMajor(const std::vector<T>& time_first, size_t measurements, size_t bins) {
  return Transposed(time_first, bins, measurements);
}

// Raw counts from integer-valued numbers: sets c.raw_counts when every value is a non-negative integer
// below 2^32 (histograms are then their float copies); otherwise only the float histograms.
void SetCountsOrHistograms(Capture& c, const std::vector<double>& measurement_major);

}  // namespace umbra::internal
