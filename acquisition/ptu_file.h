// PTU photon-stream files: the header values needed to decode the records, a streaming reader with a
// bounded buffer (any file size), and a writer whose files PicoQuant's demo readers (ptudemo.cc,
// Read_PTU.py) accept.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "acquisition/ptu_header.h"
#include "core/status.h"
#include "core/tttr/record_format.h"

namespace umbra::acquisition {

// Tag names (apx_tagdictionary.html).
inline constexpr const char* kTagRecordType = "TTResultFormat_TTTRRecType";
inline constexpr const char* kTagBitsPerRecord = "TTResultFormat_BitsPerRecord";
inline constexpr const char* kTagNumRecords = "TTResult_NumberOfRecords";
inline constexpr const char* kTagResolution = "MeasDesc_Resolution";
inline constexpr const char* kTagGlobalResolution = "MeasDesc_GlobalResolution";
inline constexpr const char* kTagSyncRate = "TTResult_SyncRate";
inline constexpr const char* kTagMeasurementMode = "Measurement_Mode";

struct PtuInfo {
  std::string path;
  TaggedHeader header;
  tttr::RecordFormat format;
  std::uint64_t num_records = 0;
  // T2: seconds per timetag unit; T3: the sync period (seconds per nsync).
  double global_resolution_s = 0.0;
  // T3: seconds per dtime unit. T2: MeasDesc_Resolution where present, else the global resolution.
  double resolution_s = 0.0;
  double sync_rate_hz = 0.0;  // TTResult_SyncRate (0 when absent)
  std::uint64_t data_offset = 0;
  std::uint64_t file_size = 0;

  bool is_t3() const { return format.is_t3(); }
  std::uint64_t record_offset(std::uint64_t record) const { return data_offset + 4 * record; }
};

// Reads and checks the header of a PTU held by `source`: magic, known record type, 32-bit records,
// resolutions, and that the record count matches the bytes that follow the header.
Result<PtuInfo> ReadPtuInfo(const ByteSource& source, const std::string& file,
                            const HeaderLimits& limits = {});

// Streams the records of a PTU file through a caller's buffer.
class PtuReader {
 public:
  static Result<std::unique_ptr<PtuReader>> Open(const std::string& path, const HeaderLimits& limits = {});
  ~PtuReader();
  PtuReader(const PtuReader&) = delete;
  PtuReader& operator=(const PtuReader&) = delete;

  const PtuInfo& info() const { return info_; }
  // Fills up to out.size() records; returns how many (0 at the end).
  Result<size_t> Read(std::span<std::uint32_t> out);
  std::uint64_t next_record() const { return next_record_; }
  // Back to the first record.
  Status Rewind();

 private:
  PtuReader() = default;
  int fd_ = -1;
  PtuInfo info_;
  std::uint64_t next_record_ = 0;
};

// A header with the tags a PTU needs (record type, bits per record, resolutions, sync rate, measurement
// mode, creator) for records of `format`.
TaggedHeader MakePtuHeader(const tttr::RecordFormat& format, double global_resolution_s, double resolution_s,
                           double sync_rate_hz);

// Writes a PTU file: header, then records appended in chunks; Close() sets TTResult_NumberOfRecords and
// fsyncs. Two kinds:
// - Create: written beside `path` and renamed over it on Close(); destroyed without Close(), nothing is left
//   behind (`umbra convert`, tests).
// - CreateCheckpointed / ResumeCheckpointed: a scan's raw output, written at `path` from the start; every
//   Append leaves a complete file (records written, the record count patched, one fsync), so a killed
//   scan keeps every appended point's records and --resume continues the same file (a kill between the
//   write and the patch leaves records after the count, which ResumeCheckpointed cuts off).
class PtuWriter {
 public:
  static Result<std::unique_ptr<PtuWriter>> Create(const std::string& path, TaggedHeader header);
  // `path` must not exist.
  static Result<std::unique_ptr<PtuWriter>> CreateCheckpointed(const std::string& path, TaggedHeader header);
  // Reopens a checkpointed file after its first `keep_records` records (records after them, of a point the
  // scan did not finish, are cut off). The file must hold records of type `record_type`.
  static Result<std::unique_ptr<PtuWriter>> ResumeCheckpointed(const std::string& path,
                                                               std::uint64_t keep_records,
                                                               std::uint32_t record_type);
  ~PtuWriter();
  PtuWriter(const PtuWriter&) = delete;
  PtuWriter& operator=(const PtuWriter&) = delete;

  Status Append(std::span<const std::uint32_t> records);
  Status Close();
  std::uint64_t records_written() const { return records_; }

 private:
  PtuWriter() = default;
  Status PatchRecordCount();      // writes records_ into the header and fsyncs
  std::string path_, temp_path_;  // temp_path_ empty: checkpointed, written in place
  int fd_ = -1;
  std::uint64_t count_value_offset_ = 0;  // where TTResult_NumberOfRecords's value lives
  std::uint64_t records_ = 0;
};

// The whole file in one call.
Status WritePtuFile(const std::string& path, const TaggedHeader& header,
                    std::span<const std::uint32_t> records);

// True when the file starts with PicoQuant's "PQTTTR" magic (a T2/T3 photon stream; `umbra info`/`convert`).
bool IsPtuFile(const std::string& path);

}  // namespace umbra::acquisition
