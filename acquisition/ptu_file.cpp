#include "acquisition/ptu_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "acquisition/internal/file_byte_source.h"
#include "core/file_head.h"
#include "core/version.h"

namespace umbra::acquisition {
namespace {

Status At(const std::string& file, std::uint64_t offset, const std::string& problem) {
  return FormatError(fmt::format("{}: byte {}: {}", file, offset, problem));
}

Status WriteAll(int fd, const void* data, size_t n, const std::string& path) {
  const auto* p = static_cast<const char*>(data);
  while (n > 0) {
    const ssize_t put = ::write(fd, p, n);
    if (put < 0 && errno == EINTR) continue;
    if (put < 0) return IoError(fmt::format("{}: write failed: {}", path, std::strerror(errno)));
    p += put;
    n -= static_cast<size_t>(put);
  }
  return Status::Ok();
}

}  // namespace

Result<PtuInfo> ReadPtuInfo(const ByteSource& source, const std::string& file, const HeaderLimits& limits) {
  PtuInfo info;
  info.path = file;
  info.file_size = source.size();
  UMBRA_ASSIGN_OR_RETURN(info.header, ParseTaggedHeader(source, file, limits));
  const TaggedHeader& h = info.header;
  if (h.magic != kPtuMagic)
    return At(file, 0, fmt::format("magic \"{}\": a PHU histogram file, not a PTU", h.magic));
  info.data_offset = h.data_offset;

  const Tag* type_tag = h.Find(kTagRecordType);
  if (type_tag == nullptr || type_tag->type != TagType::kInt8) {
    return FieldError(file, kTagRecordType, "missing, or not an Int8 tag");
  }
  const auto code = static_cast<std::uint32_t>(type_tag->int_value);
  const auto format = tttr::FindRecordFormat(code);
  if (type_tag->int_value < 0 || type_tag->int_value > 0xFFFFFFFF || !format) {
    return At(file, type_tag->offset,
              fmt::format("unknown TTTR record type 0x{:x} in {}", type_tag->int_value, kTagRecordType));
  }
  info.format = *format;
  if (const Tag* bits = h.Find(kTagBitsPerRecord); bits != nullptr && bits->int_value != 32) {
    return At(file, bits->offset,
              fmt::format("{} = {}: only 32-bit records are defined", kTagBitsPerRecord, bits->int_value));
  }

  UMBRA_ASSIGN_OR_RETURN(info.global_resolution_s, h.GetFloat(file, kTagGlobalResolution));
  if (!(info.global_resolution_s > 0) || !std::isfinite(info.global_resolution_s)) {
    return FieldError(file, kTagGlobalResolution,
                      fmt::format("must be positive, got {}", info.global_resolution_s));
  }
  if (const Tag* res = h.Find(kTagResolution); res != nullptr && res->type == TagType::kFloat8) {
    info.resolution_s = res->float_value;
  } else if (info.is_t3()) {
    return FieldError(file, kTagResolution, "missing (a T3 file needs the dtime resolution)");
  } else {
    info.resolution_s = info.global_resolution_s;
  }
  if (!(info.resolution_s > 0) || !std::isfinite(info.resolution_s)) {
    return FieldError(file, kTagResolution, fmt::format("must be positive, got {}", info.resolution_s));
  }
  if (const Tag* rate = h.Find(kTagSyncRate); rate != nullptr && rate->type == TagType::kInt8) {
    info.sync_rate_hz = static_cast<double>(rate->int_value);
  }

  const Tag* count_tag = h.Find(kTagNumRecords);
  if (count_tag == nullptr || count_tag->type != TagType::kInt8) {
    return FieldError(file, kTagNumRecords, "missing, or not an Int8 tag");
  }
  if (count_tag->int_value < 0) {
    return At(file, count_tag->offset,
              fmt::format("{} = {} is negative", kTagNumRecords, count_tag->int_value));
  }
  info.num_records = static_cast<std::uint64_t>(count_tag->int_value);
  const std::uint64_t data_bytes = info.file_size - info.data_offset;
  const std::uint64_t whole = data_bytes / 4;
  if (data_bytes % 4 != 0 && whole < info.num_records) {
    return At(file, info.data_offset + 4 * whole,
              fmt::format("truncated file: record {} is cut off ({} of 4 bytes); the header says {} records",
                          whole, data_bytes % 4, info.num_records));
  }
  if (whole < info.num_records) {
    return At(
        file, info.file_size,
        fmt::format("truncated file: the header says {} records (ending at byte {}) but the file holds {}",
                    info.num_records, info.data_offset + 4 * info.num_records, whole));
  }
  if (data_bytes != 4 * info.num_records) {
    return At(file, info.data_offset + 4 * info.num_records,
              fmt::format(
                  "the header says {} records but {} more bytes follow the last one (the record count "
                  "in {} is wrong; the raw output of an interrupted `umbra acquire`? --resume completes it)",
                  info.num_records, data_bytes - 4 * info.num_records, kTagNumRecords));
  }
  return info;
}

Result<std::unique_ptr<PtuReader>> PtuReader::Open(const std::string& path, const HeaderLimits& limits) {
  UMBRA_ASSIGN_OR_RETURN(const auto opened, OpenForReading(path));
  std::unique_ptr<PtuReader> reader(new PtuReader());
  reader->fd_ = opened.first;
  const FileByteSource source(opened.first, opened.second, path);
  UMBRA_ASSIGN_OR_RETURN(reader->info_, ReadPtuInfo(source, path, limits));
  UMBRA_RETURN_IF_ERROR(reader->Rewind());
  return reader;
}

PtuReader::~PtuReader() {
  if (fd_ >= 0) ::close(fd_);
}

Status PtuReader::Rewind() {
  next_record_ = 0;
  if (::lseek(fd_, static_cast<off_t>(info_.data_offset), SEEK_SET) < 0) {
    return IoError(fmt::format("{}: seek failed: {}", info_.path, std::strerror(errno)));
  }
  return Status::Ok();
}

Result<size_t> PtuReader::Read(std::span<std::uint32_t> out) {
  const std::uint64_t left = info_.num_records - next_record_;
  const size_t want = static_cast<size_t>(std::min<std::uint64_t>(left, out.size()));
  auto* p = reinterpret_cast<char*>(out.data());
  size_t bytes = want * 4;
  while (bytes > 0) {
    const ssize_t got = ::read(fd_, p, bytes);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) {
      return IoError(fmt::format("{}: byte {}: read failed: {}", info_.path,
                                 info_.record_offset(next_record_), std::strerror(errno)));
    }
    if (got == 0) return At(info_.path, info_.record_offset(next_record_), "file shrank while being read");
    p += got;
    bytes -= static_cast<size_t>(got);
  }
  next_record_ += want;
  return want;
}

