// PHU histogram files (PicoQuant unified histogram format, magic "PQHISTO"): the tagged header names
// each curve's bin count, bin width and the byte offset of its uint32 counts (PHU/C/phudemo.cc).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "acquisition/ptu_header.h"
#include "core/status.h"

namespace umbra::acquisition {

struct PhuCurve {
  int index = 0;
  double resolution_s = 0.0;  // HistResDscr_MDescResolution(i): bin width
  std::vector<std::uint32_t> counts;
};

struct PhuFile {
  TaggedHeader header;
  std::vector<PhuCurve> curves;
};

struct PhuLimits {
  std::uint64_t max_curves = 4096;
  std::uint64_t max_bins = 1 << 24;  // per curve
};

Result<PhuFile> ReadPhu(const std::string& path, const PhuLimits& limits = {});
Result<PhuFile> ParsePhu(const ByteSource& source, const std::string& file, const PhuLimits& limits = {});

// Writes a PHU file with `curves` (tests, exports); `header` may carry extra tags.
Status WritePhu(const std::string& path, TaggedHeader header, const std::vector<PhuCurve>& curves);

}  // namespace umbra::acquisition
