// Umbra's part of the native capture file beyond tal's datasets (docs/formats.md): format 2 keeps it in
// attributes of the root group, which tal's reader never looks at; format 1 (before 0.x) in a /umbra group,
// which tal's reader refuses but Umbra still reads.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/capture.h"
#include "core/internal/hdf5_file.h"
#include "core/status.h"

namespace umbra::internal {

struct UmbraMetadata {
  std::optional<ScanLayout> layout;
  std::optional<GridSize> laser_grid, sensor_grid;
  std::optional<double> bin_width_s, start_s;  // the exact seconds of the time axis
  std::vector<std::uint32_t> raw_counts;       // time-first in H's shape, where they are not H itself
  std::optional<SensorModel> sensor_model;
  nlohmann::json provenance = nlohmann::json::object();
  std::vector<std::int32_t> acquisition_order;
  std::map<std::string, AuxiliaryArray> auxiliary;
};

// The root attribute holding format 2's JSON part.
inline constexpr const char* kUmbraAttribute = "umbra";
inline constexpr int kNativeFormatVersion = 2;

// Format 2 (HasAttribute("/", kUmbraAttribute)) and format 1 (IsGroup("umbra")); `h_shape` is H's shape,
// which the raw counts must have.
Result<UmbraMetadata> ReadUmbraAttributes(const h5::File& f, const std::vector<hsize_t>& h_shape);
Result<UmbraMetadata> ReadLegacyUmbraGroup(const h5::File& f, const std::vector<hsize_t>& h_shape);
// Writes `c`'s part as format 2; `raw_counts_apart`: the raw counts differ from the histograms in H.
Status WriteUmbraAttributes(const Capture& c, const std::vector<hsize_t>& h_shape, bool raw_counts_apart,
                            h5::File& f);

// Shared by both formats.
Result<ScanLayout> LayoutFromName(const h5::File& f, const std::string& where, const std::string& name);
// Integers within 0..2^32-1 as counts; `where` names them in the error.
Result<std::vector<std::uint32_t>> CountsFromIntegers(const h5::File& f, const std::string& where,
                                                      const std::vector<std::int64_t>& values);

}  // namespace umbra::internal