TaggedHeader MakePtuHeader(const tttr::RecordFormat& format, double global_resolution_s, double resolution_s,
                           double sync_rate_hz) {
  TaggedHeader h;
  h.magic = kPtuMagic;
  h.version = "1.0.00";
  const double now_s =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  h.tags = {
      Tag::AnsiString("File_Comment", "written by Umbra"),
      Tag::DateTime("File_CreatingTime", UnixSecondsToTDateTime(now_s)),
      Tag::AnsiString("CreatorSW_Name", "Umbra"),
      Tag::AnsiString("CreatorSW_Version", UmbraVersion()),
      Tag::Int(kTagMeasurementMode, format.is_t3() ? 3 : 2),
      Tag::Int("Measurement_SubMode", 0),
      Tag::Float(kTagResolution, resolution_s),
      Tag::Float(kTagGlobalResolution, global_resolution_s),
      Tag::Int(kTagSyncRate, static_cast<std::int64_t>(std::llround(sync_rate_hz))),
      Tag::Int(kTagRecordType, format.code),
      Tag::Int(kTagBitsPerRecord, 32),
  };
  return h;
}

namespace {

// The header bytes of a new file, with the record count as the last tag (so it can be patched in place),
// and where that count's value sits.
Result<std::pair<std::string, std::uint64_t>> NewFileHeader(const std::string& path, TaggedHeader header) {
  if (header.magic != kPtuMagic)
    return InvalidArgumentError(fmt::format("{}: a PTU header needs magic PQTTTR", path));
  const Tag* type = header.Find(kTagRecordType);
  if (type == nullptr || !tttr::FindRecordFormat(static_cast<std::uint32_t>(type->int_value))) {
    return InvalidArgumentError(fmt::format("{}: header has no known {}", path, kTagRecordType));
  }
  std::erase_if(header.tags, [](const Tag& t) { return t.ident == kTagNumRecords; });
  header.tags.push_back(Tag::Int(kTagNumRecords, 0));
  UMBRA_ASSIGN_OR_RETURN(std::string bytes, SerializeTaggedHeader(header));
  const std::uint64_t count_offset = bytes.size() - 48 /* Header_End */ - 8 /* the value of the count tag */;
  return std::make_pair(std::move(bytes), count_offset);
}

// A tag is a 32-byte identifier, an int32 index and a uint32 type, then its 8-byte value.
constexpr std::uint64_t kTagValueOffset = 40;

}  // namespace

