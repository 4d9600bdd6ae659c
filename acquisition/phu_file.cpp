#include "acquisition/phu_file.h"

#include <unistd.h>

#include <fmt/format.h>
#include <cstring>

#include "acquisition/internal/file_byte_source.h"
#include "core/atomic_file.h"

namespace umbra::acquisition {
namespace {

constexpr const char* kNumCurves = "HistoResult_NumberOfCurves";
constexpr const char* kDataOffset = "HistResDscr_DataOffset";
constexpr const char* kBins = "HistResDscr_HistogramBins";
constexpr const char* kResolution = "HistResDscr_MDescResolution";

}  // namespace

Result<PhuFile> ParsePhu(const ByteSource& source, const std::string& file, const PhuLimits& limits) {
  PhuFile phu;
  UMBRA_ASSIGN_OR_RETURN(phu.header, ParseTaggedHeader(source, file));
  if (phu.header.magic != kPhuMagic) {
    return FormatError(
        fmt::format("{}: byte 0: magic \"{}\": not a PHU histogram file", file, phu.header.magic));
  }
  UMBRA_ASSIGN_OR_RETURN(const std::int64_t n, phu.header.GetInt(file, kNumCurves));
  if (n < 0 || static_cast<std::uint64_t>(n) > limits.max_curves) {
    return FieldError(file, kNumCurves, fmt::format("{} is out of range 0..{}", n, limits.max_curves));
  }
  for (int i = 0; i < n; ++i) {
    PhuCurve curve;
    curve.index = i;
    UMBRA_ASSIGN_OR_RETURN(const std::int64_t offset, phu.header.GetInt(file, kDataOffset, i));
    UMBRA_ASSIGN_OR_RETURN(const std::int64_t bins, phu.header.GetInt(file, kBins, i));
    UMBRA_ASSIGN_OR_RETURN(curve.resolution_s, phu.header.GetFloat(file, kResolution, i));
    const std::string field = fmt::format("{}({})", kBins, i);
    if (bins < 0 || static_cast<std::uint64_t>(bins) > limits.max_bins) {
      return FieldError(file, field, fmt::format("{} bins is out of range 0..{}", bins, limits.max_bins));
    }
    const auto bytes = static_cast<std::uint64_t>(bins) * 4;
    if (offset < 0 || static_cast<std::uint64_t>(offset) > source.size() ||
        bytes > source.size() - static_cast<std::uint64_t>(offset)) {
      return FormatError(
          fmt::format("{}: byte {}: curve {} ({} bins) runs past the end of the file ({} bytes)", file,
                      offset, i, bins, source.size()));
    }
    curve.counts.resize(static_cast<size_t>(bins));
    if (bins > 0)
      UMBRA_RETURN_IF_ERROR(source.Read(static_cast<std::uint64_t>(offset), bytes, curve.counts.data()));
    phu.curves.push_back(std::move(curve));
  }
  return phu;
}

Result<PhuFile> ReadPhu(const std::string& path, const PhuLimits& limits) {
  UMBRA_ASSIGN_OR_RETURN(const auto opened, OpenForReading(path));
  const FileByteSource source(opened.first, opened.second, path);
  Result<PhuFile> result = ParsePhu(source, path, limits);
  ::close(opened.first);
  return result;
}

Status WritePhu(const std::string& path, TaggedHeader header, const std::vector<PhuCurve>& curves) {
  header.magic = kPhuMagic;
  header.Set(Tag::Int(kNumCurves, static_cast<std::int64_t>(curves.size())));
  for (size_t i = 0; i < curves.size(); ++i) {
    const auto idx = static_cast<std::int32_t>(i);
    header.Set(Tag::Int(kBins, static_cast<std::int64_t>(curves[i].counts.size()), idx));
    header.Set(Tag::Float(kResolution, curves[i].resolution_s, idx));
    header.Set(Tag::Int(kDataOffset, 0, idx));
  }
  // Offsets depend on the header's size, which does not depend on the offsets' values.
  UMBRA_ASSIGN_OR_RETURN(std::string bytes, SerializeTaggedHeader(header));
  std::uint64_t offset = bytes.size();
  for (size_t i = 0; i < curves.size(); ++i) {
    header.Set(Tag::Int(kDataOffset, static_cast<std::int64_t>(offset), static_cast<std::int32_t>(i)));
    offset += curves[i].counts.size() * 4;
  }
  UMBRA_ASSIGN_OR_RETURN(bytes, SerializeTaggedHeader(header));
  for (const PhuCurve& c : curves) {
    bytes.append(reinterpret_cast<const char*>(c.counts.data()), c.counts.size() * 4);
  }
  return WriteBytesAtomically(path, bytes);
}

}  // namespace umbra::acquisition