Result<std::unique_ptr<PtuWriter>> PtuWriter::Create(const std::string& path, TaggedHeader header) {
  UMBRA_ASSIGN_OR_RETURN(const auto bytes, NewFileHeader(path, std::move(header)));
  std::unique_ptr<PtuWriter> w(new PtuWriter());
  w->path_ = path;
  const std::filesystem::path p(path);
  w->temp_path_ = (p.parent_path() / fmt::format(".{}.tmp-{}", p.filename().string(), ::getpid())).string();
  w->fd_ = ::open(w->temp_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (w->fd_ < 0) return IoError(fmt::format("{}: cannot create: {}", path, std::strerror(errno)));
  w->count_value_offset_ = bytes.second;
  UMBRA_RETURN_IF_ERROR(WriteAll(w->fd_, bytes.first.data(), bytes.first.size(), path));
  return w;
}

Result<std::unique_ptr<PtuWriter>> PtuWriter::CreateCheckpointed(const std::string& path,
                                                                 TaggedHeader header) {
  UMBRA_ASSIGN_OR_RETURN(const auto bytes, NewFileHeader(path, std::move(header)));
  std::unique_ptr<PtuWriter> w(new PtuWriter());
  w->path_ = path;
  w->fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (w->fd_ < 0 && errno == EEXIST)
    return InvalidArgumentError(
        fmt::format("{}: already exists; choose another raw output or remove it", path));
  if (w->fd_ < 0) return IoError(fmt::format("{}: cannot create: {}", path, std::strerror(errno)));
  w->count_value_offset_ = bytes.second;
  UMBRA_RETURN_IF_ERROR(WriteAll(w->fd_, bytes.first.data(), bytes.first.size(), path));
  UMBRA_RETURN_IF_ERROR(w->PatchRecordCount());
  return w;
}

Result<std::unique_ptr<PtuWriter>> PtuWriter::ResumeCheckpointed(const std::string& path,
                                                                 std::uint64_t keep_records,
                                                                 std::uint32_t record_type) {
  std::unique_ptr<PtuWriter> w(new PtuWriter());
  w->path_ = path;
  w->fd_ = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (w->fd_ < 0)
    return IoError(fmt::format("{}: cannot open the scan's raw records to continue them: {}", path,
                               std::strerror(errno)));
  struct stat st {};
  if (::fstat(w->fd_, &st) != 0)
    return IoError(fmt::format("{}: stat failed: {}", path, std::strerror(errno)));
  const FileByteSource source(w->fd_, static_cast<std::uint64_t>(st.st_size), path);
  UMBRA_ASSIGN_OR_RETURN(const TaggedHeader header, ParseTaggedHeader(source, path, HeaderLimits{}));
  const Tag* type = header.Find(kTagRecordType);
  const Tag* count = header.Find(kTagNumRecords);
  if (header.magic != kPtuMagic || type == nullptr || count == nullptr || count->type != TagType::kInt8)
    return FormatError(
        fmt::format("{}: not a PTU file with {} and {}", path, kTagRecordType, kTagNumRecords));
  if (static_cast<std::uint32_t>(type->int_value) != record_type)
    return FormatError(fmt::format("{}: holds records of type {}, the tagger delivers {}", path,
                                   tttr::RecordTypeHex(static_cast<std::uint32_t>(type->int_value)),
                                   tttr::RecordTypeHex(record_type)));
  const std::uint64_t held = (static_cast<std::uint64_t>(st.st_size) - header.data_offset) / 4;
  if (held < keep_records)
    return FormatError(fmt::format("{}: holds {} records, but the scan's finished points wrote {}", path,
                                   held, keep_records));
  const std::uint64_t end = header.data_offset + 4 * keep_records;
  if (::ftruncate(w->fd_, static_cast<off_t>(end)) != 0 ||
      ::lseek(w->fd_, static_cast<off_t>(end), SEEK_SET) < 0)
    return IoError(fmt::format("{}: cannot cut off the unfinished point: {}", path, std::strerror(errno)));
  w->count_value_offset_ = count->offset + kTagValueOffset;
  w->records_ = keep_records;
  UMBRA_RETURN_IF_ERROR(w->PatchRecordCount());
  return w;
}

PtuWriter::~PtuWriter() {
  if (fd_ >= 0) {
    ::close(fd_);
    if (!temp_path_.empty()) ::unlink(temp_path_.c_str());
  }
}

Status PtuWriter::PatchRecordCount() {
  const auto count = static_cast<std::int64_t>(records_);
  if (::pwrite(fd_, &count, sizeof(count), static_cast<off_t>(count_value_offset_)) != sizeof(count) ||
      ::fsync(fd_) != 0) {
    return IoError(fmt::format("{}: updating the record count failed: {}", path_, std::strerror(errno)));
  }
  return Status::Ok();
}

Status PtuWriter::Append(std::span<const std::uint32_t> records) {
  if (fd_ < 0) return InvalidArgumentError(fmt::format("{}: writer already closed", path_));
  UMBRA_RETURN_IF_ERROR(WriteAll(fd_, records.data(), records.size_bytes(), path_));
  records_ += records.size();
  // Checkpointed: the count follows at once (a process killed in between leaves records after the count,
  // which a resume cuts off); one fsync makes both durable before the scan journal records the point.
  if (temp_path_.empty()) return PatchRecordCount();
  return Status::Ok();
}

Status PtuWriter::Close() {
  if (fd_ < 0) return InvalidArgumentError(fmt::format("{}: writer already closed", path_));
  UMBRA_RETURN_IF_ERROR(PatchRecordCount());
  ::close(fd_);
  fd_ = -1;
  if (temp_path_.empty()) return Status::Ok();
  if (std::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    const Status s = IoError(fmt::format("{}: rename failed: {}", path_, std::strerror(errno)));
    ::unlink(temp_path_.c_str());
    return s;
  }
  return Status::Ok();
}

Status WritePtuFile(const std::string& path, const TaggedHeader& header,
                    std::span<const std::uint32_t> records) {
  UMBRA_ASSIGN_OR_RETURN(auto writer, PtuWriter::Create(path, header));
  UMBRA_RETURN_IF_ERROR(writer->Append(records));
  return writer->Close();
}

bool IsPtuFile(const std::string& path) { return ReadFileHead(path, 8) == std::string("PQTTTR\0\0", 8); }

}  // namespace umbra::acquisition
